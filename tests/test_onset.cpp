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

TEST(AdaptiveOnset, ReplicasGoWhereTheFormsDifferAndStopAtTheTarget) {
  // A curve like the large box's at alpha = 1: a steep onset below alpha_w^th = 0.82, A(0.7)
  // = 0.0011, each replica's error 5.7e-4 (two replicas: 4e-4, the measured error). Two
  // replicas a round (two ranks), from two a point: the target point's replicas until its
  // error is a tenth of A, the other one where the fitted forms differ most.
  const double sigma = 4e-4 * std::sqrt(2.0), th = 0.82, c = 0.0011 / std::pow(th - 0.7, 1.6);
  const auto truth = [&](double x) { return c * std::pow(std::max(0.0, th - x), 1.6); };
  const auto run_rounds = [&](bool adaptive, int total, AmplitudeData& curve, std::vector<int>& replicas) {
    std::mt19937_64 generator(11);
    std::normal_distribution<double> normal;
    std::vector<double> sums(kAlphaW.size(), 0.0);
    replicas.assign(kAlphaW.size(), 0);
    const auto add = [&](std::size_t k) { sums[k] += truth(kAlphaW[k]) + sigma * normal(generator), ++replicas[k]; };
    for (std::size_t k = 0; k < kAlphaW.size(); ++k) add(k), add(k);
    const auto current = [&] {
      AmplitudeData d;
      for (std::size_t k = 0; k < kAlphaW.size(); ++k)
        d.alpha_w.push_back(kAlphaW[k]), d.value.push_back(sums[k] / replicas[k]), d.error.push_back(sigma / std::sqrt(replicas[k]));
      return d;
    };
    int rounds = 0;
    for (curve = current(); rounds < 400; curve = current(), ++rounds) {
      int spent = 0;
      for (int r : replicas) spent += r;
      if (adaptive ? target_met(curve, {0.7, 0.1}) : spent >= total) break;
      if (adaptive) {
        for (const auto k : next_replicas(curve, replicas, 0.7, {0.7, 0.1}, 2)) add(k);
      } else {
        add(static_cast<std::size_t>(rounds % kAlphaW.size()));  // the same replicas spread evenly
      }
    }
    return rounds;
  };
  AmplitudeData curve;
  std::vector<int> replicas;
  const int rounds = run_rounds(true, 0, curve, replicas);
  EXPECT_LT(rounds, 400) << "the target was never met";
  EXPECT_TRUE(target_met(curve, {0.7, 0.1}));
  int total = 0;
  for (int r : replicas) total += r;
  // Where the forms cannot differ (A = 0 for both at alpha_w = 1) next to nothing is spent.
  EXPECT_LE(replicas[0], 3) << "alpha_w = 1";
  // The discrimination it buys: chi^2 between the fitted forms, against the same number of
  // replicas spread evenly.
  const auto discrimination = [](const AmplitudeData& d) {
    return std::abs(fit_thresholdless(d).chi2 - fit_power_threshold(d).chi2);
  };
  AmplitudeData even;
  std::vector<int> even_replicas;
  run_rounds(false, total, even, even_replicas);
  EXPECT_GT(discrimination(curve), discrimination(even)) << total << " replicas";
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
