// The zerog program end to end: every validation rule of the case loader and of the
// command line, by exit status and message, and the outputs of check and coefficients.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <csignal>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "cli_run.hpp"

namespace {
namespace fs = std::filesystem;

fs::path write_case(const std::string& name, const std::string& text) { return write_case_in("zerog_cli_cases", name, text); }
/// A temporary folder for one test's outputs, emptied first.
fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / name;
  fs::remove_all(folder);
  return folder;
}

const std::string kValid = "[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n";

TEST(Check, LargeBoxDerivedQuantities) {
  const auto r = run("check --json " + write_case("large.toml", kValid).string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["N"] == 14062 || j["N"] == 14063);
  EXPECT_NEAR(j["lambda_sigma"].get<double>(), 221.56, 0.01);
  EXPECT_NEAR(j["L_sigma"].get<double>(), 3323.35, 0.01);
  EXPECT_NEAR(j["knudsen"].get<double>(), 1.0 / 15, 1e-4);
  EXPECT_NEAR(j["packing_fraction"].get<double>(), 1e-3, 1e-6);
}

TEST(Check, SetOverridesAnyKey) {
  const auto file = write_case("small.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 1\n");
  auto r = run("check --json " + file.string() + " --set physics.L_over_lambda=15");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["N"], 14062);
  r = run("check " + file.string() + " --set walls.x=periodic --set physics.alpha=0.5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("x: periodic"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.5"), std::string::npos) << r.output;
}

TEST(Check, SweepFilesAreCheckedPointByPoint) {
  write_case("base.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n");
  const auto sweep = write_case("sweep.toml", "case = \"base.toml\"\nalpha = [0.9]\nalpha_w = [1.0, 0.4]\n");
  auto r = run("check " + sweep.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("valid sweep file"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 (L/lambda 1.877; alpha 0.9, 1; alpha_w 0.4, 1"), std::string::npos) << r.output;  // + baseline
  // A point the particle rules refuse (10^5 lambda: 6e11 disks): named, with the key.
  const auto bad = write_case("bad-sweep.toml", "case = \"base.toml\"\nL_over_lambda = [1.875, 1e5]\nalpha = [0.9]\n"
                                                "alpha_w = [1.0]\n");
  r = run("check " + bad.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("point L100000_alpha"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("physics.L_over_lambda = 100000"), std::string::npos) << r.output;
  EXPECT_EQ(run("check --json " + sweep.string()).status, 2);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string set;       // extra --set arguments
  std::string expected;  // part of the message
};

class BadCases : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadCases, ExitTwoWithAMessageNamingKeyValueAndRange) {
  const auto& c = GetParam();
  const auto r = run("check " + write_case(std::string(c.name) + ".toml", c.text).string() + " " + c.set);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one message: " << r.output;
}

const std::string P = "[physics]\nL_over_lambda = 15\n";
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

INSTANTIATE_TEST_SUITE_P(
    Rules, BadCases,
    ::testing::Values(
        BadCase{"malformed", "[physics]\nalpha = 0.9\nalpha_w = = 1\n", "", "malformed.toml:3:"},
        BadCase{"unknown_key", P + "alpah = 0.9\n", "", "unknown key 'physics.alpah' (did you mean 'physics.alpha'?)"},
        BadCase{"unknown_section", "[physic]\nalpha = 1\n", "", "unknown section or key 'physic' (did you mean 'physics'?)"},
        BadCase{"section_not_table", "physics = 3\n", "", "'physics' must be a table"},
        BadCase{"alpha_missing", P, "", "physics.alpha = (missing): is required: 0 < alpha <= 1"},
        BadCase{"alpha_zero", P + "alpha = 0\n", "", "physics.alpha = 0: out of range: accepted 0 < alpha <= 1"},
        BadCase{"alpha_high", P + "alpha = 1.5\n", "", "physics.alpha = 1.5: out of range: accepted 0 < alpha <= 1"},
        BadCase{"alpha_type", P + "alpha = \"x\"\n", "", "physics.alpha = \"x\": has the wrong type: a number is accepted"},
        BadCase{"alpha_nan", P + "alpha = nan\n", "", "physics.alpha = nan: must be a finite number"},
        BadCase{"alpha_w", P + "alpha = 1\nalpha_w = -0.1\n", "", "physics.alpha_w = -0.1: out of range: accepted 0 <= alpha_w <= 1"},
        BadCase{"both_sizes", P + "L_sigma = 100\nalpha = 1\n", "", "exactly one of L_over_lambda"},
        BadCase{"no_size", "[physics]\nalpha = 1\n", "", "exactly one of L_over_lambda"},
        BadCase{"size_zero", "[physics]\nL_over_lambda = 0\nalpha = 1\n", "", "physics.L_over_lambda = 0: out of range: accepted L_over_lambda > 0"},
        BadCase{"phi_and_N", P + "N = 10\npacking_fraction = 0.1\nalpha = 1\n", "", "physics.N = 10: give either"},
        BadCase{"phi_high", P + "packing_fraction = 0.95\nalpha = 1\n", "", "physics.packing_fraction = 0.95: out of range: accepted 0 < packing_fraction < pi/(2 sqrt 3)"},
        BadCase{"phi_zero", P + "packing_fraction = 0\nalpha = 1\n", "", "physics.packing_fraction = 0: out of range"},
        BadCase{"N_zero", "[physics]\nL_sigma = 10\nN = 0\nalpha = 1\n", "", "physics.N = 0: accepted an integer N >= 1"},
        BadCase{"N_float", "[physics]\nL_sigma = 10\nN = 2.5\nalpha = 1\n", "", "physics.N = 2.5: has the wrong type: an integer is accepted"},
        BadCase{"do_not_fit", "[physics]\nL_sigma = 10\nN = 200\nalpha = 1\n", "", "the disks do not fit"},
        BadCase{"tiny_box", "[physics]\nL_sigma = 0.5\nN = 1\nalpha = 1\n", "", "physics.L_sigma = 0.5: out of range: accepted L_sigma > 1"},
        BadCase{"no_disk", "[physics]\nL_sigma = 2\npacking_fraction = 1e-3\nalpha = 1\n", "", "leaves no disk"},
        BadCase{"T_wall", P + "alpha = 1\nT_wall = 0\n", "", "physics.T_wall = 0: out of range: accepted T_wall > 0"},
        BadCase{"T_top", P + "alpha = 1\nT_top = -1\n", "", "physics.T_top = -1: out of range: accepted T_top > 0"},
        BadCase{"wall_kind", P + "alpha = 1\n[walls]\nx = \"sticky\"\n", "", "walls.x = \"sticky\": accepted \"thermal\", \"inelastic\", \"elastic\" or \"periodic\""},
        BadCase{"gravity_periodic", P + "alpha = 1\ngravity = 0.1\n[walls]\ny = \"periodic\"\n", "", "walls.y = \"periodic\": gravity"},
        BadCase{"gravity_huge", P + "alpha = 1\n", "--set physics.gravity=1e30", "physics.gravity = 1e+30: out of range: accepted |gravity| <= 1 sigma/tau^2"},
        BadCase{"seed", P + "alpha = 1\n[particles]\nseed = -3\n", "", "particles.seed = -3: accepted an integer >= 0"},
        BadCase{"grid_zero", P + "alpha = 1\n[particles]\ngrid = [0, 4]\n", "", "particles.grid = [0, 4]: accepted [nx, ny]"},
        BadCase{"grid_one", P + "alpha = 1\n[continuum]\ngrid = [4]\n", "", "continuum.grid = [4]: accepted [nx, ny]"},
        BadCase{"warmup_twice", P + "alpha = 1\n[particles]\nwarmup = 3\nwarmup_time = 3\n", "", "give either particles.warmup"},
        BadCase{"sample_negative", P + "alpha = 1\n[particles]\nsample = -1\n", "", "particles.sample = -1: out of range: accepted collisions per particle >= 0"},
        BadCase{"cell_size", P + "alpha = 1\n[particles]\ncell_size = 0.5\n", "", "particles.cell_size = 0.5: accepted 0 (automatic) or a side in sigma >= 1"},
        BadCase{"storage", P + "alpha = 1\n", "--set particles.storage=linked", "particles.storage = \"linked\": accepted \"auto\""},
        BadCase{"sonine", P + "alpha = 1\n[continuum]\nsonine = \"fancy\"\n", "", "continuum.sonine = \"fancy\": accepted \"standard\""},
        BadCase{"set_unknown", P + "alpha = 1\n", "--set physics.alfa=1", "unknown key 'physics.alfa' (did you mean 'physics.alpha'?)"},
        BadCase{"set_syntax", P + "alpha = 1\n", "--set physics.alpha", "--set physics.alpha: expected KEY=VALUE"},
        BadCase{"set_range", P + "alpha = 1\n", "--set physics.alpha=2", "physics.alpha = 2: out of range"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(BadInput, MissingAndUnreadableFiles) {
  auto r = run("check /nonexistent/case.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("/nonexistent/case.toml: no such case file"), std::string::npos) << r.output;
  r = run("check " + fs::temp_directory_path().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
}

TEST(BadInput, CommandLine) {
  for (const std::string args : {"", "frobnicate", "check", "check a.toml --bogus", "coefficients",
                                 "coefficients --alpha 0", "coefficients --alpha x",
                                 "coefficients --range 1:0", "coefficients --alpha 0.5 --sonine new"}) {
    const auto r = run(args);
    EXPECT_EQ(r.status, 2) << "zerog " << args << ": " << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
  }
}

TEST(Version, NamesTheProgramVersion) {
  const auto r = run("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output.rfind("zerog ", 0), 0u) << r.output;
}

TEST(Coefficients, JsonKeys) {
  const auto r = run("coefficients --alpha 0.9 --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* key : {"alpha", "a2", "zeta", "eta", "kappa", "mu", "kappa_minus_mu"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["alpha"], 0.9);
  EXPECT_NEAR(j["a2"].get<double>(), -0.0268620, 1e-6);
}

TEST(Coefficients, WarnsWhereKappaMinusMuIsNotPositive) {
  const auto r = run("coefficients --alpha 0.3");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("warning: alpha = 0.3: kappa* - mu*"), std::string::npos) << r.output;
}

TEST(Coefficients, RangeToFolderRefusesToOverwrite) {
  const fs::path out = fresh_folder("zerog_cli_coefficients");
  auto r = run("coefficients --range 0.5:1:6 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(out / "coefficients.json");
  EXPECT_EQ(nlohmann::json::parse(in).size(), 6u);
  EXPECT_EQ(python_load_failures(out, "coefficients"), "");
  r = run("coefficients --range 0.5:1:6 --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("holds a finished run"), std::string::npos) << r.output;
  EXPECT_EQ(run("coefficients --range 0.5:1:6 --overwrite --out " + out.string()).status, 0);
}

const std::string kSmallRun = "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n"
                              "[particles]\nwarmup = 100\nsample = 6000\ncheckpoint_interval = 0\n";

nlohmann::json read_json_file(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

nlohmann::json read_summary(const fs::path& folder) { return read_json_file(folder / "summary.json"); }

TEST(Simulate, SummaryHasEveryKeyAndTheBudgetCloses) {
  const fs::path out = fresh_folder("zerog_cli_simulate");
  const auto file = write_case("run.toml", kSmallRun);
  const auto r = run("simulate --quiet " + file.string() + " --set particles.sample=500 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(out);
  for (const char* key : {"N", "L_sigma", "seed", "collisions", "wall_collisions", "events", "sim_time",
                          "wall_seconds", "collisions_per_second", "events_per_second", "energy_in",
                          "energy_loss_collisions", "energy_loss_sidewalls", "kinetic_energy_start",
                          "kinetic_energy_end", "T_final", "max_overlap"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["N"], 220);
  EXPECT_GE(s["collisions"].get<double>(), 600.0 * 220 / 2);
  EXPECT_LT(std::abs(s["energy_budget_residual"].get<double>()), 1e-9 * s["energy_in"].get<double>());
  EXPECT_LT(s["max_overlap"].get<double>(), 1e-10);  // round-off at contact, never a real overlap
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
  EXPECT_EQ(run("simulate --quiet " + file.string() + " --out " + out.string()).status, 2);  // finished run kept
}

TEST(Simulate, KilledRunResumesToTheSameResult) {
  const auto file = write_case("resume.toml", kSmallRun);
  const fs::path whole = fs::temp_directory_path() / "zerog_cli_whole", killed = fs::temp_directory_path() / "zerog_cli_killed";
  fs::remove_all(whole);
  fs::remove_all(killed);
  ASSERT_EQ(run("simulate --quiet " + file.string() + " --out " + whole.string()).status, 0);

  const std::string exe = ZEROG_EXE, out = killed.string(), path = file.string();
  std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>("simulate"), const_cast<char*>("--quiet"),
                          const_cast<char*>(path.c_str()), const_cast<char*>("--out"), const_cast<char*>(out.c_str()),
                          nullptr};
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 1) << "the run finished before the signal: make it longer";
  ASSERT_TRUE(fs::exists(killed / "checkpoint.bin"));
  ASSERT_FALSE(fs::exists(killed / "summary.json"));

  // A checkpoint cut short (a full disk, an interrupted copy) says so and how to start afresh.
  const fs::path cut = fresh_folder("zerog_cli_cut");
  fs::create_directories(cut);
  fs::copy_file(killed / "checkpoint.bin", cut / "checkpoint.bin");
  fs::resize_file(cut / "checkpoint.bin", fs::file_size(cut / "checkpoint.bin") - 1000);
  const auto truncated = run("simulate --quiet " + path + " --out " + cut.string());
  EXPECT_EQ(truncated.status, 1) << truncated.output;
  EXPECT_NE(truncated.output.find("truncated or damaged"), std::string::npos) << truncated.output;
  EXPECT_NE(truncated.output.find("--overwrite"), std::string::npos) << truncated.output;

  const auto r = run("simulate --quiet " + path + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("resuming"), std::string::npos) << r.output;
  const auto a = read_summary(whole), b = read_summary(killed);
  for (const char* key : {"state_checksum", "collisions", "events", "wall_collisions", "sim_time", "energy_in",
                          "energy_loss_collisions", "energy_loss_sidewalls", "kinetic_energy_end", "T_final"})
    EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_TRUE(b["resumed"].get<bool>());
}

/// The rows of a run's thermo.csv by column name (the phase as 0 warmup, 1 sample).
std::vector<std::map<std::string, double>> read_thermo(const fs::path& file) {
  std::istringstream csv(read_text(file));
  std::string line;
  std::vector<std::string> names;
  auto cells_of = [](const std::string& text) {
    std::vector<std::string> cells;
    for (std::size_t at = 0, next; at <= text.size(); at = next + 1) {
      next = std::min(text.find(',', at), text.size());
      cells.push_back(text.substr(at, next - at));
    }
    return cells;
  };
  std::getline(csv, line);
  names = cells_of(line);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(csv, line)) {
    const auto cells = cells_of(line);
    if (cells.size() != names.size()) ADD_FAILURE() << "a row of " << cells.size() << " cells: " << line;
    std::map<std::string, double> row;
    for (std::size_t k = 0; k < std::min(cells.size(), names.size()); ++k)
      row[names[k]] = names[k] == "phase" ? (cells[k] == "sample" ? 1.0 : 0.0) : std::stod(cells[k]);
    rows.push_back(row);
  }
  return rows;
}

TEST(Simulate, NoiseOnlyRunReportsNoCellsAndPlots) {
  // alpha = alpha_w = 1: equilibrium; whatever flow is measured is noise.
  const fs::path out = fresh_folder("zerog_cli_noise");
  const auto file = write_case("noise.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 1\nalpha_w = 1\n"
                                             "[particles]\nwarmup = 200\nsample = 8000\ngrid = [8, 8]\n");
  auto r = run("simulate --quiet " + file.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(out);
  EXPECT_EQ(s["n_cells"], 0) << s["cells"];
  EXPECT_EQ(s["n_flow_centers"], 0);
  EXPECT_TRUE(s["steady_state"].get<bool>());
  EXPECT_TRUE(s["error_bars_reliable"].get<bool>());
  EXPECT_LT(s["sampling_fraction"].get<double>(), 0.10);
  for (const char* key : {"u_max", "u_max_err", "mean_abs_vorticity", "mean_abs_vorticity_err", "cells",
                          "flow_centers", "T_min", "T_max", "correlation_time"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_NEAR(s["T_min"].get<double>(), 1.0, 0.05);
  EXPECT_NEAR(s["T_max"].get<double>(), 1.0, 0.05);
  ASSERT_TRUE(fs::exists(out / "fields.h5"));
  ASSERT_TRUE(fs::exists(out / "fields.xmf"));
  r = run("plot " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* png : {"temperature.png", "vorticity.png", "density.png", "profiles.png"})
    EXPECT_TRUE(fs::exists(out / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(out, "simulate"), "");
  // The time series' collision rate in equilibrium: a disk collides at the dilute Enskog
  // frequency 2 sqrt(pi) n sigma sqrt(T/m) chi(phi), chi = (1 - 7 phi/16) / (1 - phi)^2. The
  // tolerance: three errors of the mean over ten blocks of the sample, and 0.5 % for the
  // walls (O(sigma/L) per side: centres are kept sigma/2 from them).
  std::vector<double> rates;
  for (const auto& row : read_thermo(out / "thermo.csv"))
    if (row.at("phase") == 1) rates.push_back(row.at("collision_rate"));
  ASSERT_GE(rates.size(), 100u);
  std::vector<double> blocks(10, 0.0);
  for (std::size_t k = 0; k < rates.size(); ++k) blocks[k * 10 / rates.size()] += rates[k] * 10 / rates.size();
  double mean = 0, variance = 0;
  for (double b : blocks) mean += b / 10;
  for (double b : blocks) variance += (b - mean) * (b - mean) / 9;
  const double phi = s["packing_fraction"].get<double>(), n = s["N"].get<double>() / std::pow(s["L_sigma"].get<double>(), 2);
  const double enskog = 2 * std::sqrt(M_PI) * n * (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
  EXPECT_NEAR(mean / enskog, 1.0, 3 * std::sqrt(variance / 10) / enskog + 0.005) << mean << " " << enskog;
}

TEST(Basestate, WritesTheSummaryAndFields) {
  const fs::path out = fresh_folder("zerog_cli_basestate");
  const auto r = run("basestate " + write_case("bs.toml", kValid).string() + " --set continuum.grid=[32,32] --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(out);
  for (const char* key : {"P_tilde", "T_min", "T_max", "T_center", "newton_iterations", "linear_iterations", "wall_seconds", "grid"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_LT(std::abs(s["mass_residual"].get<double>()), 1e-10);
  EXPECT_TRUE(fs::exists(out / "basestate.h5") && fs::exists(out / "basestate.xmf") && fs::exists(out / "basestate_bins.h5"));
  EXPECT_EQ(python_load_failures(out, "basestate"), "");
}

TEST(Basestate, SolverOptionsAfterTheSeparatorReachPetsc) {
  const auto file = write_case("opts.toml", kValid).string();
  const std::string out = (fs::temp_directory_path() / "zerog_cli_options").string();
  auto r = run("basestate " + file + " --set continuum.grid=[16,16] --overwrite --out " + out + " -- -base_pc_type lu -base_snes_converged_reason");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Nonlinear base_ solve converged"), std::string::npos) << r.output;
  r = run("basestate " + file + " --overwrite --out " + out + " -- -base_pc_type nonsense");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("options after --: Unable to find requested PC type nonsense"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(Basestate, NoSolutionIsAFailureWithTheReason) {
  // Past the fold (a large, strongly dissipative box) and where kappa* - mu* <= 0.
  auto r = run("basestate " + write_case("fold.toml", kValid).string() +
               " --set physics.L_over_lambda=200 --set physics.alpha=0.5 --set physics.alpha_w=0 --set continuum.grid=[24,24]"
               " --overwrite --out " + (fs::temp_directory_path() / "zerog_cli_fold").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no hydrostatic base state found"), std::string::npos) << r.output;
  r = run("basestate " + write_case("singular.toml", kValid).string() + " --set physics.alpha=0.3 --overwrite --out " +
          (fs::temp_directory_path() / "zerog_cli_singular").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("kappa* - mu*"), std::string::npos) << r.output;
}

TEST(Stability, WritesSpectrumModesAndPlotsAndTakesSlepcOptions) {
  const fs::path out = fresh_folder("zerog_cli_stability");
  const auto file = write_case("stab.toml", kValid).string();
  auto r = run("stability " + file + " --set continuum.grid=[24,24] --out " + out.string() + " -- -stab_eps_nev 12");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(out);
  EXPECT_EQ(s["eigenvalues"].size(), 12u);  // the nev asked for, not every pair that converged
  // The terminal names the modes as stability.h5 does, says what the particle-number mode is
  // and gives a verdict (this box is stable: docs/validation.md).
  EXPECT_NE(r.output.find("mode0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a mode of the box"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("verdict: stable: of the 12 eigenvalues nearest zero"), std::string::npos) << r.output;
  EXPECT_EQ(s["verdict"].get<std::string>().rfind("verdict: stable", 0), 0u) << s["verdict"];
  const auto mode0 = r.output.substr(r.output.find("\nmode0") + 1, r.output.find('\n', r.output.find("\nmode0") + 1) -
                                                                      r.output.find("\nmode0") - 1);
  EXPECT_NE(mode0.find("leading"), std::string::npos) << mode0;
  ASSERT_TRUE(s["leading"].is_object());
  for (const char* key : {"re", "im", "sector", "residual", "conserved"}) EXPECT_TRUE(s["leading"].contains(key)) << key;
  int zero_modes = 0;
  for (const auto& m : s["eigenvalues"]) zero_modes += m["conserved"] == "particle number";
  EXPECT_EQ(zero_modes, 1);
  EXPECT_TRUE(fs::exists(out / "stability.h5") && fs::exists(out / "stability.xmf"));
  ASSERT_EQ(run("plot " + out.string()).status, 0);
  for (const char* png : {"spectrum.png", "modes.png"}) EXPECT_TRUE(fs::exists(out / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(out, "stability"), "");
  r = run("stability " + file + " --set continuum.grid=[8,8] --overwrite --out " + out.string() + " -- -stab_st_type nonsense");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("options after --"), std::string::npos) << r.output;
}

TEST(Stability, BadInputExitsTwo) {
  const auto file = write_case("stab_bad.toml", kValid).string();
  const std::string out = " --overwrite --out " + (fs::temp_directory_path() / "zerog_cli_stability_bad").string();
  auto r = run("stability " + file + " --set continuum.grid=[2,2]" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("continuum.grid = [2, 2]"), std::string::npos) << r.output;
  r = run("stability " + file + " --set walls.y=periodic --set walls.x=inelastic" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("physics.alpha_w = 0.6"), std::string::npos) << r.output;
  r = run("threshold " + file + " --alpha 0" + out);
  EXPECT_EQ(r.status, 2) << r.output;
}

TEST(Threshold, KilledSearchResumesWithoutRedoingFinishedEntries) {
  const auto file = write_case("threshold.toml", kValid).string();
  const fs::path whole = fs::temp_directory_path() / "zerog_cli_threshold_whole",
                 killed = fs::temp_directory_path() / "zerog_cli_threshold_killed";
  fs::remove_all(whole);
  fs::remove_all(killed);
  const std::string options = " --alpha 0.8,0.9,1 --steps 4 --set continuum.grid=[24,24]";
  const auto first = run("threshold " + file + options + " --out " + whole.string());
  ASSERT_EQ(first.status, 0) << first.output;
  // Progress: each scanned value's leading growth rate, named by its entry.
  EXPECT_NE(first.output.find("alpha=0.9: alpha_w = 1: leading Re s = "), std::string::npos) << first.output;

  const std::string exe = ZEROG_EXE, out = killed.string();
  std::vector<std::string> args{exe, "threshold", file, "--alpha", "0.8,0.9,1", "--steps", "4", "--set",
                                "continuum.grid=[24,24]", "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  const auto partial = killed / "thresholds.partial.json";
  for (int wait = 0; wait < 3000 && !fs::exists(partial); ++wait) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(fs::exists(partial)) << "no entry finished before the kill";
  ASSERT_FALSE(fs::exists(killed / "summary.json")) << "the search finished before the kill: make it longer";
  const auto before = read_json_file(partial)["entries"];

  // Entries of another search (here --steps) are not reused for this one.
  const fs::path other = fresh_folder("zerog_cli_threshold_other");
  fs::create_directories(other);
  fs::copy_file(partial, other / "thresholds.partial.json");
  const auto changed = run("threshold " + file + " --alpha 0.8,0.9,1 --steps 5 --set continuum.grid=[24,24] --out " +
                           other.string());
  ASSERT_EQ(changed.status, 0) << changed.output;
  EXPECT_NE(changed.output.find("--steps = 4 here, 5 requested): its entries are not reused"), std::string::npos)
      << changed.output;
  for (const auto& e : read_summary(other)["thresholds"])
    for (const auto& [key, entry] : before.items()) EXPECT_NE(e["wall_seconds"], entry["wall_seconds"]) << key;

  ASSERT_EQ(run("threshold " + file + options + " --out " + out).status, 0);
  const auto a = read_summary(whole)["thresholds"], b = read_summary(killed)["thresholds"];
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    auto x = a[k], y = b[k];
    x.erase("wall_seconds"), y.erase("wall_seconds");
    EXPECT_EQ(x, y) << k;  // same numbers: the search is deterministic
  }
  for (const auto& [key, entry] : before.items()) {  // finished entries reused, not recomputed
    bool found = false;
    for (const auto& e : b) found |= e["wall_seconds"] == entry["wall_seconds"];
    EXPECT_TRUE(found) << key;
  }
  EXPECT_FALSE(fs::exists(partial));
  ASSERT_EQ(run("plot " + out).status, 0);
  for (const char* png : {"growth.png", "threshold.png"}) EXPECT_TRUE(fs::exists(killed / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(killed, "threshold"), "");
}

TEST(Compare, EquilibriumParticlesAgreeWithTheUniformBaseState) {
  // alpha = alpha_w = 1: particles and continuum are both uniform at T_wall and n_bar.
  const auto file = write_case("equilibrium.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 1\nalpha_w = 1\n"
                                                   "[particles]\nwarmup = 200\nsample = 8000\ngrid = [8, 8]\n"
                                                   "[continuum]\ngrid = [32, 32]\n");
  const fs::path base = fresh_folder("zerog_cli_cmp");
  ASSERT_EQ(run("simulate --quiet " + file.string() + " --out " + (base / "run").string()).status, 0);
  ASSERT_EQ(run("basestate " + file.string() + " --out " + (base / "base").string()).status, 0);
  const auto r = run("compare " + (base / "run").string() + " " + (base / "base").string() + " --out " + (base / "cmp").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(base / "cmp")["comparison"];
  for (const char* region : {"bulk", "left", "right", "bottom", "top"}) {
    const auto& T = s["T"][region];
    EXPECT_LE(std::abs(T["relative_difference"].get<double>()), 4 * T["error"].get<double>()) << "T " << region;
  }
  // Centres cannot enter the sigma/2 strips along the walls, so the bulk holds the N disks
  // at N / (L - 1)^2, above the continuum's N / L^2 (the wall bins are below it).
  const double L = read_summary(base / "run")["L_sigma"].get<double>();
  const auto& n = s["n"]["bulk"];
  EXPECT_NEAR(n["relative_difference"].get<double>(), L * L / ((L - 1) * (L - 1)) - 1, 4 * n["error"].get<double>());
  EXPECT_TRUE(fs::exists(base / "cmp" / "report.md"));
  EXPECT_TRUE(fs::exists(base / "cmp" / "plots" / "basestate_vs_particles.png"));
  EXPECT_EQ(python_load_failures(base / "cmp", "compare"), "");
  EXPECT_EQ(run("compare " + (base / "base").string() + " " + (base / "run").string() + " --out " + (base / "bad").string()).status, 2);
}

/// sweep.json without the wall-clock figures, which differ between runs.
/// A sweep's aggregate without what differs between two runs of it: the points' wall time
/// and the paths of the folder's own copies of the sweep file and case.
nlohmann::json without_timing(nlohmann::json sweep) {
  for (auto& p : sweep["points"]) p.erase("wall_seconds");
  sweep.erase("sweep_file"), sweep.erase("base_case");
  return sweep;
}

TEST(Sweep, ResumesWithoutRerunningFinishedPoints) {
  const fs::path out = fresh_folder("zerog_cli_sweep");
  const std::string sweep = std::string(CASES_DIR) + "/quick-sweep.toml";
  const std::string fast = " --quiet --out " + out.string();
  auto r = run("sweep " + sweep + fast);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto first = without_timing(read_json_file(out / "sweep.json"));
  ASSERT_EQ(first["points"].size(), 3u);
  // Lose one point; the others must be kept as they are.
  const fs::path lost = out / "points" / first["points"][1]["name"].get<std::string>();
  const fs::path kept = out / "points" / first["points"][0]["name"].get<std::string>() / "summary.json";
  const auto kept_time = fs::last_write_time(kept);
  fs::remove_all(lost);
  r = run("sweep " + sweep + fast);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(fs::last_write_time(kept), kept_time);
  EXPECT_EQ(without_timing(read_json_file(out / "sweep.json")), first);
  ASSERT_EQ(run("plot " + out.string()).status, 0);
  bool map = false;
  for (const auto& f : fs::directory_iterator(out / "plots")) map = map || f.path().filename().string().rfind("map_L", 0) == 0;
  EXPECT_TRUE(map);
  EXPECT_EQ(python_load_failures(out, "sweep"), "");
}

TEST(Sweep, KeepsItsFilesAndCommandLineAndWorksWhenTheOriginalsMove) {
  const fs::path dir = fresh_folder("zerog_cli_sweep_kept");
  fs::create_directories(dir / "inputs");
  fs::copy_file(std::string(CASES_DIR) + "/quick-sweep.toml", dir / "inputs" / "sweep.toml");
  fs::copy_file(std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml", dir / "inputs" / "small-alpha0.9-alphaw0.7.toml");
  const fs::path out = dir / "out";
  const std::string set = " --set particles.sample=2000 --quiet --out " + out.string();
  auto r = run("sweep " + (dir / "inputs" / "sweep.toml").string() + set);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "sweep.toml") && fs::exists(out / "base_case.toml"));
  const auto aggregate = read_json_file(out / "sweep.json");
  EXPECT_EQ(aggregate["set"], nlohmann::json::array({"particles.sample=2000"}));
  EXPECT_EQ(fs::path(aggregate["sweep_file"].get<std::string>()), fs::absolute(out / "sweep.toml"));
  const fs::path kept = out / "points" / aggregate["points"][0]["name"].get<std::string>() / "summary.json";
  EXPECT_EQ(read_json_file(kept)["parameters"]["particles"]["sample"]["value"], 2000);
  const auto kept_time = fs::last_write_time(kept);
  // The originals gone: the folder's own copies resume it (nothing rerun) and compare it.
  fs::remove_all(dir / "inputs");
  r = run("sweep " + (out / "sweep.toml").string() + set);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(fs::last_write_time(kept), kept_time);
  r = run("compare " + out.string() + " --continuum-grid 8 --steps 2 --nev 4 --out " + (dir / "compare").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(Flow, WritesFieldsAndSummaryPlotsAndComparesWithParticles) {
  const auto file = write_case("flow.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.5\n"
                                            "[particles]\nwarmup = 200\nsample = 4000\ngrid = [8, 8]\n"
                                            "[continuum]\ngrid = [24, 24]\nwalls = \"kinetic\"\n");
  const fs::path base = fresh_folder("zerog_cli_flow");
  auto r = run("flow " + file.string() + " --out " + (base / "flow").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Progress: each Newton iteration's residual, then where the outputs are; none with --quiet.
  EXPECT_NE(r.output.find("zerog flow: Newton 1: residual "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("outputs: " + (base / "flow").string() + " (flow.h5"), std::string::npos) << r.output;
  const auto quiet = run("flow " + file.string() + " --quiet --out " + (base / "quiet").string());
  ASSERT_EQ(quiet.status, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("Newton 1"), std::string::npos) << quiet.output;
  const auto s = read_summary(base / "flow");
  for (const char* key : {"model", "walls", "u_max", "n_cells", "cells", "n_flow_centers", "flow_centers", "T_min",
                          "T_max", "T_center", "P_tilde", "normal_stress_difference_bulk", "newton_iterations",
                          "continuation_steps", "residual", "wall_seconds", "grid", "bins"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["walls"], "kinetic");
  EXPECT_EQ(s["model"], "navier-stokes");
  EXPECT_LT(s["residual"].get<double>(), 1e-8);
  EXPECT_GT(s["u_max"].get<double>(), 0.0);  // creep drives a flow wherever the thermal walls' T varies
  for (const char* h5 : {"flow.h5", "flow.xmf", "flow_bins.h5"}) EXPECT_TRUE(fs::exists(base / "flow" / h5)) << h5;
  ASSERT_EQ(run("plot " + (base / "flow").string()).status, 0);
  for (const char* png : {"temperature.png", "vorticity.png", "density.png", "profiles.png"})
    EXPECT_TRUE(fs::exists(base / "flow" / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(base / "flow", "flow"), "");
  ASSERT_EQ(run("simulate --quiet " + file.string() + " --out " + (base / "run").string()).status, 0);
  r = run("compare " + (base / "run").string() + " " + (base / "flow").string() + " --out " + (base / "cmp").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto c = read_summary(base / "cmp");
  EXPECT_EQ(c["kind"], "flow");
  for (const char* field : {"u_x", "u_y", "normal_stress_difference"}) EXPECT_TRUE(c["flow"].contains(field)) << field;
  for (const char* side : {"particles", "continuum"})
    for (const char* key : {"u_max", "n_cells", "cells", "n_flow_centers", "flow_centers", "lower_left_sign"})
      EXPECT_TRUE(c["structure"][side].contains(key)) << side << " " << key;
  EXPECT_TRUE(fs::exists(base / "cmp" / "plots" / "flow_vs_particles.png"));
  EXPECT_EQ(python_load_failures(base / "cmp", "compare"), "");
  // docs/python.md's example, on this run and flow.
  EXPECT_EQ(python_test_failures("doc_example.py", (base / "run").string() + " " + (base / "flow").string() + " " +
                                                       (base / "doc_example").string()), "");
}

TEST(Labels, EveryContinuumOutputNamesItsModel) {
  // An R13 flow, its stability and its comparison with particles each say R13 (they said
  // "Navier-Stokes" or nothing of the model).
  const auto file = write_case("labels.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.5\n"
                                              "[particles]\nwarmup = 100\nsample = 500\ngrid = [6, 6]\n"
                                              "[continuum]\ngrid = [12, 12]\nwalls = \"kinetic\"\nmodel = \"r13\"\n")
                        .string();
  const fs::path base = fresh_folder("zerog_cli_labels");
  auto r = run("flow " + file + " --out " + (base / "flow").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("R13, kinetic walls: u_max = "), std::string::npos) << r.output;
  EXPECT_EQ(read_summary(base / "flow")["model_label"], "R13, kinetic walls");
  r = run("stability " + file + " --start " + (base / "flow").string() + " --nev 2 --modes 0 --out " +
          (base / "stability").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_summary(base / "stability")["model_label"], "R13, kinetic walls");
  ASSERT_EQ(run("simulate --quiet " + file + " --out " + (base / "run").string()).status, 0);
  r = run("compare " + (base / "run").string() + " " + (base / "flow").string() + " --out " + (base / "cmp").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto context = read_summary(base / "cmp")["context"];
  EXPECT_EQ(context["model"], "r13");
  EXPECT_EQ(context["model_label"], "R13, kinetic walls");
  const std::string text = read_text(base / "cmp" / "report.md");
  EXPECT_NE(text.find("(R13, kinetic walls)"), std::string::npos) << text.substr(0, 400);
}

TEST(Compare, OtherPhysicsIsRefusedOrRecordedWhenAllowed) {
  // A run at alpha_w = 0.5 against a flow at 0.7: refused (exit 2, naming the key and both
  // values); with --allow-mismatch compared, the difference in summary.json and report.md.
  const auto file = write_case("mismatch.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.5\n"
                                                "[particles]\nwarmup = 50\nsample = 300\ngrid = [6, 6]\n"
                                                "[continuum]\ngrid = [8, 8]\n")
                        .string();
  const fs::path base = fresh_folder("zerog_cli_mismatch");
  ASSERT_EQ(run("simulate --quiet " + file + " --out " + (base / "run").string()).status, 0);
  ASSERT_EQ(run("flow " + file + " --set physics.alpha_w=0.7 --out " + (base / "flow").string()).status, 0);
  const std::string compare = "compare " + (base / "run").string() + " " + (base / "flow").string() + " --out ";
  auto r = run(compare + (base / "refused").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("physics.alpha_w = 0.5 in the particle run, 0.7 in the flow"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(base / "refused" / "summary.json"));
  r = run(compare + (base / "allowed").string() + " --allow-mismatch");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto mismatch = read_summary(base / "allowed")["context"]["mismatch"];
  ASSERT_EQ(mismatch.size(), 1u) << mismatch.dump();
  EXPECT_EQ(mismatch[0]["key"], "physics.alpha_w");
  const std::string text = read_text(base / "allowed" / "report.md");
  EXPECT_NE(text.find("**Not the same physics**"), std::string::npos) << text.substr(0, 400);
}

TEST(Flow, StartsFromAnEarlierFlowOnAnotherGrid) {
  // Kinetic Navier-Stokes has one steady flow here: Newton from a coarser grid's flow
  // (interpolated) finds the same one as from the base state.
  const auto file = write_case("flow_start.toml", "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.5\n"
                                                  "[continuum]\ngrid = [20, 20]\nwalls = \"kinetic\"\n").string();
  const fs::path base = fresh_folder("zerog_cli_flow_start");
  ASSERT_EQ(run("flow " + file + " --set continuum.grid=[12,12] --out " + (base / "coarse").string()).status, 0);
  ASSERT_EQ(run("flow " + file + " --out " + (base / "direct").string()).status, 0);
  auto r = run("flow " + file + " --start " + (base / "coarse").string() + " --out " + (base / "started").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto direct = read_summary(base / "direct"), started = read_summary(base / "started");
  EXPECT_EQ(started["start"], (base / "coarse").string());
  EXPECT_TRUE(direct["start"].is_null());
  for (const char* key : {"T_center", "T_min", "u_max", "P_tilde"})
    EXPECT_NEAR(started[key].get<double>(), direct[key].get<double>(), 1e-9 * std::abs(direct[key].get<double>()))
        << key;
  r = run("flow " + file + " --start " + (base / "nowhere").string() + " --out " + (base / "bad").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no flow.h5 there; accepted: the output folder of zerog flow"), std::string::npos)
      << r.output;
}

TEST(Flow, BadInputExitsTwo) {
  const auto file = write_case("flow_bad.toml", kValid).string();
  const std::string out = " --overwrite --out " + (fs::temp_directory_path() / "zerog_cli_flow_bad").string();
  for (const char* command : {"flow ", "basestate "}) {
    auto r = run(command + file + " --set continuum.grid=[1,1]" + out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("continuum.grid = [1, 1]: accepted [nx, ny], two integers from 4"), std::string::npos)
        << r.output;
  }
  auto r = run("flow " + file + " --set continuum.walls=slippery" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("continuum.walls = \"slippery\": accepted \"fixed\""), std::string::npos) << r.output;
  r = run("flow " + file + " --set continuum.model=grad13" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("continuum.model = \"grad13\""), std::string::npos) << r.output;
  r = run("flow " + file + " --set continuum.model=r13 --set continuum.walls=kinetic --set continuum.grid=[5,5]" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("at least 6 cells a side with continuum.model = \"r13\""), std::string::npos) << r.output;
  r = run("flow " + file + " --set continuum.model=r12" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("continuum.model = \"r12\": did you mean \"r13\"? accepted \"navier-stokes\", \"grad13\""),
            std::string::npos)
      << r.output;
  r = run("flow " + file + " --set walls.y=periodic --set walls.x=periodic --set physics.alpha_w=1" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("a steady flow needs a pair of thermal walls"), std::string::npos) << r.output;
  r = run("basestate " + file + " --set continuum.walls=kinetic" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("zerog flow"), std::string::npos) << r.output;
}

TEST(Compare, QuickSweepAgainstNavierStokesEndToEnd) {
  // The whole chain: particle sweep (sweep.json, sweep.h5), every point against its base
  // state, the particle thresholds beside the continuum search, the report and the maps.
  const fs::path sweep = fs::temp_directory_path() / "zerog_cli_chain", out = fs::temp_directory_path() / "zerog_cli_chain_cmp";
  fs::remove_all(sweep);
  fs::remove_all(out);
  ASSERT_EQ(run("sweep " + std::string(CASES_DIR) + "/quick-sweep.toml --quiet --out " + sweep.string()).status, 0);
  EXPECT_TRUE(fs::exists(sweep / "sweep.h5"));
  const auto r = run("compare " + sweep.string() + " --continuum-grid 16 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = read_summary(out);
  ASSERT_EQ(s["points"].size(), 3u);
  ASSERT_EQ(s["thresholds"].size(), 2u);  // alpha = 0.9 and the baseline's alpha = 1
  for (const auto& t : s["thresholds"]) {
    EXPECT_TRUE(t["continuum"]["status"].is_string());
    EXPECT_TRUE(t["particles"].contains("alpha_w_th"));
  }
  for (const auto& p : s["points"]) {
    if (p["alpha"] != 1.0 || p["alpha_w"] != 1.0) continue;
    // Equilibrium: particles and continuum both uniform at T0.
    const auto& T = p["fields"]["T"]["bulk"];
    EXPECT_LE(std::abs(T["relative_difference"].get<double>()), 3 * T["error"].get<double>()) << T;
  }
  const std::string report = read_text(out / "report.md");
  EXPECT_NE(report.find("## Onset thresholds"), std::string::npos);
  for (const char* png : {"fields_vs_knudsen.png", "map_L1.877.png"}) EXPECT_TRUE(fs::exists(out / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(out, "compare"), "");

  // Continuum thresholds of another case (kinetic walls, the sweep's are fixed) are not taken for the sweep's.
  const fs::path kinetic = fresh_folder("zerog_cli_chain_kinetic");
  ASSERT_EQ(run("threshold " + std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml --steps 2 --set continuum.grid=[16,16] "
                "--set continuum.walls=kinetic --out " + kinetic.string()).status, 0);
  const auto refused = run("compare " + sweep.string() + " --continuum-grid 16 --continuum " + kinetic.string() +
                           " --overwrite --out " + out.string());
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("its thresholds are of another case ("), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("continuum.walls = \"kinetic\" here, \"fixed\" requested)"), std::string::npos)
      << refused.output;

  // The onset side by side: a continuum sweep of the same grid (kinetic Navier-Stokes) beside
  // the particle sweep; one of other physics is refused, naming the key.
  const fs::path model = fresh_folder("zerog_cli_chain_continuum"), side = fresh_folder("zerog_cli_chain_side");
  const std::string continuum_sweep = "sweep " + std::string(CASES_DIR) + "/quick-sweep.toml --continuum --quiet "
                                      "--set continuum.walls=kinetic --set continuum.grid=[16,16] --out ";
  ASSERT_EQ(run(continuum_sweep + model.string()).status, 0);
  auto side_run = run("compare " + sweep.string() + " " + model.string() + " --out " + side.string());
  ASSERT_EQ(side_run.status, 0) << side_run.output;
  const auto sides = read_summary(side);
  EXPECT_EQ(sides["kind"], "sweep_side_by_side");
  EXPECT_EQ(sides["model_label"], "Navier-Stokes, kinetic walls");
  ASSERT_EQ(sides["columns"].size(), 2u);
  for (const auto& curve : sides["curves"])
    for (const auto& p : curve["points"]) {
      ASSERT_TRUE(p["continuum"].is_number()) << p;
      if (p["ratio"].is_number())  // only where the particles' amplitude is a flow
        EXPECT_NEAR(p["ratio"].get<double>(), p["continuum"].get<double>() / p["particles"].get<double>(), 1e-12);
      else
        EXPECT_LT(std::abs(p["particles"].get<double>()), sides["significance"].get<double>() * p["particles_error"].get<double>());
    }
  EXPECT_NE(read_text(side / "report.md").find("## Onset per column"), std::string::npos);
  for (const char* png : {"side_by_side_four_cell_L1.877.png", "side_by_side_eight_cell_L1.877.png", "curves_L1.877.png"})
    EXPECT_TRUE(fs::exists(side / "plots" / png)) << png;
  EXPECT_EQ(python_load_failures(side, "compare"), "");
  const fs::path hotter = fresh_folder("zerog_cli_chain_hotter");
  ASSERT_EQ(run(continuum_sweep + hotter.string() + " --set physics.T_wall=1.5").status, 0);
  const auto mismatch = run("compare " + sweep.string() + " " + hotter.string() + " --out " + fresh_folder("zerog_cli_chain_bad").string());
  EXPECT_EQ(mismatch.status, 2) << mismatch.output;
  EXPECT_NE(mismatch.output.find("are not of the same physics"), std::string::npos) << mismatch.output;
  EXPECT_NE(mismatch.output.find("physics.T_wall"), std::string::npos) << mismatch.output;
}

TEST(ContinuumSweep, FollowsEachColumnResumesAndAgreesWithADirectSolve) {
  const fs::path out = fresh_folder("zerog_cli_continuum_sweep");
  const std::string command = "sweep " + std::string(CASES_DIR) + "/quick-sweep.toml --continuum --set "
                              "continuum.walls=kinetic --set continuum.grid=[16,16] --out " + out.string();
  auto r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("3 points in 2 columns"), std::string::npos) << r.output;
  const auto sweep = read_json_file(out / "continuum_sweep.json");
  ASSERT_EQ(sweep["points"].size(), 3u);
  const nlohmann::json* followed = nullptr;
  for (const auto& p : sweep["points"]) {
    for (const char* key : {"u_max", "amplitudes", "n_cells", "T_center", "normal_stress_difference_bulk",
                            "growth_rate", "stable", "newton_iterations", "wall_seconds", "start"})
      EXPECT_TRUE(p.contains(key)) << key << " " << p;
    if (p["alpha"] == 0.9 && p["alpha_w"] == 0.4) followed = &p;
  }
  ASSERT_NE(followed, nullptr);
  EXPECT_EQ((*followed)["start"]["from"], "neighbour");  // from alpha_w = 1, down the column
  // Where the steady state is unique, the branch followed is the state a direct solve finds.
  const fs::path direct = out.parent_path() / "zerog_cli_continuum_direct";
  fs::remove_all(direct);
  // The point's case: the sweep's box (the base case's derived L/lambda, set as L_over_lambda).
  const auto flow = run("flow " + std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml --set physics.alpha_w=0.4 "
                        "--set physics.L_over_lambda=" + (*followed)["L_over_lambda"].dump() + " "
                        "--set continuum.walls=kinetic --set continuum.grid=[16,16] --set particles.warmup=500 "
                        "--set particles.sample=6000 --quiet --out " + direct.string());
  ASSERT_EQ(flow.status, 0) << flow.output;
  const auto d = read_summary(direct);
  EXPECT_NEAR((*followed)["T_center"].get<double>(), d["T_center"].get<double>(), 1e-9 * d["T_center"].get<double>());
  EXPECT_NEAR((*followed)["u_max"].get<double>(), d["bins"]["u_max"].get<double>(), 1e-6 * d["bins"]["u_max"].get<double>());
  // Run again: every point is kept; on another grid every point is solved again, saying why.
  const fs::path kept = out / "points" / (*followed)["name"].get<std::string>() / "summary.json";
  const auto kept_time = fs::last_write_time(kept);
  r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(fs::last_write_time(kept), kept_time);
  EXPECT_NE(r.output.find("finished, kept"), std::string::npos) << r.output;
  EXPECT_EQ(read_json_file(out / "continuum_sweep.json")["points"], sweep["points"]);
  EXPECT_EQ(python_load_failures(out, "continuum_sweep"), "");
  ASSERT_EQ(run("plot " + out.string()).status, 0);
  EXPECT_TRUE(fs::exists(out / "plots" / "continuum_map_L1.877.png"));
  std::string other = command;
  other.replace(other.find("[16,16]"), 7, "[12,12]");
  r = run(other);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("solving again: it is of another case (continuum.grid"), std::string::npos) << r.output;
}

TEST(ContinuumSweep, FitsEachColumnWithItsMeasuredDiscretisationError) {
  // Kinetic Navier-Stokes in the small box on 16^2: the creep-driven flow starts at alpha_w = 1
  // (A at 0.95 is thousands of its discretisation errors from zero), so the fits of zerog
  // onset, with the error measured by one refinement (the column's strongest flow on 8^2),
  // must find no threshold.
  const fs::path base = fresh_folder("zerog_cli_continuum_fits");
  write_case_in("zerog_cli_continuum_fits", "small.toml", read_text(std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml"));
  std::ofstream(base / "column.toml") << "case = \"small.toml\"\nalpha = [0.9]\nalpha_w = [1.0, 0.95, 0.9, 0.85, 0.8, 0.7]\n";
  const auto r = run("sweep " + (base / "column.toml").string() + " --continuum --quiet --set continuum.walls=kinetic "
                     "--set continuum.grid=[16,16] --out " + (base / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto sweep = read_json_file(base / "out" / "continuum_sweep.json");
  bool fitted = false;
  for (const auto& column : sweep["columns"]) {
    if (column["alpha"] != 0.9) continue;
    ASSERT_TRUE(fs::exists(base / "out" / "columns" / "L1.87733_alpha0.9.json"));
    for (const auto& fit : column["fits"]) {
      EXPECT_GT(fit["relative_error"].get<double>(), 0.0) << fit;
      EXPECT_LT(fit["relative_error"].get<double>(), 0.2) << fit;
      EXPECT_EQ(fit["verdict"], "no threshold") << fit["reason"];
      fitted = true;
    }
  }
  EXPECT_TRUE(fitted) << sweep["columns"];
}

TEST(ContinuumSweep, ReportsTheCrossingTheThresholdSearchBisectsAndWhereABranchEnds) {
  // Fixed-wall Navier-Stokes in the large box on 16^2: at alpha = 0.77 the leading growth
  // rate turns positive between alpha_w = 1 and 0.8, where zerog threshold's bisection (an
  // independent search, to 1e-3) puts it; at 36 lambda and alpha = 0.9 the base state ends
  // between alpha_w = 0.8 and 0.6 (no state at 0.6 from any start).
  const fs::path base = fresh_folder("zerog_cli_continuum_events");
  const auto file = write_case_in("zerog_cli_continuum_events", "base.toml", kValid);
  std::ofstream(base / "crossing.toml") << "case = \"base.toml\"\nalpha = [0.77]\nalpha_w = [1.0, 0.8]\n";
  std::ofstream(base / "fold.toml") << "case = \"base.toml\"\nL_over_lambda = [36.0]\nalpha = [0.9]\n"
                                       "alpha_w = [1.0, 0.8, 0.6]\n";
  nlohmann::json columns = nlohmann::json::array();
  for (const std::string name : {"crossing", "fold"}) {
    const auto r = run("sweep " + (base / (name + ".toml")).string() + " --continuum --quiet "
                       "--set continuum.grid=[16,16] --out " + (base / name).string());
    ASSERT_EQ(r.status, 0) << r.output;
    const auto sweep = read_json_file(base / name / "continuum_sweep.json");
    for (const auto& column : sweep["columns"]) columns.push_back(column);
  }
  const auto r = run("threshold " + file.string() + " --alpha 0.77 --set continuum.grid=[16,16] --quiet --out " +
                     (base / "threshold").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const double bisected = read_summary(base / "threshold")["thresholds"][0]["alpha_w_th"].get<double>();
  bool crossing = false, branch_end = false;
  for (const auto& column : columns) {
    const double L = column["L_over_lambda"].get<double>(), alpha = column["alpha"].get<double>();
    for (const auto& e : column["events"]) {
      if (L < 20 && alpha == 0.77 && e["kind"] == "crossing" && e["between"] == nlohmann::json{1.0, 0.8}) {
        crossing = true;
        EXPECT_EQ(e["as_alpha_w_falls"], "loses stability");
        EXPECT_GT(bisected, 0.8);
        EXPECT_LT(bisected, 1.0);
        // Linear interpolation over the bracket: within a quarter of its width of the bisection.
        EXPECT_NEAR(e["alpha_w_th"].get<double>(), bisected, 0.05) << e;
      }
      if (L > 20 && alpha == 0.9 && e["kind"] == "branch_end") {
        branch_end = true;
        EXPECT_EQ(e["from_alpha_w"], 0.8);
        EXPECT_GT(e["last_alpha_w"].get<double>(), 0.6);
        EXPECT_LT(e["last_alpha_w"].get<double>(), 0.8);
      }
    }
  }
  EXPECT_TRUE(crossing) << columns;
  EXPECT_TRUE(branch_end) << columns;
}

TEST(Sweep, FailedPointIsRecordedReportedAndNotRerun) {
  // alpha = 0.3 without the TC model collapses within a second; the sweep goes on.
  const fs::path folder = fresh_folder("zerog_cli_sweep_failure");
  fs::create_directories(folder);
  std::ofstream(folder / "sweep.toml") << "case = \"" << CASES_DIR << "/large-alpha0.9-alphaw0.6.toml\"\n"
                                       << "L_over_lambda = [6]\nalpha = [0.3]\nalpha_w = [0.1]\n[set]\n"
                                       << "\"particles.warmup\" = 200\n\"particles.sample\" = 1500\n"
                                       << "\"particles.grid\" = [6, 6]\n";
  const std::string command = "sweep " + (folder / "sweep.toml").string() + " --quiet --out " + (folder / "out").string();
  auto r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path failed = folder / "out" / "points" / "L6_alpha0.3_alphaw0.1_r0" / "failed.json";
  ASSERT_TRUE(fs::exists(failed));
  const auto j = read_json_file(folder / "out" / "sweep.json");
  int failures = 0;
  for (const auto& p : j["points"])
    if (p.contains("failure")) {
      ++failures;
      EXPECT_NE(p["failure"].get<std::string>().find("inelastic collapse"), std::string::npos);
      EXPECT_TRUE(p["indicator"].is_null());
    }
  EXPECT_EQ(failures, 1);
  const auto recorded = fs::last_write_time(failed);
  ASSERT_EQ(run(command).status, 0);
  EXPECT_EQ(fs::last_write_time(failed), recorded);  // not rerun
}

TEST(Sweep, KilledSweepResumesToTheSameAggregate) {
  const fs::path whole = fs::temp_directory_path() / "zerog_cli_sweep_whole", killed = fs::temp_directory_path() / "zerog_cli_sweep_killed";
  fs::remove_all(whole);
  fs::remove_all(killed);
  const std::string sweep = std::string(CASES_DIR) + "/quick-sweep.toml";
  ASSERT_EQ(run("sweep " + sweep + " --quiet --out " + whole.string()).status, 0);
  const std::string exe = ZEROG_EXE, out = killed.string();
  std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>("sweep"), const_cast<char*>(sweep.c_str()),
                          const_cast<char*>("--quiet"), const_cast<char*>("--out"), const_cast<char*>(out.c_str()), nullptr};
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(4500));  // inside the second point
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 1) << "the sweep finished before the signal: make it longer";
  ASSERT_FALSE(fs::exists(killed / "sweep.json"));
  // The interrupted point's checkpoint damaged: that point starts again, with a message.
  int damaged = 0;
  for (const auto& point : fs::directory_iterator(killed / "points"))
    if (fs::exists(point.path() / "checkpoint.bin")) {
      std::fstream file(point.path() / "checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
      file.seekp(static_cast<std::streamoff>(fs::file_size(point.path() / "checkpoint.bin") / 2));
      file.put('\x5a');
      ++damaged;
    }
  ASSERT_EQ(damaged, 1);
  const auto r = run("sweep " + sweep + " --quiet --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("truncated or damaged"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the point starts again"), std::string::npos) << r.output;
  EXPECT_EQ(without_timing(read_json_file(killed / "sweep.json")), without_timing(read_json_file(whole / "sweep.json")));
}

/// A summary without what differs between two runs of the same numbers: the clock's figures
/// and how the run came about.
nlohmann::json without_clock(nlohmann::json s) {
  for (const char* key : {"wall_seconds", "collisions_per_second", "events_per_second", "sampling_fraction", "resumed",
                          "extended_from"})
    s.erase(key);
  return s;
}

TEST(Simulate, ExtendGoesOnExactlyAsTheLongerRunAndRefusesAnythingElse) {
  const auto file = write_case("extend.toml", kSmallRun).string();
  const fs::path base = fresh_folder("zerog_cli_extend");
  for (const std::string sample : {"particles.sample=", "particles.sample_time="}) {
    const bool by_time = sample.find("time") != std::string::npos;
    const std::string shorter = sample + (by_time ? "1.5e5" : "600"), longer = sample + (by_time ? "3e5" : "1200");
    const fs::path whole = base / (by_time ? "whole_time" : "whole"), extended = base / (by_time ? "extended_time" : "extended");
    ASSERT_EQ(run("simulate --quiet " + file + " --set " + longer + " --out " + whole.string()).status, 0);
    ASSERT_EQ(run("simulate --quiet " + file + " --set " + shorter + " --out " + extended.string()).status, 0);
    const auto r = run("simulate --quiet " + file + " --set " + longer + " --extend --out " + extended.string());
    ASSERT_EQ(r.status, 0) << r.output;
    // Every number, the final state's checksum and the time series as the longer run's.
    EXPECT_EQ(without_clock(read_summary(extended)), without_clock(read_summary(whole))) << sample;
    EXPECT_EQ(read_summary(extended)["extended_from"]["sample"]["value"], by_time ? 1.5e5 : 600.0);
    EXPECT_EQ(read_text(extended / "thermo.csv"), read_text(whole / "thermo.csv")) << sample;
  }
  const std::string extended = (base / "extended").string();
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {" --set particles.sample=1200", "particles.sample = 1200: the finished run sampled 1200 already"},
           {" --set particles.sample=2000 --set physics.alpha=0.8", "physics.alpha = 0.9 here, 0.8 requested"},
           {" --set particles.sample_time=1e6", "extend it in the same unit"},
           {" --set particles.sample=2000 --replicas 2", "not with --replicas 2"}}) {
    const auto r = run("simulate --quiet " + file + arguments + " --extend --out " + extended);
    EXPECT_EQ(r.status, 2) << arguments << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << arguments << r.output;
  }
  auto r = run("simulate --quiet " + file + " --set particles.sample=2000 --extend --out " + (base / "none").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("holds no finished run with its final state"), std::string::npos) << r.output;
  r = run("simulate --quiet " + file + " --set particles.sample=2000 --out " + extended);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("or --extend (with a longer sample) to continue it"), std::string::npos) << r.output;
  EXPECT_EQ(python_load_failures(extended, "simulate"), "");
}

TEST(Simulate, ARunStartsFromAnotherRunsConfigurationAndLogsItsBudget) {
  const auto file = write_case("configuration.toml", kSmallRun).string();
  const fs::path base = fresh_folder("zerog_cli_configuration");
  const fs::path first = base / "first", second = base / "second";
  ASSERT_EQ(run("simulate --quiet " + file + " --set particles.sample=600 --set particles.configuration_every=100 --out " +
                first.string()).status, 0);
  const auto a = read_summary(first);
  int frames = 0;
  for (const auto& f : fs::directory_iterator(first / "configurations")) frames += f.path().extension() == ".h5";
  EXPECT_EQ(frames, a["snapshots"].get<int>() / 100);
  // The second run's initial state is the first one's final state, exactly.
  const std::string start = " --set particles.start_from=" + (first / "configuration.h5").string();
  ASSERT_EQ(run("simulate --quiet " + file + start + " --set particles.warmup=0 --set particles.sample=100 --out " +
                second.string()).status, 0);
  const auto b = read_summary(second);
  EXPECT_EQ(b["kinetic_energy_start"], a["kinetic_energy_end"]);
  EXPECT_EQ(b["momentum_start"], a["momentum_end"]);
  EXPECT_EQ(b["parameters"]["particles"]["start_from"], (first / "configuration.h5").string());
  // The time series: the energy budget closes at every row, to round-off, and its first row
  // is the initial state.
  const auto rows = read_thermo(second / "thermo.csv");
  ASSERT_GT(rows.size(), 5u);
  EXPECT_EQ(rows[0].at("kinetic_energy"), b["kinetic_energy_start"].get<double>());
  for (const auto& row : rows) EXPECT_LT(std::abs(row.at("energy_budget_residual")), 1e-9 * b["N"].get<double>()) << row.at("time");
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {" --set particles.start_from=" + (base / "missing.h5").string(), "particles.start_from"},
           {start + " --set physics.L_over_lambda=2.5", "a configuration of 220 disks; the case has N = "},
           {" --set particles.start_from=" + file, "not an HDF5 file"},
           {" --set particles.configuration_every=-1", "particles.configuration_every"}}) {
    const auto r = run("simulate --quiet " + file + arguments + " --out " + (base / "bad").string());
    EXPECT_EQ(r.status, 2) << arguments << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << arguments << r.output;
  }
}

TEST(Simulate, CheckpointOfAnotherCaseIsNotResumed) {
  const fs::path out = fresh_folder("zerog_cli_foreign");
  fs::create_directories(out);
  std::ofstream(out / "checkpoint.bin") << std::string(8, '\0') << "{}";
  const auto r = run("simulate --quiet " + write_case("foreign.toml", kSmallRun).string() + " --out " + out.string());
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
}

}  // namespace

TEST(Onset, AmplitudeCurveEndToEndResumesAndPlots) {
  const fs::path out = fresh_folder("zerog_cli_onset");
  const std::string command = "onset " + std::string(CASES_DIR) +
                              "/small-alpha0.9-alphaw0.7.toml --alpha-w 1,0.7,0.4 --replicas 2 --fit-above 0.3 "
                              "--set particles.warmup=300 --set particles.sample=3000 --quiet --out " + out.string();
  auto r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto first = read_json_file(out / "onset.json");
  ASSERT_EQ(first["points"].size(), 3u);
  ASSERT_EQ(first["fits"].size(), 2u);
  for (const auto& p : first["points"]) {
    ASSERT_EQ(p["amplitudes"].size(), 2u);
    EXPECT_TRUE(p["amplitudes"][0]["error"].is_number());
  }
  EXPECT_TRUE(fs::exists(out / "alphaw0.7" / "replica-1" / "summary.json"));
  // Run again: nothing is rerun and the result is the same.
  const auto kept = fs::last_write_time(out / "alphaw0.7" / "replica-1" / "summary.json");
  r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(fs::last_write_time(out / "alphaw0.7" / "replica-1" / "summary.json"), kept);
  EXPECT_EQ(read_json_file(out / "onset.json")["fits"], first["fits"]);
  // A replica's sampler state damaged (and its point to be combined again): that replica
  // runs again, with a message, to the same result.
  {
    std::fstream file(out / "alphaw0.7" / "replica-1" / "sampler.bin", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    file.put('\x5a');
  }
  fs::remove(out / "alphaw0.7" / "summary.json");
  std::string loud = command;  // with progress lines: the point, then how many are left and when
  loud.erase(loud.find(" --quiet"), 8);
  r = run(loud);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("that replica starts again"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("alpha_w = 0.7 done, 1 of 1 points to run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| ETA 0 s"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "alphaw0.7" / "failed.json"));
  EXPECT_EQ(read_json_file(out / "onset.json")["fits"], first["fits"]);
  ASSERT_EQ(run("plot " + out.string()).status, 0);
  EXPECT_TRUE(fs::exists(out / "plots" / "amplitude_curve.png"));
  EXPECT_EQ(python_load_failures(out, "onset"), "");
  EXPECT_EQ(python_load_failures(out / "alphaw0.7", "simulate"), "");  // a point of replicas
}

TEST(Onset, AdaptiveRoundsAddReplicasUntilTheTargetOrTheBudgetAndResume) {
  // Short runs in the small box: two replicas a point to start; each round adds one replica
  // (one rank) until A at alpha_w = 0.4 has an error of a tenth of it, within 120 s.
  const fs::path out = fresh_folder("zerog_cli_onset_adaptive");
  const std::string command = "onset " + std::string(CASES_DIR) +
                              "/small-alpha0.9-alphaw0.7.toml --alpha-w 1,0.7,0.55,0.4 --replicas 2 --fit-above 0.3 "
                              "--adaptive 120 --target 0.1 --target-alpha-w 0.4 --set particles.warmup=300 "
                              "--set particles.sample=1500 --out " + out.string();
  auto r = run(command);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto state = read_json_file(out / "adaptive.json");
  const auto onset = read_json_file(out / "onset.json");
  EXPECT_EQ(onset["adaptive"], state);
  ASSERT_TRUE(state.contains("outcome")) << state;
  const std::string outcome = state["outcome"];
  int total = 0;
  for (const int k : state["replicas_at"].get<std::vector<int>>()) total += k;
  EXPECT_GT(state["rounds"].size(), 0u) << state;  // two replicas do not reach a tenth
  EXPECT_EQ(static_cast<std::size_t>(total - 8), state["rounds"].size());  // one replica a round, one rank
  // Each point's combined result holds the replicas the rounds gave it.
  for (std::size_t k = 0; k < onset["points"].size(); ++k)
    EXPECT_EQ(onset["points"][k]["replicas"], state["replicas_at"][k]) << k;
  if (outcome.rfind("target met", 0) == 0) {
    const auto& t = state["target_point"];
    EXPECT_LE(t["error"].get<double>(), 0.1 * std::abs(t["A"].get<double>())) << state;
  } else {
    EXPECT_EQ(outcome.rfind("budget spent", 0), 0u) << outcome;
  }
  // Run again: the rounds are done; nothing is added.
  r = run(command + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_json_file(out / "adaptive.json")["replicas_at"], state["replicas_at"]);
  EXPECT_EQ(python_load_failures(out, "onset"), "");
}

TEST(Onset, BadInputExitsTwo) {
  const std::string c = std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml --out " +
                        (fs::temp_directory_path() / "zerog_cli_onset_bad").string();
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--alpha-w 1,1.2", "--alpha-w 1,1.2: '1.2'"},
           {"--alpha-w 1,x", "'x' is not accepted"},
           {"--alpha-w 0.5,0.5", "distinct"},
           {"--replicas 0", "--replicas 0: accepted 1 to 1000"},
           {"--fit-above 2", "--fit-above 2: accepted 0 to 1"}}) {
    const auto r = run("onset " + c + " " + arguments);
    EXPECT_EQ(r.status, 2) << arguments << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  }
  const auto r = run("simulate " + c + " --replicas 0");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--replicas 0: accepted 1 to 1000"), std::string::npos) << r.output;
}


TEST(Onset, PointsOfAnotherCaseAreRefusedOrRerunNeverReused) {
  const fs::path out = fresh_folder("zerog_cli_onset_stale");
  const std::string command = "onset " + std::string(CASES_DIR) +
                              "/small-alpha0.9-alphaw0.7.toml --alpha-w 1,0.7,0.4 --replicas 1 --fit-above 0.3 "
                              "--set particles.warmup=300 --set particles.sample=3000 --quiet --out " + out.string();
  ASSERT_EQ(run(command).status, 0);
  const auto first = read_json_file(out / "onset.json");
  // Another alpha, then another sample length: refused, naming the points and what differs;
  // the finished onset.json is left as it was.
  for (const auto& [change, expected] : std::vector<std::pair<std::string, std::string>>{
           {" --set physics.alpha=1", "physics.alpha = 0.9 here, 1.0 requested"},
           {" --set particles.sample=3001", "particles.sample.value = 3000.0 here, 3001.0 requested"}}) {
    const auto r = run(command + change);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("3 of its points were made for another case"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--rerun-changed"), std::string::npos) << r.output;
    EXPECT_EQ(read_json_file(out / "onset.json"), first);
  }
  const auto r = run(command + " --set physics.alpha=1 --rerun-changed");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("was made for another case (physics.alpha"), std::string::npos) << r.output;
  const auto rerun = read_json_file(out / "onset.json");
  EXPECT_EQ(rerun["alpha"], 1.0);
  for (const auto& p : rerun["points"])
    EXPECT_EQ(read_json_file(fs::path(p["folder"].get<std::string>()) / "replica-0" / "summary.json")["parameters"]["physics"]["alpha"], 1.0);
  EXPECT_NE(rerun["points"][1]["amplitudes"], first["points"][1]["amplitudes"]);
}

TEST(OutputFolder, OneRunPerFolderOverwriteClearsAndUnwritableIsFoundFirst) {
  const auto file = write_case("guarded.toml", kSmallRun);
  const fs::path out = fresh_folder("zerog_cli_guarded");
  const std::string exe = ZEROG_EXE, folder = out.string(), path = file.string();
  std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>("simulate"), const_cast<char*>("--quiet"),
                          const_cast<char*>(path.c_str()), const_cast<char*>("--set"),
                          const_cast<char*>("particles.sample=1e6"), const_cast<char*>("--out"),
                          const_cast<char*>(folder.c_str()), nullptr};
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const auto second = run("simulate --quiet " + path + " --out " + folder);
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_NE(second.output.find("in use by another zerog run (pid " + std::to_string(child)), std::string::npos)
      << second.output;
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // interrupted: its checkpoint is there to resume

  // A run with fields, then --overwrite with one too short for fields: nothing of the first is left.
  fs::remove_all(out);
  ASSERT_EQ(run("simulate --quiet " + path + " --set particles.sample=500 --out " + folder).status, 0);
  ASSERT_TRUE(fs::exists(out / "fields.h5"));
  ASSERT_EQ(run("plot " + folder).status, 0);
  std::ofstream(out / "notes.txt") << "the user's own file\n";
  const auto r = run("simulate --quiet " + path + " --set particles.sample=2 --overwrite --out " + folder);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "fields.h5"));
  EXPECT_FALSE(fs::exists(out / "plots"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));

  // A folder that cannot be written is refused before the run, not after it.
  fs::path readonly = fs::temp_directory_path() / "zerog_cli_readonly";
  fs::remove_all(readonly);
  fs::create_directories(readonly);
  fs::permissions(readonly, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() == 0) {  // root writes anywhere but in sysfs
    if (!fs::is_directory("/sys/kernel")) GTEST_SKIP() << "root without /sys/kernel: no folder it cannot write";
    readonly = "/sys/kernel";
  }
  const auto refused = run("simulate --quiet " + path + " --set particles.sample=1e6 --out " + readonly.string());
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("--out " + readonly.string() + ": cannot"), std::string::npos) << refused.output;
}
