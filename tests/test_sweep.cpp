// The particle onset criterion on synthetic sweep data with a known threshold.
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

TEST(SweepFile, BadInputIsRejected) {
  const fs::path dir = fs::temp_directory_path() / "zerog_sweep_bad";
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\n";
  for (const std::string text : {"alpha = [0.9]\n", "case = \"base.toml\"\nalpha = [1.5]\n",
                                 "case = \"base.toml\"\nalphaw = [0.5]\n", "case = \"base.toml\"\nreplicas = 0\n",
                                 "case = \"missing.toml\"\n"}) {
    std::ofstream(dir / "sweep.toml") << text;
    EXPECT_THROW(coupling::load_sweep(dir / "sweep.toml"), InputError) << text;
  }
}

}  // namespace
