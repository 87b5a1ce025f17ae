// The particle onset criterion on synthetic sweep data with a known threshold.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/coupling/sweep.hpp"

namespace {
namespace fs = std::filesystem;
using namespace zerog;

TEST(SweepCriterion, ThresholdTopsTheConvectiveRunAndIgnoresIsolatedFalseAlarms) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_synthetic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n";
  std::ofstream(dir / "sweep.toml") << "case = \"base.toml\"\nalpha = [0.9, 0.8]\nalpha_w = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5]\n";
  const auto plan = coupling::load_sweep(dir / "sweep.toml");
  ASSERT_EQ(plan.points.size(), 13u);  // 2 x 6 and the alpha = alpha_w = 1 baseline
  // Known thresholds: convection below alpha_w = 0.65 at alpha = 0.9, none at alpha = 0.8;
  // false alarms at (0.9, 0.9), (0.8, 0.8) and in the baseline move neither.
  for (const auto& p : plan.points) {
    const bool false_alarm = (p.alpha == 0.9 && p.alpha_w == 0.9) || (p.alpha == 0.8 && p.alpha_w == 0.8) ||
                             (p.alpha == 1.0 && p.alpha_w == 1.0);
    const bool flow = p.alpha == 0.9 && p.alpha_w < 0.65, convective = flow || false_alarm;
    fs::create_directories(dir / "out" / "points" / p.name);
    write_json_atomically(dir / "out" / "points" / p.name / "summary.json",
                          {{"collisions", 1}, {"n_cells", convective ? 4 : 0}, {"n_flow_centers", convective ? 1 : 0},
                           {"mean_abs_vorticity", flow ? 2e-4 : 1e-4}, {"mean_abs_vorticity_err", 1e-5},
                           {"u_max", 0.01}, {"u_max_err", 0.001}, {"steady_state", true}, {"wall_seconds", 1.0}});
  }
  const auto sweep = coupling::aggregate_sweep(plan, dir / "out");
  int checked = 0;
  for (const auto& t : sweep["thresholds"]) {
    if (t["alpha"] == 0.9) {
      EXPECT_EQ(t["alpha_w_th_low"], 0.6);
      EXPECT_EQ(t["alpha_w_th_high"], 0.7);
      EXPECT_NEAR(t["alpha_w_th"].get<double>(), 0.65, 1e-12);
      EXPECT_EQ(t["isolated_convective"], nlohmann::json::array({0.9}));
      ++checked;
    } else if (t["alpha"] == 0.8) {
      EXPECT_TRUE(t["alpha_w_th"].is_null());
      EXPECT_EQ(t["isolated_convective"], nlohmann::json::array({0.8}));
      ++checked;
    } else {
      EXPECT_TRUE(t["alpha_w_th"].is_null());  // the baseline's box line: alpha = 1, only the baseline
    }
  }
  EXPECT_EQ(checked, 2);
  for (const auto& p : sweep["points"]) {
    if (p["baseline"].get<bool>()) {
      EXPECT_FALSE(p["convective"].get<bool>());
    }
    if (p["alpha"] == 0.9 && p["alpha_w"] == 0.5) {
      EXPECT_NEAR(p["indicator"].get<double>(), 1e-4, 1e-12);  // against the baseline's 1e-4
    }
  }
}

TEST(SweepFile, RunLengthsInTimeForTheSweepAndPerRegion) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_lengths";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\n[particles]\nwarmup = 10\nsample = 20\n";
  std::ofstream(dir / "sweep.toml") << "case = \"base.toml\"\nalpha = [0.6, 0.9]\nalpha_w = [0.5, 1.0]\n"
                                       "warmup_time = 100\nsample_time = 1000\nfit_above = 0.5\n"
                                       "[[region]]\nalpha = [0.5, 0.7]\nsample_time = 5000\n";
  const auto plan = coupling::load_sweep(dir / "sweep.toml");
  EXPECT_EQ(plan.fit_min, 0.5);
  for (const auto& p : plan.points) {
    const Case c = coupling::point_case(plan, p);
    EXPECT_EQ(c.particles.warmup.unit, RunLength::Unit::time);
    EXPECT_EQ(c.particles.warmup.value, 100);
    EXPECT_EQ(c.particles.sample.unit, RunLength::Unit::time);
    EXPECT_EQ(c.particles.sample.value, p.alpha <= 0.7 ? 5000 : 1000) << p.name;
  }
}

TEST(SweepFile, ValuesThatWouldShareAPointFolderAreRefused) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_names";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\n";
  std::ofstream(dir / "sweep.toml") << "case = \"base.toml\"\nalpha = [0.9]\nalpha_w = [0.7, 0.7000001]\n";
  const auto plan = coupling::load_sweep(dir / "sweep.toml");
  try {
    coupling::reconcile_sweep_points(plan, dir / "out", false);
    ADD_FAILURE() << "two points in one folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two points share the folder"), std::string::npos) << e.what();
  }
}

TEST(SweepReuse, APointOfAnotherCaseIsRefusedOrRerun) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_stale";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\n";
  std::ofstream(dir / "sweep.toml") << "case = \"base.toml\"\nalpha = [0.9]\nalpha_w = [0.5]\n"
                                       "[set]\n\"physics.packing_fraction\" = 0.001\n";
  std::ofstream(dir / "changed.toml") << "case = \"base.toml\"\nalpha = [0.9]\nalpha_w = [0.5]\n"
                                         "[set]\n\"physics.packing_fraction\" = 0.01\n";
  const auto plan = coupling::load_sweep(dir / "sweep.toml"), changed = coupling::load_sweep(dir / "changed.toml");
  const fs::path out = dir / "out";
  coupling::reconcile_sweep_points(plan, out, false);
  // A finished point of the first sweep (its summary with its resolved case).
  const auto& point = plan.points[1];
  write_json_atomically(out / "points" / point.name / "summary.json",
                        {{"collisions", 1}, {"parameters", coupling::point_case(plan, point).parameters}});
  coupling::reconcile_sweep_points(plan, out, false);  // the same case: kept
  EXPECT_TRUE(fs::exists(out / "points" / point.name / "summary.json"));
  try {
    coupling::reconcile_sweep_points(changed, out, false);
    ADD_FAILURE() << "a point of another case was accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(point.name), std::string::npos) << message;
    EXPECT_NE(message.find("physics.N = 220 here, 22 requested"), std::string::npos) << message;
    EXPECT_NE(message.find("--rerun-changed"), std::string::npos) << message;
  }
  EXPECT_TRUE(fs::exists(out / "points" / point.name / "summary.json"));  // refused: nothing removed
  coupling::reconcile_sweep_points(changed, out, true);
  EXPECT_FALSE(fs::exists(out / "points" / point.name / "summary.json"));
  EXPECT_EQ(read_json(out / "points" / point.name / "point.json")["parameters"],
            coupling::point_case(changed, point).parameters);
}

TEST(SweepAmplitudes, FitsPerAlphaAndThePointsThatAreNotSteady) {
  // Synthetic summaries: at alpha = 0.9 the four-cell amplitude grows as 0.02 (1 - alpha_w^2),
  // at alpha = 0.8 it is a bifurcation at alpha_w = 0.85; one point drifts.
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_amplitudes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n";
  std::ofstream(dir / "sweep.toml") << "case = \"base.toml\"\nalpha = [0.9, 0.8]\n"
                                       "alpha_w = [1.0, 0.98, 0.95, 0.9, 0.85, 0.8, 0.7]\n";
  const auto plan = coupling::load_sweep(dir / "sweep.toml");
  for (const auto& p : plan.points) {
    const double A = p.alpha == 0.9 ? 0.02 * (1 - p.alpha_w * p.alpha_w)
                     : p.alpha == 0.8 ? 0.02 * std::sqrt(std::max(0.0, 0.85 - p.alpha_w)) : 0.0;
    const bool drifts = p.alpha == 0.8 && p.alpha_w == 0.7;
    fs::create_directories(dir / "out" / "points" / p.name);
    write_json_atomically(dir / "out" / "points" / p.name / "summary.json",
                          {{"collisions", 1}, {"n_cells", 0}, {"n_flow_centers", 0}, {"mean_abs_vorticity", 1e-4},
                           {"mean_abs_vorticity_err", 1e-5}, {"u_max", 0.01}, {"u_max_err", 0.001},
                           {"steady_state", !drifts}, {"error_bars_reliable", true}, {"wall_seconds", 1.0},
                           {"amplitudes", {{{"name", "four_cell"}, {"value", A}, {"error", 1e-4}},
                                           {{"name", "eight_cell"}, {"value", 0.0}, {"error", 1e-4}}}}});
  }
  const auto sweep = coupling::aggregate_sweep(plan, dir / "out");
  int checked = 0;
  for (const auto& f : sweep["amplitude_fits"]) {
    if (f["pattern"] != "four_cell") continue;
    if (f["alpha"] == 0.9) {
      EXPECT_EQ(f["verdict"], "no threshold") << f.dump();
      ++checked;
    }
    if (f["alpha"] == 0.8) {
      EXPECT_EQ(f["verdict"], "threshold") << f.dump();
      EXPECT_NEAR(f["bifurcation"]["alpha_w_th"].get<double>(), 0.85, 0.01);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2);
  ASSERT_EQ(sweep["not_steady"].size(), 1u);
  EXPECT_NE(sweep["not_steady"][0]["name"].get<std::string>().find("alpha0.8_alphaw0.7"), std::string::npos);
}

TEST(SweepFile, BadInputIsRejected) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_bad";
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\n";
  for (const std::string text : {"alpha = [0.9]\n", "case = \"base.toml\"\nalpha = [1.5]\n",
                                 "case = \"base.toml\"\nalphaw = [0.5]\n", "case = \"base.toml\"\nreplicas = 0\n",
                                 "case = \"missing.toml\"\n", "case = \"base.toml\"\nsample_time = -1\n",
                                 "case = \"base.toml\"\n[[region]]\nalpha = [0.9, 0.5]\n",
                                 "case = \"base.toml\"\n[[region]]\nbeta = 1\n", "case = \"base.toml\"\nfit_above = 2\n"}) {
    std::ofstream(dir / "sweep.toml") << text;
    EXPECT_THROW(coupling::load_sweep(dir / "sweep.toml"), InputError) << text;
  }
}

}  // namespace
