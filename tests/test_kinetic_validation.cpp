// The kinetic solver against the particles (validation label: each compares a converged
// deterministic solution with the particles' measured values, 10 s apiece): the Boltzmann
// operator's homogeneous cooling state and the 1D family's centre temperature.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/continuum/kinetic/boltzmann_operator.hpp"
#include "zerog/continuum/kinetic/slab.hpp"

namespace {
using namespace zerog::continuum::kinetic_equation;

double centre(const std::vector<double>& profile) {
  const std::size_t c = profile.size();
  return c % 2 ? profile[c / 2] : 0.5 * (profile[c / 2 - 1] + profile[c / 2]);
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
  // over seeds), within two of their errors. On 37^2 points on +-9 with steps of 0.02 the
  // operator's own error is +0.0010 at alpha = 0.5 and +0.0026 at 0.3 (against 45^2 on +-11
  // and steps to 0.005, docs/continuum.md), below the particles' 0.0024 and 0.0044. The
  // first Sonine value (0.083, 0.179) is 11 and 16 % above both.
  const auto particles = particle_a2();
  for (double alpha : {0.5, 0.3}) {
    ASSERT_TRUE(particles.count(alpha)) << alpha;
    const auto [a2, error] = particles.at(alpha);
    const auto state = homogeneous_cooling_state(VelocityGrid{37, 9.0}, alpha, 200, 0.02);
    std::printf("alpha = %.1f: a2 = %.5f, particles %.5f +- %.5f; cooling per collision %.5f; n = %.7f, T = %.7f\n",
                alpha, state.moments.a2, a2, error, state.cooling_per_collision, state.moments.density,
                state.moments.temperature);
    EXPECT_NEAR(state.moments.a2, a2, 2 * error);
    EXPECT_NEAR(state.moments.temperature, 1.0, 1e-5);  // the dilation keeps T
  }
}

/// The particles' centre temperature of the 1D family (docs/data/layer_family_1d.csv).
std::pair<double, double> particle_centre_temperature(double alpha, double L_over_lambda) {
  std::ifstream in(std::string(SOURCE_DIR) + "/docs/data/layer_family_1d.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    double a = 0, L = 0, T = 0, error = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf \u00b1 %lf", &a, &L, &T, &error) == 4 && a == alpha && L == L_over_lambda)
      return {T, error};
  }
  ADD_FAILURE() << "no particle row for alpha " << alpha << ", L " << L_over_lambda;
  return {0, 0};
}

TEST(KineticSlab, CentreTemperatureOfTheOneDimensionalFamilyAsTheParticles) {
  // alpha = 0.9 between walls 7.5 lambda apart: the particles' 0.57951 +- 0.00024, where the
  // moment models are 8.5 % (R13) to 43 % (Navier-Stokes, fixed walls) too hot. Target 1.5 %;
  // 30 cells and 33^2 velocities on +-8 give 0.5761, 60 cells 0.5758, 49^2 velocities 0.5772
  // (docs/continuum.md).
  SlabProblem p;
  p.L_over_lambda = 7.5, p.alpha = 0.9, p.cells = 30, p.tolerance = 1e-6;
  const auto s = solve_slab(p);
  ASSERT_TRUE(s.converged) << s.iterations;
  const auto [T, error] = particle_centre_temperature(0.9, 7.5);
  std::printf("%d iterations: T centre %.5f, particles %.5f +- %.5f (%+.2f %%)\n", s.iterations, centre(s.T), T, error,
              100 * (centre(s.T) / T - 1));
  EXPECT_NEAR(centre(s.T) / T, 1.0, 0.015);
}

}  // namespace
