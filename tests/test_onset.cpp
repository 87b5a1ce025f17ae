// The amplitude-curve fits: the chi^2 tail against tabulated values, and each form told
// from the other on synthetic curves made with it.
#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "zerog/core/errors.hpp"
#include "zerog/coupling/onset.hpp"

namespace {
using namespace zerog::coupling;

TEST(Chi2Survival, MatchesTabulatedQuantiles) {
  // Upper 5 % and 1 % points of chi^2 (Abramowitz & Stegun, table 26.8).
  EXPECT_NEAR(chi2_survival(3.841, 1), 0.05, 1e-4);
  EXPECT_NEAR(chi2_survival(9.210, 2), 0.01, 1e-4);
  EXPECT_NEAR(chi2_survival(18.307, 10), 0.05, 1e-4);
  EXPECT_NEAR(chi2_survival(2.0, 2), std::exp(-1.0), 1e-12);  // dof 2: exp(-chi2/2)
  EXPECT_EQ(chi2_survival(0.0, 3), 1.0);
}

const std::vector<double> kAlphaW = {1, 0.98, 0.95, 0.9, 0.85, 0.8, 0.7};

AmplitudeData synthetic(const std::function<double(double)>& truth, double noise, unsigned seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal;
  AmplitudeData d;
  for (double x : kAlphaW) d.alpha_w.push_back(x), d.value.push_back(truth(x) + noise * normal(generator)), d.error.push_back(noise);
  return d;
}

TEST(FormFit, ABifurcationIsFoundWithItsThreshold) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto d = synthetic([](double x) { return 0.02 * std::sqrt(std::max(0.0, 0.9 - x)); }, 2e-4, seed);
    const auto t = fit_thresholdless(d), b = fit_bifurcation(d), g = fit_power_threshold(d);
    const auto v = choose_form(d, t, b, g);
    EXPECT_EQ(v.verdict, "threshold") << "seed " << seed << ": " << v.reason;
    EXPECT_LE(g.shape_low, 0.9 + 1e-3);  // within a step of the threshold grid
    EXPECT_GE(g.shape_high, 0.9 - 1e-3);
    EXPECT_LE(b.shape_low, 0.9);
    EXPECT_GE(b.shape_high, 0.9);
    EXPECT_LT(b.shape_high, 1.0);
  }
}

TEST(FormFit, AFlowDrivenByTheLossHasNoThreshold) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto d = synthetic([](double x) { return 0.03 * (1 - x * x); }, 2e-4, seed);
    const auto t = fit_thresholdless(d), b = fit_bifurcation(d), g = fit_power_threshold(d);
    const auto v = choose_form(d, t, b, g);
    EXPECT_EQ(v.verdict, "no threshold") << "seed " << seed << ": " << v.reason;
    EXPECT_LE(t.shape_low, 1.0);
    EXPECT_GE(t.shape_high, 1.0);
  }
}

TEST(FormFit, NoiseAloneDecidesNothing) {
  const auto d = synthetic([](double) { return 0.0; }, 2e-4, 7);
  const auto v = choose_form(d, fit_thresholdless(d), fit_bifurcation(d), fit_power_threshold(d));
  EXPECT_EQ(v.verdict, "undecided") << v.reason;
}

TEST(FormFit, ALinearOnsetAtAThresholdIsFoundWithItsThreshold) {
  // The generic onset of a pattern that breaks no symmetry: A linear below alpha_w^th = 0.92.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto d = synthetic([](double x) { return 0.03 * std::max(0.0, 0.92 - x); }, 2e-4, seed);
    const auto t = fit_thresholdless(d), b = fit_bifurcation(d), g = fit_power_threshold(d);
    const auto v = choose_form(d, t, b, g);
    EXPECT_EQ(v.verdict, "threshold") << "seed " << seed << ": " << v.reason;
    EXPECT_LE(g.shape_low, 0.92 + 1e-3);
    EXPECT_GE(g.shape_high, 0.92 - 1e-3);
  }
}

TEST(OnsetFolders, AlphaWThatWouldShareAFolderAreRefused) {
  // Folder names keep 6 significant digits: 0.7 and 0.7000001 once shared one point.
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "zerog_onset_folders";
  std::filesystem::remove_all(out);
  OnsetPlan plan;
  plan.case_file = std::string(CASES_DIR) + "/small-alpha0.9-alphaw0.7.toml";
  plan.alpha_w = {1, 0.7, 0.7000001};
  try {
    reconcile_onset_points(plan, out, false);
    ADD_FAILURE() << "two points in one folder";
  } catch (const zerog::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0.7 and 0.7000001 would share the folder"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(onset_point_folder(out, 0.7) / "point.json"));
}

}  // namespace
