// Thermal walls that move along themselves (physics.U_bottom, U_top): the exact momentum
// and energy budgets, the equilibrium carried by walls at one speed, and Couette flow
// against the Chapman-Enskog viscosity. Fixed seeds; statistical checks at kSigmas
// standard errors of the measured error bars.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

#include "sampled_run.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;
using zerog::particles::testing::mean_and_error;
using zerog::particles::testing::field;
using zerog::particles::testing::sample_run;
constexpr double pi = std::numbers::pi;
constexpr double kSigmas = 4.0;

constexpr int kBottom = 2, kTop = 3;

TEST(MovingWalls, MomentumAndEnergyBudgetsCloseToRoundOff) {
  // Walls at other speeds and temperatures, inelastic disks, gravity: the gas's momentum
  // changes by the walls' impulses and gravity's alone, its energy by the walls' and the
  // collisions' tallies.
  const auto c = parse_case("[physics]\nL_over_lambda = 4\nalpha = 0.95\nT_bottom = 1.5\nT_top = 0.8\n"
                            "U_bottom = -0.7\nU_top = 0.4\ngravity = 1e-4\n[walls]\nx = \"periodic\"\n",
                            "test");
  Engine engine(EngineSettings::from_case(c));
  const double N = static_cast<double>(engine.size());
  const Vec p0 = engine.momentum();
  const double e0 = engine.kinetic_energy() + engine.potential_energy();
  while (engine.tally().events < 400000) engine.step();
  engine.synchronise();
  const Tally& t = engine.tally();
  ASSERT_GT(t.wall_collisions[kBottom] + t.wall_collisions[kTop], 10000u);
  Vec change = engine.momentum() - p0;
  change[1] += N * c.physics.gravity * engine.time();
  double scale = N;
  for (const auto& wall : t.wall_momentum_in)
    for (int b = 0; b < kDim; ++b) change[b] -= wall[b], scale += std::abs(wall[b]);
  EXPECT_LT(std::abs(change[0]), 1e-12 * scale);
  EXPECT_LT(std::abs(change[1]), 1e-12 * scale);
  // The moving walls pull the gas along x: their impulses are far above round-off.
  EXPECT_GT(std::abs(t.wall_momentum_in[kBottom][0]), 1e3 * 1e-12 * scale);
  double energy_in = 0;
  for (double w : t.wall_energy_in) energy_in += w;
  const double energy_change = engine.kinetic_energy() + engine.potential_energy() - e0;
  EXPECT_NEAR(energy_change, energy_in - t.energy_loss_collisions - t.energy_loss_sidewalls,
              1e-12 * (std::abs(energy_in) + t.energy_loss_collisions + e0));
}

TEST(MovingWalls, WallsAtOneSpeedCarryTheEquilibriumAlong) {
  // Galilean invariance: an elastic gas between walls at T0 both moving at U is the
  // equilibrium at T0 moving at U, uniform, with no shear stress.
  const double U = 0.4;
  const auto c = parse_case("[physics]\nL_over_lambda = 3\nalpha = 1\nU_bottom = 0.4\nU_top = 0.4\n"
                            "[walls]\nx = \"periodic\"\n[particles]\nseed = 5\n",
                            "test");
  Engine engine(EngineSettings::from_case(c));
  while (engine.tally().pair_collisions < 400u * static_cast<std::uint64_t>(engine.size())) engine.step();
  const FieldGrid grid{1, 6, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
  const auto r = sample_run(engine, grid, 0.5 * c.derived.lambda_sigma, 4000);
  for (int j = 0; j < grid.ny; ++j) {
    const auto& u = field(r, "u_x");
    const auto& T = field(r, "T");
    const auto& Pxy = field(r, "P_xy");
    EXPECT_NEAR(u.value[j], U, kSigmas * u.error[j]) << "row " << j;
    EXPECT_NEAR(T.value[j], 1.0, kSigmas * T.error[j]) << "row " << j;
    EXPECT_NEAR(Pxy.value[j], 0.0, kSigmas * Pxy.error[j]) << "row " << j;
    EXPECT_LT(u.error[j], 0.03);  // four errors are below a third of U
  }
}

TEST(MovingWalls, CouetteFlowIsLinearAntisymmetricWithTheChapmanEnskogViscosity) {
  // Elastic gas, walls at T0 moving at -0.2 and +0.2, L = 10 lambda, bins of half a mean
  // free path; packing fraction 4e-3 (1560 disks), where the collisional transfer, which the
  // sampled stress leaves out, is under 1 % of the stress. Steady state: the shear stress is
  // uniform and equals the momentum the walls give per time and length; the bulk (beyond 2
  // lambda of the walls) is linear and antisymmetric, so one slip coefficient holds at both
  // walls; and the viscosity -P_xy / (du/dy) is the Chapman-Enskog value of dilute hard
  // disks, eta0 = sqrt(m T / pi) / (2 sigma) in its first Sonine approximation, which the
  // higher ones raise by a few per cent: within 5 %.
  const double U = 0.2;
  const auto c = parse_case("[physics]\nL_over_lambda = 10\npacking_fraction = 4e-3\nalpha = 1\nU_bottom = -0.2\nU_top = 0.2\n"
                            "[walls]\nx = \"periodic\"\n[particles]\nseed = 11\n",
                            "test");
  Engine engine(EngineSettings::from_case(c));
  const auto N = static_cast<std::uint64_t>(engine.size());
  while (engine.tally().pair_collisions < 150 * N) engine.step();
  const double L = c.derived.L_sigma, lambda = c.derived.lambda_sigma;
  const FieldGrid grid{1, 20, L, L, lambda};
  const double t0 = engine.time();
  const double bottom0 = engine.tally().wall_momentum_in[kBottom][0], top0 = engine.tally().wall_momentum_in[kTop][0];
  const auto r = sample_run(engine, grid, 0.5 * lambda, 4000);
  const double seconds = engine.time() - t0;
  // The x-momentum the walls give the gas per time and length: the bottom wall's flows up
  // through the gas as its shear stress P_xy, and the top wall takes it back.
  const double bottom_flux = (engine.tally().wall_momentum_in[kBottom][0] - bottom0) / (L * seconds);
  const double top_flux = (engine.tally().wall_momentum_in[kTop][0] - top0) / (L * seconds);

  const auto& u = field(r, "u_x");
  const auto& Pxy = field(r, "P_xy");
  const auto& T = field(r, "T");
  std::vector<double> stresses;
  for (int j = 0; j < grid.ny; ++j) stresses.push_back(Pxy.value[j]);
  const auto stress = mean_and_error(stresses);
  for (int j = 0; j < grid.ny; ++j) EXPECT_NEAR(Pxy.value[j], stress.mean, kSigmas * Pxy.error[j]) << "row " << j;
  EXPECT_LT(stress.mean, 0.0);
  EXPECT_NEAR(bottom_flux, stress.mean, 0.03 * std::abs(stress.mean) + kSigmas * stress.error) << "bottom wall";
  EXPECT_NEAR(top_flux, -stress.mean, 0.03 * std::abs(stress.mean) + kSigmas * stress.error) << "top wall";

  // Weighted straight line through the bulk rows: u = a + b (y - L/2).
  double S = 0, Sy = 0, Syy = 0, Su = 0, Syu = 0;
  std::vector<double> ys;
  std::vector<int> rows;
  for (int j = 0; j < grid.ny; ++j) {
    const double y = (j + 0.5) * L / grid.ny;
    if (y < 2 * lambda || L - y < 2 * lambda) continue;
    const double w = 1 / (u.error[j] * u.error[j]), x = y - L / 2;
    S += w, Sy += w * x, Syy += w * x * x, Su += w * u.value[j], Syu += w * x * u.value[j];
    rows.push_back(j), ys.push_back(x);
  }
  const double det = S * Syy - Sy * Sy;
  const double a = (Syy * Su - Sy * Syu) / det, b = (S * Syu - Sy * Su) / det;
  const double a_err = std::sqrt(Syy / det), b_err = std::sqrt(S / det);
  double chi2 = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    chi2 += std::pow((u.value[rows[k]] - a - b * ys[k]) / u.error[rows[k]], 2);
  const double dof = static_cast<double>(rows.size()) - 2;
  EXPECT_LT(chi2, dof + 4 * std::sqrt(2 * dof)) << "the bulk is not a straight line";
  // Antisymmetric about the mid-plane. The rows' errors are not independent (the gas's
  // momentum fluctuates as a whole), so a's error is at most the rows' mean error, not a_err.
  double row_error = 0;
  for (int j : rows) row_error += u.error[j] / static_cast<double>(rows.size());
  EXPECT_NEAR(a, 0.0, kSigmas * std::max(a_err, row_error));

  // The slip coefficient, u(wall) - U_wall = zeta lambda du/dn (n into the gas), one at both
  // walls since a = 0: zeta = (U - b L / 2) / (lambda b) at a = 0.
  const double zeta = (U - b * L / 2) / (lambda * b), zeta_err = U * b_err / (lambda * b * b);
  EXPECT_GT(zeta, 0.0);
  EXPECT_LT(zeta_err, 0.2 * zeta);

  double T_mean = 0;
  for (int j : rows) T_mean += T.value[j] / static_cast<double>(rows.size());
  const double eta = -stress.mean / b, eta0 = std::sqrt(T_mean / pi) / 2;
  const double eta_err = eta * std::hypot(stress.error / stress.mean, b_err / b);
  EXPECT_NEAR(eta / eta0, 1.0, 0.05 + kSigmas * eta_err / eta0);
  std::printf("eta / eta0 = %.4f +- %.4f, slip zeta = %.3f +- %.3f, a = %.5f, chi2 = %.1f / %.0f\n", eta / eta0,
              eta_err / eta0, zeta, zeta_err, a, chi2, dof);
  RecordProperty("eta_over_eta0", std::to_string(eta / eta0) + " +- " + std::to_string(eta_err / eta0));
  RecordProperty("slip_zeta", std::to_string(zeta) + " +- " + std::to_string(zeta_err));
}

TEST(MovingWalls, OnlyThermalWallsMoveAndTheContinuumRefusesThem) {
  EXPECT_THROW(parse_case("[physics]\nL_over_lambda = 3\nalpha = 1\nU_top = 0.1\n[walls]\ny = \"elastic\"\n", "t"),
               InputError);
  EXPECT_THROW(parse_case("[physics]\nL_over_lambda = 3\nalpha = 1\nU_top = 31\n", "t"), InputError);
  const auto c = parse_case("[physics]\nL_over_lambda = 3\nalpha = 1\nU_top = 0.1\n", "t");
  EXPECT_THROW(check_case_for(c, CaseUse::steady_flow), OutOfScope);
  EXPECT_NO_THROW(check_case_for(c, CaseUse::particles));
  // Walls at rest leave a case's parameters (its identity for resumes and point folders) as
  // they were before walls could move.
  const auto at_rest = parse_case("[physics]\nL_over_lambda = 3\nalpha = 1\nU_top = 0\n", "t");
  EXPECT_FALSE(at_rest.parameters["physics"].contains("U_top"));
  EXPECT_EQ(c.parameters["physics"]["U_top"], 0.1);
}

}  // namespace
