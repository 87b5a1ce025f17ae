// The inelastic Boltzmann operator of hard disks (continuum/src/kinetic): the exact
// invariants and the rates it must reproduce.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/continuum/kinetic/boltzmann_operator.hpp"

namespace {
using namespace zerog::continuum::kinetic_equation;
constexpr double pi = std::numbers::pi;

const VelocityGrid kGrid{33, 8.0};

double sum_with(const VelocityGrid& grid, const std::vector<double>& f, auto&& weight) {
  double s = 0;
  for (int i = 0; i < grid.size(); ++i) s += f[i] * weight(grid.vx(i), grid.vy(i));
  return s * grid.cell_area();
}
double mass(const VelocityGrid& g, const std::vector<double>& Q) {
  return sum_with(g, Q, [](double, double) { return 1.0; });
}
double momentum_x(const VelocityGrid& g, const std::vector<double>& Q) {
  return sum_with(g, Q, [](double vx, double) { return vx; });
}
double energy(const VelocityGrid& g, const std::vector<double>& Q) {
  return sum_with(g, Q, [](double vx, double vy) { return 0.5 * (vx * vx + vy * vy); });
}
double max_abs(const std::vector<double>& f) {
  double m = 0;
  for (double x : f) m = std::max(m, std::abs(x));
  return m;
}

/// The loss term's scale at the Maxwellian's peak: f(0) times the collision frequency
/// 2 sqrt(pi) n sqrt(T).
double loss_scale(double n, double T) { return n / (2 * pi * T) * 2 * std::sqrt(pi) * n * std::sqrt(T); }

TEST(BoltzmannOperator, ElasticMaxwelliansAreFixedPointsMovingOrNot) {
  const BoltzmannOperator Q(kGrid, 1.0);
  for (auto [ux, uy] : {std::pair{0.0, 0.0}, {0.6, -0.4}}) {
    const auto M = maxwellian(kGrid, 1.3, ux, uy, 1.0);
    const auto q = Q.spectral(M);
    std::printf("u = (%.1f, %.1f): max |Q(M)| / (f(0) nu) = %.3g\n", ux, uy, max_abs(q) / loss_scale(1.3, 1.0));
    EXPECT_LT(max_abs(q), 1e-6 * loss_scale(1.3, 1.0));
  }
}

TEST(BoltzmannOperator, MassExactMomentumAndEnergyLossOfAMaxwellianAsTheory) {
  // A Maxwellian loses energy at -(1 - alpha^2) sqrt(pi) n^2 T^(3/2) a unit area: the
  // pairs' <|g|^3> = 6 sqrt(pi) T^(3/2) with the 2D kernel's 4/3 (zeta* = (1 - alpha^2)/2).
  for (double alpha : {0.9, 0.5}) {
    const BoltzmannOperator Q(kGrid, alpha);
    const double n = 0.8, T = 1.1;
    const auto M = maxwellian(kGrid, n, 0.3, 0.0, T);
    const double exact = -(1 - alpha * alpha) * std::sqrt(pi) * n * n * std::pow(T, 1.5);
    // The spectral operator counts the pairs with |g| < R only: of the loss's <|g|^3>, with
    // |g|^2 / 4T ~ Gamma(1), the part beyond is Gamma(5/2, x) / Gamma(5/2) at x = R^2 / 4T.
    const double x = Q.cutoff() * Q.cutoff() / (4 * T);
    const double beyond = std::erfc(std::sqrt(x)) + std::sqrt(x) * std::exp(-x) * (1.5 + x) / (0.75 * std::sqrt(pi));
    const auto q = Q.spectral(M);
    std::printf("alpha = %.1f: energy rate spectral / theory within R - 1 = %.3g (beyond R %.3g), grid sum / theory - "
                "1 = %.3g, momentum %.3g, mass %.3g\n", alpha, energy(kGrid, q) / (exact * (1 - beyond)) - 1, beyond,
                Q.energy_rate(M) / exact - 1, momentum_x(kGrid, q), mass(kGrid, q));
    // The moving Maxwellian's energy change in the lab frame is its thermal part (momentum is
    // kept). The grid's double sum of |g|^3 (not smooth at g = 0) is accurate to h^5.
    EXPECT_NEAR(Q.energy_rate(M) / exact, 1.0, 2e-5);
    EXPECT_NEAR(energy(kGrid, q) / (exact * (1 - beyond)), 1.0, 2e-5);
    EXPECT_LT(std::abs(mass(kGrid, q)), 1e-13 * std::abs(exact));
    EXPECT_LT(std::abs(momentum_x(kGrid, q)), 1e-5 * std::abs(exact));
    // The correction makes momentum and the energy rate exact to round-off.
    const auto corrected = Q(M);
    EXPECT_LT(std::abs(mass(kGrid, corrected)), 1e-13 * std::abs(exact));
    EXPECT_LT(std::abs(momentum_x(kGrid, corrected)), 1e-13 * std::abs(exact));
    EXPECT_NEAR(energy(kGrid, corrected) / Q.energy_rate(M), 1.0, 1e-12);
  }
}


}  // namespace
