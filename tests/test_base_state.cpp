// The continuum base state: exact limits, 1D against 2D, the first integral, symmetry,
// the particle-number constraint and the analytic Jacobian.
#include <cmath>

#include <gtest/gtest.h>
#include <petscsys.h>

#include "zerog/continuum/base_state.hpp"
#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"

namespace {
using namespace zerog;
using namespace zerog::continuum;

BaseStateProblem problem(const std::string& extra = "", std::vector<Override> set = {}) {
  return BaseStateProblem::from_case(parse_case("[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 1\n" + extra, "t", set));
}

TEST(BaseState, ElasticLimitIsUniformAtTheWallTemperature) {
  const auto s = solve_base_state(problem("", {{"physics.alpha", "1"}}), 16, 16);
  for (double T : s.T) EXPECT_NEAR(T, 1.0, 1e-12);
  EXPECT_NEAR(s.P, 1.0, 1e-12);
}

TEST(BaseState, OneDimensionalAndTwoDimensionalAgreeWithoutSidewallLoss) {
  const auto p = problem();
  const auto two = solve_base_state(p, 6, 48);
  const auto one = solve_base_state_1d(p, 48);
  EXPECT_NEAR(two.P, one.P, 1e-9);
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(two.T[j * 6 + i], one.T[j], 1e-9) << i << "," << j;
}

TEST(BaseState, OneDimensionalSolutionKeepsTheFirstIntegral) {
  // (2/3) psi'' = C P^2 psi^(-1/3) conserves I = psi'^2 - (9/2) C P^2 psi^(2/3); its spread
  // over the faces shrinks at second order with the grid.
  const auto p = problem();
  std::vector<double> spread;
  for (int n : {32, 64, 128}) {
    const auto s = solve_base_state_1d(p, n);
    const double h = p.Ly / n, k = 4.5 * p.source * s.P * s.P;
    double low = 1e300, high = -1e300, scale = 0;
    for (int j = 0; j + 1 < n; ++j) {
      const double a = std::pow(s.T[j], 1.5), b = std::pow(s.T[j + 1], 1.5);
      const double slope = (b - a) / h, mid = 0.5 * (a + b);
      const double I = slope * slope - k * std::pow(mid, 2.0 / 3.0);
      low = std::min(low, I), high = std::max(high, I), scale = std::max(scale, slope * slope);
    }
    spread.push_back((high - low) / scale);
  }
  EXPECT_LT(spread[2], 1e-3);
  EXPECT_GT(std::log2(spread[1] / spread[2]), 1.8);
  EXPECT_LT(std::log2(spread[1] / spread[2]), 2.2);
}

TEST(BaseState, SymmetricUnderBothReflectionsAndMassConserving) {
  const auto s = solve_base_state(problem("", {{"physics.alpha_w", "0.6"}}), 24, 24);
  EXPECT_LT(std::abs(s.mass_residual), 1e-10);
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i) {
      EXPECT_NEAR(s.T[j * 24 + i], s.T[j * 24 + (23 - i)], 1e-9);
      EXPECT_NEAR(s.T[j * 24 + i], s.T[(23 - j) * 24 + i], 1e-9);
    }
  EXPECT_LT(s.T[12 * 24 + 0], s.T[12 * 24 + 12]);  // the dissipative sidewalls are colder
}

TEST(BaseState, UnequalWallTemperatures) {
  const auto s = solve_base_state_1d(problem("T_bottom = 2\nT_top = 1\n", {{"physics.alpha", "1"}}), 64);
  // Elastic: (2/3) psi'' = 0, psi linear from 2^1.5 to 1.
  for (int j = 0; j < 64; ++j) {
    const double y = (j + 0.5) / 64;
    EXPECT_NEAR(std::pow(s.T[j], 1.5), std::pow(2.0, 1.5) * (1 - y) + y, 1e-9);
  }
}

TEST(BaseState, AnalyticJacobianMatchesFiniteDifferences) {
  for (const std::string walls : {"", "[walls]\nx = \"periodic\"\n", "[walls]\nx = \"elastic\"\n"}) {
    const auto p = problem(walls, {{"physics.alpha_w", "0.5"}});
    EXPECT_LT(jacobian_error(p, 7, 6, 0.8, 0.7), 1e-6) << walls;
  }
}

TEST(BaseState, RejectsAlphaWhereKappaMinusMuIsNotPositive) {
  EXPECT_THROW(problem("", {{"physics.alpha", "0.3"}}), RuntimeFailure);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  const int result = RUN_ALL_TESTS();
  PetscFinalize();
  return result;
}
