// The rules of each command beyond the loader's (core/src/case.cpp, check_case_for): runs
// that would never end, memory above the machine's, what the engine cannot start, and the
// messages of the loader and of the field files.
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/particles/engine.hpp"

namespace {
namespace fs = std::filesystem;
using namespace zerog;

const std::string kLarge = "[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n";
constexpr ResourceLimits kEnough{16e9};  // a fixed limit: the tests do not depend on the machine

/// The message of the InputError `f` throws, or "" (a failure) if it throws none.
template <typename F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

std::string particle_refusal(const std::string& text, const std::vector<Override>& set = {},
                             ResourceLimits limits = kEnough) {
  const Case c = parse_case(text, "case.toml", set);
  return refusal([&] { check_case_for(c, CaseUse::particles, limits); });
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// --- 3. Runs that never end -------------------------------------------------------------

TEST(RunsThatNeverEnd, SampleIntervalFarBelowAMeanFreeTime) {
  for (const std::string interval : {"1e-300", "1e-3"}) {
    const auto why = particle_refusal(kLarge, {{"particles.sample_interval", interval}});
    EXPECT_TRUE(has(why, "particles.sample_interval = " + std::string(interval == "1e-3" ? "0.001" : "1e-300")))
        << why;
    EXPECT_TRUE(has(why, "snapshots a mean free time")) << why;
    EXPECT_TRUE(has(why, "accepted 0 (half a mean free time at T_wall) or a time in tau of at least")) << why;
  }
  // The default and an interval of a mean free time are accepted.
  for (const std::string interval : {"0", "200"}) {
    const Case c = parse_case(kLarge, "t", {{"particles.sample_interval", interval}});
    EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough)) << interval;
  }
}

TEST(RunsThatNeverEnd, SnapshotEstimateInTimeAndInCollisions) {
  // In tau: sample / interval. In collisions: through nu = 2 sqrt(pi) n sqrt(T) at the wall.
  Case c = parse_case(kLarge + "[particles]\nsample_time = 1000\nsample_interval = 2.5\n", "t");
  EXPECT_DOUBLE_EQ(estimated_snapshots(c), 400.0);
  c = parse_case(kLarge + "[particles]\nsample = 1000\nsample_interval = 2.5\n", "t");
  const double nu = 2 * std::sqrt(std::numbers::pi) * c.derived.number_density;
  EXPECT_DOUBLE_EQ(collision_frequency(c), nu);
  EXPECT_NEAR(estimated_snapshots(c), 1000 / nu / 2.5, 1e-9 * estimated_snapshots(c));
  // The default interval is half a mean free time at T_wall: 2.5 snapshots a collision per disk.
  c = parse_case(kLarge, "t");
  EXPECT_NEAR(estimated_snapshots(c) / c.particles.sample.value, 1 / (0.5 / std::sqrt(std::numbers::pi / 2)), 1e-9);
}

TEST(RunsThatNeverEnd, OneDiskWithRunLengthsInCollisions) {
  const std::string one = "[physics]\nL_sigma = 100\nN = 1\nalpha = 1\n";
  auto why = particle_refusal(one);
  EXPECT_TRUE(has(why, "particles.warmup = 200: counts pair collisions, and N = 1 disk never collides")) << why;
  why = particle_refusal(one + "[particles]\nwarmup_time = 10\n");
  EXPECT_TRUE(has(why, "particles.sample = 1000: counts pair collisions")) << why;
  // A single disk in time is a valid run (the thermal-wall test of test_particles_physics).
  const Case c = parse_case(one + "[particles]\nwarmup_time = 10\nsample_time = 100\n", "t");
  EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough));
}

TEST(RunsThatNeverEnd, CoolingBoxesRunByHaffsLaw) {
  // Without a thermal wall a gas that loses energy cools as T = T_wall / (1 + t / t_H)^2 and
  // its collisions a disk grow as nu t_H ln(1 + t / t_H): a run in time or in collisions ends.
  for (const auto& set : std::vector<std::vector<Override>>{
           {{"walls.y", "periodic"}},
           {{"walls.y", "elastic"}},
           {{"walls.y", "inelastic"}, {"physics.alpha", "1"}},  // inelastic sides (alpha_w = 0.6) only
       }) {
    auto in_time = set;
    in_time.insert(in_time.end(), {{"particles.warmup", "0"}, {"particles.sample_time", "4688"}});
    const Case c = parse_case(kLarge, "t", in_time);
    EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough)) << set.front().value;
    EXPECT_TRUE(std::isfinite(haff_time(c))) << set.front().value;
  }
  // Haff's time of the collisions alone: 2 / (chi nu0 zeta*), zeta* = 0.0945215 at alpha = 0.9
  // (0.5 (1 - alpha^2) (1 + 3 a2 / 16), a2 = -0.0268616); at T_wall / 4 after t_H, nu0 t_H
  // ln 2 collisions a disk.
  const std::string periodic = kLarge + "[walls]\nx = \"periodic\"\ny = \"periodic\"\n";
  const Case c = parse_case(periodic, "t", {{"particles.warmup", "0"}, {"particles.sample_time", "4000"}});
  const double phi = c.derived.packing_fraction, chi = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
  const double nu0 = 2 * std::sqrt(std::numbers::pi) * c.derived.number_density, zeta = 0.0945215;
  EXPECT_NEAR(haff_time(c), 2 / (chi * nu0 * zeta), 1e-3 * haff_time(c));
  const Case at_haff_time = parse_case(periodic, "t", {{"particles.warmup", "0"},
                                                      {"particles.sample_time", fmt::format("{}", haff_time(c))}});
  const RunEstimate e = estimated_run(at_haff_time);
  EXPECT_NEAR(e.final_temperature, 0.25, 1e-12);
  EXPECT_NEAR(e.collisions_per_disk, nu0 * haff_time(c) * std::log(2.0), 1e-9 * e.collisions_per_disk);
  EXPECT_NEAR(estimated_snapshots(at_haff_time), haff_time(c) / sample_interval(c), 1e-6);
  // A thermal wall feeds the gas: no Haff time; elastic disks between elastic walls keep it.
  EXPECT_FALSE(std::isfinite(haff_time(parse_case(kLarge, "t"))));
  EXPECT_FALSE(std::isfinite(haff_time(parse_case(periodic, "t", {{"physics.alpha", "1"}}))));
  // A run in collisions so long that T would leave the doubles is refused, with the estimate:
  // 5200 collisions a disk at alpha = 0.9 bring T to exp(-5200 chi zeta*) = 1e-216 T_wall.
  auto why = particle_refusal(periodic, {{"particles.sample", "5000"}});
  EXPECT_TRUE(has(why, "particles.sample = 5000: the gas loses energy (inelastic collisions) and no thermal wall "
                       "feeds it: it cools by Haff's law")) << why;
  // T_wall exp(-k chi zeta*) >= 1e-100 T_wall: k <= 100 ln 10 / (chi zeta*) collisions a disk.
  const std::string most = fmt::format("accepted: a run of at most {:.4g} collisions a disk", 100 * std::log(10.0) / (chi * zeta));
  EXPECT_TRUE(has(why, most)) << why;
  why = particle_refusal(periodic, {{"particles.warmup", "1e5"}});
  EXPECT_TRUE(has(why, "particles.warmup = 100000: the gas loses energy")) << why;
  why = particle_refusal(kLarge, {{"walls.y", "elastic"}, {"physics.alpha", "1"}, {"particles.sample", "1e5"}});
  EXPECT_TRUE(has(why, "the gas loses energy (inelastic walls)")) << why;
}

TEST(RunsThatNeverEnd, MoreCollisionsThanTheCountHolds) {
  const auto why = particle_refusal(kLarge, {{"particles.sample", "1e300"}});
  EXPECT_TRUE(has(why, "particles.sample = 1e+300: about")) << why;
  EXPECT_TRUE(has(why, "accepted at most 1e+18")) << why;
}

// --- 5. Memory ----------------------------------------------------------------------------

TEST(Memory, ParticleBinsAboveTheLimit) {
  const auto why = particle_refusal(kLarge, {{"particles.grid", "[2000, 2000]"}});
  EXPECT_TRUE(has(why, "particles.grid = [2000, 2000]: needs about")) << why;
  EXPECT_TRUE(has(why, "of physical memory; accepted at most about")) << why;
  // [300, 300]: about 6 GB (5.2 GB measured for a 2 s run), accepted with 16 GB, refused with 4.
  const Case c = parse_case(kLarge, "t", {{"particles.grid", "[300, 300]"}});
  EXPECT_NEAR(estimated_memory_bytes(c, CaseUse::particles), 6.1e9, 0.2e9);
  EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough));
  EXPECT_TRUE(has(refusal([&] { check_case_for(c, CaseUse::particles, {4e9}); }), "particles.grid"));
}

TEST(Memory, ContinuumGridAboveTheLimitRefusedByTheContinuumOnly) {
  const Case c = parse_case(kLarge, "case.toml", {{"continuum.grid", "[65536, 65536]"}});
  for (CaseUse use : {CaseUse::base_state, CaseUse::flow_problem, CaseUse::steady_flow}) {
    const auto why = refusal([&] { check_case_for(c, use, kEnough); });
    EXPECT_TRUE(has(why, "continuum.grid = [65536, 65536]: needs about")) << why;
    EXPECT_TRUE(has(why, "accepted a grid of at most about")) << why;
  }
  // A setting the particle run ignores does not stop it.
  EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough));
  // The formula against the measured: Grad13 on 256^2 took 6 GB.
  const Case grad13 = parse_case(kLarge, "t", {{"continuum.grid", "[256, 256]"}, {"continuum.model", "grad13"},
                                               {"continuum.walls", "kinetic"}});
  EXPECT_NEAR(estimated_memory_bytes(grad13, CaseUse::steady_flow), 6e9, 1e9);
}

TEST(Memory, DisksAboveTheEngineLimit) {
  const auto why = particle_refusal("[physics]\nL_sigma = 1e6\nN = 50000001\nalpha = 1\n");
  EXPECT_TRUE(has(why, "physics.N = 50000001: the particle engine takes at most 50000000 disks")) << why;
  // The engine's own limit is no higher than the one the rules state.
  particles::EngineSettings s;
  s.N = kMaxParticleDisks + 1, s.L = 1e6;
  EXPECT_THROW(particles::Engine{s}, InputError);
}

// --- 6. What check accepted but no command runs --------------------------------------------

TEST(Check, DerivedQuantitiesFiniteOrRefused) {
  auto why = refusal([] { parse_case("[physics]\nN = 1\nL_over_lambda = 1e-300\nalpha = 1\n", "case.toml"); });
  EXPECT_TRUE(has(why, "physics.L_over_lambda = 1e-300: gives a box side of 3.54491e+300 sigma")) << why;
  why = refusal([] { parse_case("[physics]\nN = 1000000000000\nL_over_lambda = 1e-150\nalpha = 1\n", "case.toml"); });
  EXPECT_TRUE(has(why, "physics.L_over_lambda = 1e-150: gives a box side of")) << why;
  EXPECT_TRUE(has(why, "accepted a side of at most 1e+12 sigma")) << why;
  why = refusal([] { parse_case("[physics]\npacking_fraction = 1e-300\nL_over_lambda = 10\nalpha = 1\n", "case.toml"); });
  EXPECT_TRUE(has(why, "physics.L_over_lambda = 10: gives a box side of")) << why;
}

TEST(Check, DisksBeyondTheEnginesInitialPlacement) {
  // Above a packing fraction of about 0.55 random insertion jams and the engine places the
  // disks on a square lattice: 8 x 8 fit in a walled box of side 10 (centres within 9 sigma).
  auto why = particle_refusal("[physics]\nL_sigma = 10\nN = 70\nalpha = 1\n");
  EXPECT_TRUE(has(why, "physics.N = 70: 70 disks in a box of side 10 sigma")) << why;
  EXPECT_TRUE(has(why, "accepted at most 64 disks in this box")) << why;
  const Case c = parse_case("[physics]\nL_sigma = 10\nN = 64\nalpha = 1\n", "t");
  EXPECT_NO_THROW(check_case_for(c, CaseUse::particles, kEnough));
  why = particle_refusal("[physics]\nL_sigma = 2.5\nN = 1\nalpha = 1\n[walls]\nx = \"periodic\"\n[particles]\n"
                         "warmup_time = 1\nsample_time = 1\n");
  EXPECT_TRUE(has(why, "accepted a side of at least 3 sigma in a periodic box")) << why;
}

TEST(Check, ThirteenMomentsWithFixedWallsAsFlowRefusesThem) {
  const Case c = parse_case(kLarge, "case.toml", {{"continuum.model", "grad13"}});
  const auto why = refusal([&] { check_case(c, kEnough); });
  EXPECT_TRUE(has(why, "continuum.model = \"grad13\" with continuum.walls = \"fixed\"")) << why;
  EXPECT_TRUE(has(why, "(refused by stability, threshold, flow)")) << why;
}

TEST(Check, ReportsEveryCommandAndFailsOnlyOnGenuineRefusals) {
  // Gravity: the base state is out of its scope (zerog flow treats it); the case is valid.
  const Case c = parse_case(kLarge, "t", {{"physics.gravity", "1e-4"}});
  const auto verdicts = check_case(c, kEnough);
  ASSERT_EQ(verdicts.size(), std::size(kCaseUses));
  for (const auto& v : verdicts) {
    EXPECT_EQ(v.out_of_scope, v.use == CaseUse::base_state) << commands_of(v.use);
    EXPECT_EQ(v.refusal.empty(), v.use != CaseUse::base_state) << v.refusal;
  }
  // Several refusals: one line each, with the commands that give it.
  const Case bad = parse_case(kLarge, "t", {{"walls.y", "periodic"}});
  const auto why = refusal([&] { check_case(bad, kEnough); });
  EXPECT_TRUE(has(why, "(refused by simulate, onset, sweep)\n")) << why;
  EXPECT_TRUE(has(why, "(refused by stability, threshold, flow)")) << why;
}

TEST(Check, CaseFileSizeIsCapped) {
  const auto why = refusal([] { load_case("/dev/zero"); });
  EXPECT_TRUE(has(why, "/dev/zero: larger than 1048576 bytes (1 MiB): not a case file")) << why;
  const fs::path big = fs::temp_directory_path() / "zerog_rules_big.toml";
  std::ofstream(big) << kLarge << std::string(kMaxCaseFileBytes, '#');
  EXPECT_TRUE(has(refusal([&] { load_case(big); }), "larger than"));
}

TEST(Check, ShippedCasesValidForEveryCommand) {
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(CASES_DIR)) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    if (text.find("\ncase = ") != std::string::npos || text.starts_with("case = ")) continue;  // a sweep file
    ++cases;
    try {
      const Case c = load_case(entry.path());
      const auto verdicts = check_case(c, ResourceLimits::of_this_machine());
      // A temperature wave along the walls (the thermal-creep measurement) is the particle
      // engine's alone: the continuum commands say it is out of their scope, nothing else.
      const bool particles_only = c.physics.T_wave != 0.0;
      for (const auto& v : verdicts) {
        if (particles_only && v.use != CaseUse::particles)
          EXPECT_TRUE(v.out_of_scope && has(v.refusal, "T_wave")) << entry.path() << ": " << v.refusal;
        else
          EXPECT_TRUE(v.refusal.empty()) << entry.path() << ": " << v.refusal;
      }
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GE(cases, 10);
}

// --- 7. Messages ---------------------------------------------------------------------------

TEST(Messages, CountOverflowIsNotZero) {
  const auto why = refusal([] { parse_case("[physics]\nL_over_lambda = 4e8\nalpha = 1\n", "case.toml"); });
  EXPECT_FALSE(has(why, "rounds to 0")) << why;
  EXPECT_TRUE(has(why, "physics.L_over_lambda = 400000000: gives N = 1e+19 disks, more than 2^53")) << why;
  EXPECT_TRUE(has(why, "accepted L_over_lambda <= 1.20048e+07")) << why;
}

TEST(Messages, TemperatureBoundsStated) {
  for (const std::string key : {"T_wall", "T_bottom", "T_top"}) {
    const auto why = refusal([&] { parse_case(kLarge + key + " = 1e301\n", "case.toml"); });
    EXPECT_TRUE(has(why, "physics." + key + " = 1e+301: out of range: accepted " + key + " > 0 and")) << why;
    EXPECT_TRUE(has(why, "0.001 <= " + key + " <= 1000")) << why;
  }
  EXPECT_NO_THROW(parse_case(kLarge + "T_bottom = 1000\nT_top = 0.001\n", "t"));
}

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("zerog_rules_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

FieldSet example(int nx, int ny) {
  FieldSet set;
  set.grid = {nx, ny, 30.0, 20.0, 5.0};
  set.fields.push_back({"T", "T0", std::vector<double>(static_cast<std::size_t>(nx) * ny, 1.0), {}});
  set.parameters = {{"physics", {{"alpha", 0.9}}}};
  return set;
}

TEST(Messages, DamagedParametersAttributeIsADamagedFile) {
  const fs::path file = fresh_folder("damaged") / "flow.h5";
  write_field_file(file, example(3, 2));
  {  // replace the JSON of `parameters` (a variable-length string) by text that is not JSON
    const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(h5, 0);
    const hid_t attribute = H5Aopen(h5, "parameters", H5P_DEFAULT);
    const hid_t type = H5Aget_type(attribute);
    ASSERT_GT(H5Tis_variable_str(type), 0);
    const char* text = "{{{{{{";
    ASSERT_GE(H5Awrite(attribute, type, &text), 0);
    H5Tclose(type), H5Aclose(attribute), H5Fclose(h5);
  }
  const auto why = refusal([&] { read_field_file(file); });
  EXPECT_TRUE(has(why, file.string() + ": a damaged field file (its 'parameters' attribute is not JSON")) << why;
}

TEST(Messages, FailedWriteGivesTheOperatingSystemsReason) {
  // A file size limit stands in for a full disk: write() fails with EFBIG instead of ENOSPC.
  const fs::path file = fresh_folder("full") / "fields.h5";
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string why;
  try {
    write_field_file(file, example(200, 200));  // 320 kB of values
  } catch (const RuntimeFailure& e) {
    why = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);
  EXPECT_TRUE(has(why, file.string() + ": cannot write (File too large)")) << why;
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace

namespace {

TEST(WallCoefficients, MeasuredByDefaultRecordedWithKineticWallsAndBadOnesRefused) {
  const std::string kinetic = kLarge + "[continuum]\nwalls = \"kinetic\"\n";
  const auto measured = parse_case(kinetic, "t");
  EXPECT_DOUBLE_EQ(measured.continuum.jump_coefficient, kElasticDiskJumpCoefficient);
  EXPECT_DOUBLE_EQ(measured.continuum.slip_coefficient, kElasticDiskSlipCoefficient);
  EXPECT_EQ(measured.parameters["continuum"]["jump_coefficient"], kElasticDiskJumpCoefficient);
  EXPECT_EQ(measured.parameters["continuum"]["slip_coefficient"], kElasticDiskSlipCoefficient);
  EXPECT_DOUBLE_EQ(measured.continuum.creep_coefficient, kElasticDiskCreepCoefficient);
  EXPECT_EQ(measured.parameters["continuum"]["creep_coefficient"], kElasticDiskCreepCoefficient);
  // Fixed walls have no coefficients: none recorded, and one asked for is refused.
  EXPECT_FALSE(parse_case(kLarge, "t").parameters["continuum"].contains("jump_coefficient"));
  const auto ignored = refusal([&] { parse_case(kLarge + "[continuum]\nslip_coefficient = 1.3\n", "t"); });
  EXPECT_NE(ignored.find("continuum.slip_coefficient"), std::string::npos) << ignored;
  EXPECT_NE(ignored.find("walls = \"kinetic\""), std::string::npos) << ignored;
  const auto maxwell = parse_case(kinetic + "jump_coefficient = 3.3421710328413337\n", "t");
  EXPECT_DOUBLE_EQ(maxwell.continuum.jump_coefficient, 4 * std::sqrt(2 * M_PI) / 3);
  EXPECT_EQ(maxwell.parameters["continuum"]["slip_coefficient"], kElasticDiskSlipCoefficient);
  EXPECT_NE(refusal([&] { parse_case(kLarge + "[continuum]\ncreep_coefficient = 1\n", "t"); })
                .find("continuum.creep_coefficient"),
            std::string::npos);
  for (const char* bad : {"jump_coefficient = 0", "slip_coefficient = -1", "jump_coefficient = 1e3",
                          "creep_coefficient = -0.5"}) {
    const auto why = refusal([&] { parse_case(kinetic + bad + "\n", "t"); });
    EXPECT_NE(why.find("continuum." + std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos)
        << why;
    EXPECT_NE(why.find("accepted 0 <"), std::string::npos) << why;
  }
}

}  // namespace
