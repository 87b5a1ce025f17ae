// The inelastic Boltzmann operator of hard disks (continuum/src/kinetic): the exact
// invariants and the rates it must reproduce.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/continuum/kinetic/boltzmann_operator.hpp"

namespace {
using namespace zerog::continuum::kinetic_equation;
constexpr double pi = std::numbers::pi;

const VelocityGrid kGrid{32, 8.0};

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


/// The homogeneous cooling state of restitution alpha on `grid`: the collisions alone (Heun's
/// steps of dt in n sqrt(T) tau from the Maxwellian), each step followed by the dilation
/// back to T = 1, so the grid keeps resolving the distribution.
struct CoolingState {
  Moments moments;
  double cooling_per_collision = 0;  ///< -d ln T / ds = zeta / nu, s the collisions a disk
};
CoolingState homogeneous_cooling_state(const VelocityGrid& grid, double alpha, int steps, double dt) {
  const BoltzmannOperator Q(grid, alpha);
  auto f = maxwellian(grid, 1, 0, 0, 1);
  std::vector<double> half(f.size());
  for (int step = 0; step < steps; ++step) {
    const auto k1 = Q(f);
    for (std::size_t i = 0; i < f.size(); ++i) half[i] = f[i] + dt * k1[i];
    const auto k2 = Q(half);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] += 0.5 * dt * (k1[i] + k2[i]);
    f = Q.dilated(f, std::sqrt(moments_of(grid, f).temperature));
  }
  CoolingState state{moments_of(grid, f)};
  const double zeta = -Q.energy_rate(f) / (state.moments.density * state.moments.temperature);
  state.cooling_per_collision = zeta / Q.collision_frequency(f);
  return state;
}

/// The particles' cooling state (docs/data/cooling_state_particles.csv, scripts/cooling_state.py):
/// alpha -> (a2, its standard error over seeds).
std::map<double, std::pair<double, double>> particle_a2() {
  std::ifstream in(std::string(SOURCE_DIR) + "/docs/data/cooling_state_particles.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  std::map<double, std::pair<double, double>> table;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream fields(line);
    for (const auto& name : names) std::getline(fields, row[name], ',');
    table[std::stod(row["alpha"])] = {std::stod(row["a2"]), std::stod(row["a2_error"])};
  }
  return table;
}

TEST(BoltzmannOperator, HomogeneousCoolingStateHasTheParticlesA2) {
  // The fourth cumulant of the cooling state against the particles' (100 to 150 seeds, error
  // over seeds), within two of their errors. On 36^2 points on +-9 with steps of 0.02 the
  // operator's own error is +0.0010 at alpha = 0.5 and +0.0026 at 0.3 (against 44^2 on +-11
  // and steps to 0.005, docs/continuum.md), below the particles' 0.0024 and 0.0044. The
  // first Sonine value (0.083, 0.179) is 11 and 16 % above both.
  const auto particles = particle_a2();
  for (double alpha : {0.5, 0.3}) {
    ASSERT_TRUE(particles.count(alpha)) << alpha;
    const auto [a2, error] = particles.at(alpha);
    const auto state = homogeneous_cooling_state(VelocityGrid{36, 9.0}, alpha, 200, 0.02);
    std::printf("alpha = %.1f: a2 = %.5f, particles %.5f +- %.5f; cooling per collision %.5f; n = %.7f, T = %.7f\n",
                alpha, state.moments.a2, a2, error, state.cooling_per_collision, state.moments.density,
                state.moments.temperature);
    EXPECT_NEAR(state.moments.a2, a2, 2 * error);
    EXPECT_NEAR(state.moments.temperature, 1.0, 1e-5);  // the dilation keeps T
  }
}

}  // namespace
