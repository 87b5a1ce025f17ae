// The continuum base state: exact limits, 1D against 2D, the first integral, symmetry,
// the particle-number constraint and the analytic Jacobian.
#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"

namespace {
using namespace zerog;
using namespace zerog::continuum;

BaseStateProblem problem(const std::string& extra = "", std::vector<Override> set = {}) {
  // Keys given in `extra` for [physics] go through --set-style overrides to avoid duplicates.
  std::string physics = "[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 1\n";
  std::string rest = extra;
  if (rest.rfind("L_over_lambda", 0) == 0) rest = rest.substr(rest.find('\n') + 1);
  return BaseStateProblem::from_case(parse_case(physics + rest, "t", set));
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

/// Manufactured solution psi_e for a wall set; the forcing makes it exact for the PDE and
/// the boundary conditions, so the discrete error shows the scheme's order.
struct Manufactured {
  std::string walls;
  double (*psi)(double, double, double);         // (x, y, L)
  double (*lap)(double, double, double);         // its Laplacian
  double (*dx)(double, double, double);          // d psi / dx (for the sidewall flux)
};

constexpr double pi = 3.14159265358979323846;
double dirichlet_psi(double x, double y, double L) { return 1 + 0.3 * std::sin(pi * x / L) * std::sin(pi * y / L); }
double dirichlet_lap(double x, double y, double L) { return -2 * pi * pi / (L * L) * 0.3 * std::sin(pi * x / L) * std::sin(pi * y / L); }
double sidewall_psi(double x, double y, double L) { return 1 + 0.3 * std::cos(pi * x / L) * std::sin(pi * y / L) + 0.1 * std::sin(pi * y / L); }
double sidewall_lap(double x, double y, double L) {
  return -2 * pi * pi / (L * L) * 0.3 * std::cos(pi * x / L) * std::sin(pi * y / L) - pi * pi / (L * L) * 0.1 * std::sin(pi * y / L);
}
double sidewall_dx(double x, double y, double L) { return -0.3 * pi / L * std::sin(pi * x / L) * std::sin(pi * y / L); }
double periodic_psi(double x, double y, double L) { return 1 + 0.3 * std::sin(pi * y / L) * (1 + 0.5 * std::sin(2 * pi * x / L)); }
double periodic_lap(double x, double y, double L) {
  return -pi * pi / (L * L) * 0.3 * std::sin(pi * y / L) * (1 + 0.5 * std::sin(2 * pi * x / L)) -
         4 * pi * pi / (L * L) * 0.3 * std::sin(pi * y / L) * 0.5 * std::sin(2 * pi * x / L);
}

class ManufacturedSolutions : public ::testing::TestWithParam<Manufactured> {};

TEST_P(ManufacturedSolutions, SecondOrderForTheOperatorAndEveryBoundaryCondition) {
  const auto& m = GetParam();
  auto p = problem("L_over_lambda = 2\n" + m.walls, {{"physics.alpha_w", "0.5"}, {"physics.L_over_lambda", "2"}});
  const double L = p.Lx, P = 0.7;
  p.fixed_pressure = P;
  p.forcing = [&](double x, double y) { return (2.0 / 3.0) * m.lap(x, y, L) - p.source * P * P / std::cbrt(m.psi(x, y, L)); };
  p.wall_forcing = [&](int wall, double s) {
    if (wall > 1 || p.walls[0] != WallKind::inelastic) return 0.0;
    const double x = wall == 0 ? 0.0 : L, normal = wall == 0 ? -1.0 : 1.0;
    return normal * m.dx(x, s, L) + 1.5 * p.wall_loss * P * std::cbrt(m.psi(x, s, L));
  };
  std::vector<double> errors;
  for (int n : {16, 32, 64, 128}) {
    const auto s = solve_base_state(p, n, n);
    double worst = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        worst = std::max(worst, std::abs(std::pow(s.T[j * n + i], 1.5) - m.psi((i + 0.5) * L / n, (j + 0.5) * L / n, L)));
    errors.push_back(worst);
  }
  std::printf("max errors (16, 32, 64, 128 cells a side):");
  for (double e : errors) std::printf(" %.3e", e);
  std::printf("; orders");
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) std::printf(" %.3f", std::log2(errors[k] / errors[k + 1]));
  std::printf("\n");
  for (std::size_t k = 1; k + 1 < errors.size(); ++k) {
    const double order = std::log2(errors[k] / errors[k + 1]);
    EXPECT_GT(order, 1.8) << m.walls << " between " << (16 << k) << " and " << (32 << k) << ": errors " << errors[k] << ", " << errors[k + 1];
    EXPECT_LT(order, 2.2) << m.walls;
  }
}

double no_dx(double, double, double) { return 0; }
const char* const kManufacturedNames[] = {"thermal", "inelastic_sidewalls", "periodic_sides"};
INSTANTIATE_TEST_SUITE_P(
    Walls, ManufacturedSolutions,
    ::testing::Values(Manufactured{"[walls]\nx = \"thermal\"\n", dirichlet_psi, dirichlet_lap, no_dx},
                      Manufactured{"", sidewall_psi, sidewall_lap, sidewall_dx},
                      Manufactured{"[walls]\nx = \"periodic\"\n", periodic_psi, periodic_lap, no_dx}),
    [](const auto& info) { return std::string(kManufacturedNames[info.index]); });

TEST(BaseState, RejectsAlphaWhereKappaMinusMuIsNotPositive) {
  EXPECT_THROW(problem("", {{"physics.alpha", "0.3"}}), RuntimeFailure);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  zerog::continuum::PetscEnvironment petsc;
  return RUN_ALL_TESTS();
}
