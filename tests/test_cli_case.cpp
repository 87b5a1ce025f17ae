// The case rules through the zerog program: check refuses (exit 2, one reason a line
// naming key, value and what is accepted) what simulate, flow and basestate would refuse, and
// those refuse it too, before any work; the case file's size is capped; a damaged flow.h5 is
// exit 2, not an internal error.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {
namespace fs = std::filesystem;

fs::path write_case(const std::string& name, const std::string& text) {
  return write_case_in("zerog_cli_case_rules", name, text);
}

std::string out_folder(const std::string& name) {
  return " --overwrite --out " + (fs::temp_directory_path() / ("zerog_cli_case_" + name)).string();
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const std::string kLarge = "[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n";

struct Refused {
  const char* name;
  std::string set;       // --set arguments on kLarge
  std::string expected;  // part of the message
  std::string commands;  // that refuse it besides check, each run to its exit status
};

class RefusedCases : public ::testing::TestWithParam<Refused> {};

TEST_P(RefusedCases, CheckAndTheCommandsExitTwoNamingTheKey) {
  const auto& c = GetParam();
  const std::string file = write_case(std::string(c.name) + ".toml", kLarge).string();
  auto r = run("check " + file + " " + c.set);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r.output, c.expected)) << "expected '" << c.expected << "' in: " << r.output;
  EXPECT_FALSE(has(r.output, "internal error")) << r.output;
  for (std::size_t begin = 0; begin < c.commands.size();) {
    const auto end = std::min(c.commands.find(' ', begin), c.commands.size());
    const std::string command = c.commands.substr(begin, end - begin);
    begin = end + 1;
    r = run(command + (command == "simulate" ? " --quiet " : " ") + file + " " + c.set + out_folder(c.name));
    EXPECT_EQ(r.status, 2) << command << ": " << r.output;
    EXPECT_TRUE(has(r.output, c.expected)) << command << ": expected '" << c.expected << "' in: " << r.output;
  }
}

void PrintTo(const Refused& c, std::ostream* os) { *os << c.name; }

INSTANTIATE_TEST_SUITE_P(
    Rules, RefusedCases,
    ::testing::Values(
        // 3. Runs that never end.
        Refused{"tiny_interval", "--set particles.sample_interval=1e-300",
                "particles.sample_interval = 1e-300: 2.22e+302 snapshots a mean free time", "simulate"},
        Refused{"small_interval", "--set particles.sample_interval=1e-3", "particles.sample_interval = 0.001:",
                "simulate"},
        Refused{"one_disk", "--set physics.N=1 --set physics.L_sigma=100",
                "particles.warmup = 200: counts pair collisions, and N = 1 disk never collides", "simulate"},
        Refused{"periodic_y", "--set walls.y=periodic --set particles.sample=5000",
                "particles.sample = 5000: the gas loses energy (inelastic collisions) and no thermal wall feeds it",
                "simulate"},
        Refused{"elastic_y", "--set walls.y=elastic --set physics.alpha=1 --set particles.sample=1e5",
                "the gas loses energy (inelastic walls)", "simulate"},
        // 5. Memory.
        Refused{"bins", "--set particles.grid=[2000,2000]", "particles.grid = [2000, 2000]: needs about", "simulate"},
        Refused{"continuum_grid", "--set continuum.grid=[65536,65536]", "continuum.grid = [65536, 65536]: needs about",
                "flow basestate"},
        Refused{"too_many_disks", "--set physics.N=60000000 --set physics.L_sigma=1e6",
                "physics.N = 60000000: the particle engine takes at most 50000000 disks", "simulate"},
        // 6. What check called valid.
        Refused{"lambda_inf", "--set physics.N=1 --set physics.L_over_lambda=1e-300",
                "physics.L_over_lambda = 1e-300: gives a box side of", "simulate"},
        Refused{"L_inf", "--set physics.N=1000000000000 --set physics.L_over_lambda=1e-150",
                "accepted a side of at most 1e+12 sigma", "simulate"},
        Refused{"lattice", "--set physics.N=70 --set physics.L_sigma=10", "accepted at most 64 disks in this box",
                "simulate"},
        Refused{"grad13_fixed", "--set continuum.model=grad13",
                "continuum.model = \"grad13\" with continuum.walls = \"fixed\"", "flow"},
        // 7. Messages.
        Refused{"count_overflow", "--set physics.L_over_lambda=4e8", "gives N = 1e+19 disks, more than 2^53",
                "simulate"},
        Refused{"hot_wall", "--set physics.T_wall=1e301", "accepted T_wall > 0 and, within three decades of T0, 0.001 "
                "<= T_wall <= 1000", "simulate"},
        Refused{"hot_bottom", "--set physics.T_bottom=1e300", "0.001 <= T_bottom <= 1000", "simulate"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(CheckCase, RefusalsOfSeveralCommandsOneLineEach) {
  const auto r = run("check " + write_case("two.toml", kLarge).string() +
                     " --set walls.y=periodic --set particles.sample=5000");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r.output, "(refused by simulate, onset, sweep)\n")) << r.output;
  EXPECT_TRUE(has(r.output, "(refused by stability, threshold, flow)\n")) << r.output;
}

TEST(CheckCase, OutOfScopeIsReportedNotRefused) {
  const auto r = run("check " + write_case("gravity.toml", kLarge).string() + " --set physics.gravity=1e-4");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "valid")) << r.output;
  EXPECT_TRUE(has(r.output, "not for basestate:")) << r.output;
  EXPECT_TRUE(has(r.output, "memory")) << r.output;
  const auto j = run("check --json " + write_case("gravity.toml", kLarge).string() + " --set physics.gravity=1e-4");
  ASSERT_EQ(j.status, 0) << j.output;
  const auto json = nlohmann::json::parse(j.output);
  EXPECT_TRUE(json["not_for_this_case"].contains("basestate")) << j.output;
  EXPECT_GT(json["memory_bytes"]["simulate, onset, sweep"].get<double>(), 0.0);
  EXPECT_GT(json["snapshots"].get<double>(), 0.0);
}

TEST(CheckCase, ShippedCasesValidate) {
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(CASES_DIR)) {
    const auto name = entry.path().filename().string();
    if (entry.path().extension() != ".toml" || name.find("sweep") != std::string::npos) continue;
    ++cases;
    const auto r = run("check " + entry.path().string());
    EXPECT_EQ(r.status, 0) << name << ": " << r.output;
    // The thermal-creep case is the particle engine's alone (physics.T_wave): the continuum
    // commands are out of its scope, and check says so for each of them.
    if (name == "layer-thermal-creep.toml")
      for (const char* command : {"not for basestate", "not for stability, threshold", "not for flow"})
        EXPECT_TRUE(has(r.output, std::string(command) + ": ") && has(r.output, "T_wave")) << r.output;
    else
      EXPECT_FALSE(has(r.output, "not for")) << name << ": " << r.output;
  }
  EXPECT_GE(cases, 10);
}

TEST(CheckCase, CaseFileSizeIsCapped) {
  const auto r = run("check /dev/zero");
  EXPECT_EQ(r.status, 2) << r.output.substr(0, 500);
  EXPECT_TRUE(has(r.output, "/dev/zero: larger than 1048576 bytes (1 MiB): not a case file")) << r.output.substr(0, 500);
}

TEST(CheckCase, DamagedFlowFileIsExitTwo) {
  const auto file = write_case("start.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.5\n"
                                             "[continuum]\ngrid = [8, 8]\n")
                        .string();
  const fs::path folder = fs::temp_directory_path() / "zerog_cli_case_damaged";
  fs::remove_all(folder);
  ASSERT_EQ(run("flow " + file + " --out " + folder.string()).status, 0);
  // Turn the JSON of the `parameters` attribute into text that is not JSON, in place.
  const fs::path h5 = folder / "flow.h5";
  std::string bytes;
  {
    std::ifstream in(h5, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = bytes.find("{\"continuum\"");
  ASSERT_NE(at, std::string::npos);
  bytes[at] = '#';
  std::ofstream(h5, std::ios::binary | std::ios::trunc) << bytes;
  const auto r = run("flow " + file + " --start " + folder.string() + out_folder("damaged_restart"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r.output, "a damaged field file (its 'parameters' attribute is not JSON")) << r.output;
  EXPECT_FALSE(has(r.output, "internal error")) << r.output;
}

}  // namespace

namespace {

TEST(CoolingRun, HaffsLawFromTheCommandLine) {
  // The homogeneous cooling state: a periodic box of 12 lambda at alpha = 0.9 (below the
  // shear instability's 29 lambda), run for Haff's time t_H = 2 / (chi nu0 zeta*). Haff's law
  // puts T at T0 / 4 then and the collisions a disk at nu0 chi t_H ln 2; the replicas of
  // eight seeds scatter by 0.5 % in T and 0.2 % in the collisions.
  std::string folder = (fs::temp_directory_path() / "zerog_haff_XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder.data()), nullptr);
  const fs::path dir(folder);
  const std::string text = "[physics]\nL_over_lambda = 12\nalpha = 0.9\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n"
                           "[particles]\nwarmup = 0\nsample_time = 4688\n";
  std::ofstream(dir / "hcs.toml") << text;
  const auto check = run("check --json " + (dir / "hcs.toml").string());
  ASSERT_EQ(check.status, 0) << check.output;
  const auto derived = nlohmann::json::parse(check.output);
  const double N = derived["N"].get<double>(), L = derived["L_sigma"].get<double>();
  const double pi = 3.14159265358979323846, n = N / (L * L), phi = pi * n / 4;
  const double chi = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi)), nu0 = 2 * std::sqrt(pi) * n;
  const double zeta = 0.0945215;  // first Sonine, alpha = 0.9 (zerog coefficients --alpha 0.9)
  const double t_H = 2 / (chi * nu0 * zeta);
  const auto r = run("simulate --quiet " + (dir / "hcs.toml").string() + " --set particles.sample_time=" + std::to_string(t_H) + " --out " + (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto summary = nlohmann::json::parse(read_text(dir / "run" / "summary.json"));
  const double T = summary["T_final"].get<double>(), collisions = 2 * summary["collisions"].get<double>() / N;
  std::printf("T(t_H) / T0 = %.5f (Haff 0.25), collisions a disk %.4f (Haff %.4f)\n", T, collisions,
              nu0 * chi * t_H * std::log(2.0));
  EXPECT_NEAR(T / 0.25, 1.0, 0.02);
  EXPECT_NEAR(collisions / (nu0 * chi * t_H * std::log(2.0)), 1.0, 0.02);
  fs::remove_all(dir);
}


TEST(RefusedRun, LeavesNoFolderBehind) {
  // A case a command refuses before any work: exit 2, and no output folder (it held only
  // the lock file, for basestate and stability).
  std::string folder = (fs::temp_directory_path() / "zerog_refused_XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder.data()), nullptr);
  const fs::path dir(folder);
  std::ofstream(dir / "case.toml") << kLarge;
  for (const std::string command : {"simulate --quiet", "basestate", "stability", "flow"}) {
    const fs::path out = dir / ("out-" + command.substr(0, command.find(' ')));
    // Without thermal walls: basestate out of scope, stability and flow no state to solve for
    // with sidewalls that lose energy, simulate a run so long that T would leave the doubles.
    const std::string set =
        " --set walls.y=periodic" + std::string(command == "simulate --quiet" ? " --set particles.sample=5000" : "");
    const auto r = run(command + " " + (dir / "case.toml").string() + set + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << command << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << command << " left " << out;
  }
  fs::remove_all(dir);
}

}  // namespace
