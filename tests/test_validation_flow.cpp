// Long validation (CTest label `validation`, opt-in): the temperature jump of the kinetic wall
// conditions, with Navier-Stokes and with the 13-moment models, and the normal-stress
// difference of the 13-moment models, against the particle engine in the elastic Fourier flow.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/case.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

namespace {
using namespace zerog;

/// The gas temperature at y = 0 and y = L of the bulk profile: psi = T^(3/2) is linear in the
/// bulk of an elastic Fourier flow; weighted least squares over the middle half of the bins,
/// extrapolated. Also the standard errors of the two values.
struct WallValues {
  double bottom, top, bottom_err, top_err;
};
WallValues extrapolate(const std::vector<double>& y, const std::vector<double>& T, const std::vector<double>& err,
                       double L) {
  double sw = 0, sy = 0, sp = 0, syy = 0, syp = 0;
  for (std::size_t j = 0; j < y.size(); ++j) {
    if (y[j] < 0.25 * L || y[j] > 0.75 * L) continue;
    const double psi = std::pow(T[j], 1.5), e = err.empty() ? 1.0 : 1.5 * std::sqrt(T[j]) * err[j], w = 1 / (e * e);
    sw += w, sy += w * y[j], sp += w * psi, syy += w * y[j] * y[j], syp += w * y[j] * psi;
  }
  const double det = sw * syy - sy * sy, slope = (sw * syp - sy * sp) / det, offset = (sp - slope * sy) / sw;
  auto at = [&](double yy) { return std::pow(offset + slope * yy, 2.0 / 3.0); };
  // Var(offset + slope y) = (syy - 2 y sy + y^2 sw) / det; d T / d psi = (2/3) T^(-1/2).
  auto error = [&](double yy) {
    return (2.0 / 3.0) / std::sqrt(at(yy)) * std::sqrt((syy - 2 * yy * sy + yy * yy * sw) / det);
  };
  return {at(0), at(L), error(0), error(L)};
}

TEST(FourierFlow, KineticWallJumpAndNormalStressAgainstTheParticles) {
  // Elastic disks between thermal walls at 1.6 and 0.6, periodic sides, L = 20 lambda at
  // packing fraction 2e-3 (the conductivity validation's case). The jump is the difference
  // between the wall temperature and the bulk profile extrapolated to the wall. Tolerance:
  // 20 % of the particles' jump at each wall. Maxwell's condition with the Grad distribution
  // leaves out the Knudsen layer, a correction of that order to the jump; the fixed walls
  // (no jump) are 100 % off.
  const auto c = parse_case(
      "[physics]\nL_over_lambda = 20\npacking_fraction = 2e-3\nalpha = 1\nT_bottom = 1.6\n"
      "T_top = 0.6\n[walls]\nx = \"periodic\"\n[continuum]\ngrid = [4, 128]\nwalls = \"kinetic\"\n",
      "fourier");
  particles::Engine engine(particles::EngineSettings::from_case(c));
  const double N = static_cast<double>(engine.size()), L = c.derived.L_sigma, lambda = c.derived.lambda_sigma;
  while (engine.tally().pair_collisions < 100 * N) engine.step();
  const FieldGrid grid{1, 40, L, L, lambda};
  particles::FieldSampler sampler(grid);
  const double interval = 0.5 * lambda;
  double next = engine.time() + interval;
  while (engine.tally().pair_collisions < 1100 * N) {
    if (engine.next_event_time() > next)
      sampler.add(engine, next), next += interval;
    else
      engine.step();
  }
  const auto fields = sampler.finish(interval, nlohmann::json::object()).fields;
  const auto& T = *fields.find("T");
  const auto particle = extrapolate(grid.centres(1, lambda), T.value, T.error, c.derived.L_over_lambda);

  // The particles' normal-stress difference (P_yy - P_xx)/p over the middle half, with its error.
  const auto &Pxx = *fields.find("P_xx"), &Pyy = *fields.find("P_yy");
  double difference = 0, variance = 0;
  int bulk = 0;
  for (int j = 10; j < 30; ++j) {
    const double p = 0.5 * (Pxx.value[j] + Pyy.value[j]);
    difference += (Pyy.value[j] - Pxx.value[j]) / p;
    variance += (Pyy.error[j] * Pyy.error[j] + Pxx.error[j] * Pxx.error[j]) / (p * p);
    ++bulk;
  }
  difference /= bulk;
  const double difference_err = std::sqrt(variance) / bulk;

  for (const char* model : {"navier-stokes", "grad13", "r13"}) {
    auto cm = c;
    cm.continuum.model = model;
    const auto problem = continuum::FlowProblem::from_case(cm);
    const auto g = problem.grid({4, 128});
    const auto flow = continuum::solve_flow(problem, cm, g);
    std::vector<double> y, Tc;
    for (int j = 0; j < g.ny; ++j)
      y.push_back((j + 0.5) * problem.Ly / g.ny), Tc.push_back(flow.q[g.index(g.field("T"), 0, j)]);
    const auto continuum = extrapolate(y, Tc, {}, problem.Ly);
    const double jumps[2][2] = {{particle.bottom - 1.6, particle.top - 0.6},
                                {continuum.bottom - 1.6, continuum.top - 0.6}};
    std::printf("%s: jump at the hot wall: particles %.4f +- %.4f, continuum %.4f; at the cold wall: %.4f +- %.4f "
                "against %.4f\n",
                model, jumps[0][0], particle.bottom_err, jumps[1][0], jumps[0][1], particle.top_err, jumps[1][1]);
    RecordProperty(std::string(model) + "_hot_wall_jump_ratio", std::to_string(jumps[1][0] / jumps[0][0]));
    RecordProperty(std::string(model) + "_cold_wall_jump_ratio", std::to_string(jumps[1][1] / jumps[0][1]));
    for (int w = 0; w < 2; ++w) {
      EXPECT_LT(w == 0 ? particle.bottom_err : particle.top_err, 0.05 * std::abs(jumps[0][w]));
      EXPECT_NEAR(jumps[1][w], jumps[0][w], 0.2 * std::abs(jumps[0][w]))
          << model << (w == 0 ? " hot wall" : " cold wall");
    }
    if (cm.continuum.model == "navier-stokes") continue;
    // Grad's equations hold sigma = 0 in this flow (R13 outside its Knudsen layers). What they
    // leave out is of Burnett order,
    // c (lambda d ln T / dy)^2 p with (lambda d ln T / dy)^2 = 1.3e-3 here (T from 1.45 to 0.7 over
    // 20 lambda) and c of order one to a few: tolerance 0.01 beside three of the particles'
    // standard errors. (P_yy - P_xx)/p = -2 sigma_xx / (n T) over the middle half.
    double model_difference = 0;
    for (int j = 32; j < 96; ++j) {
      const auto at = [&](const char* name) { return flow.q[g.index(g.field(name), 0, j)]; };
      model_difference += -2 * at("sigma_xx") / (at("n") * at("T")) / 64;
    }
    std::printf("(P_yy - P_xx)/p in the bulk: particles %+.4f +- %.4f, %s %+.2e\n", difference, difference_err,
                model, model_difference);
    RecordProperty("normal_stress_difference_particles", std::to_string(difference));
    EXPECT_NEAR(model_difference, difference, 0.01 + 3 * difference_err);
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  zerog::continuum::PetscEnvironment petsc;
  return RUN_ALL_TESTS();
}
