// The steady kinetic solution between two thermal walls (continuum/src/kinetic/slab.cpp):
// the exact invariants of the steady state.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "zerog/continuum/kinetic/slab.hpp"

namespace {
using namespace zerog::continuum::kinetic_equation;

double centre(const std::vector<double>& profile) {
  const std::size_t c = profile.size();
  return c % 2 ? profile[c / 2] : 0.5 * (profile[c / 2 - 1] + profile[c / 2]);
}

TEST(KineticSlab, ElasticGasBetweenEqualWallsIsTheWallsMaxwellian) {
  SlabProblem p;
  p.L_over_lambda = 2, p.alpha = 1, p.cells = 8;
  const auto s = solve_slab(p);
  ASSERT_TRUE(s.converged);
  EXPECT_LE(s.iterations, 2);
  for (int c = 0; c < p.cells; ++c) {
    EXPECT_NEAR(s.T[c], 1.0, 1e-7) << c;
    EXPECT_NEAR(s.n[c], 1.0, 1e-7) << c;
    EXPECT_NEAR(s.qy[c], 0.0, 1e-8) << c;
  }
}

TEST(KineticSlab, InelasticSteadyStateKeepsMassEnergyAndSymmetry) {
  // Heated at both walls, cooled in the bulk: the walls' net mass flux vanishes and the
  // energy they put in is what the collisions take (the cells' balances telescope), both to
  // the iteration's tolerance; the profile is symmetric about the centre.
  SlabProblem p;
  // The balances and the symmetry are exact on any grid: a coarse one.
  p.L_over_lambda = 2, p.alpha = 0.8, p.cells = 8, p.tolerance = 1e-9, p.grid = {25, 7.0};
  const auto s = solve_slab(p);
  ASSERT_TRUE(s.converged) << s.iterations;
  std::printf("%d iterations: T centre %.6f, mass flux %.3g, energy balance %.3g\n", s.iterations, centre(s.T),
              s.wall_mass_flux, s.energy_balance);
  EXPECT_LT(std::abs(s.wall_mass_flux), 1e-8);
  EXPECT_LT(std::abs(s.energy_balance), 1e-6);
  for (int c = 0; c < p.cells / 2; ++c) {
    EXPECT_NEAR(s.T[c], s.T[p.cells - 1 - c], 1e-7) << c;
    EXPECT_NEAR(s.qy[c], -s.qy[p.cells - 1 - c], 1e-8) << c;
  }
  EXPECT_LT(centre(s.T), s.T[0]);  // colder in the bulk
  EXPECT_GT(s.qy[0], 0);           // heat flows in from the bottom wall
}

}  // namespace
