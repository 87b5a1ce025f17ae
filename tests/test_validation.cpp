// Long validations (CTest label `validation`, opt-in): the particle engine's transport
// against the continuum coefficients.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;

TEST(FourierFlow, ElasticConductivityMatchesKappaZero) {
  // Elastic disks between thermal walls at 1.6 and 0.6, periodic sides, L = 20 lambda at
  // packing fraction 2e-3. In the bulk q = -kappa0(T) dT/dy with kappa0 = (2/sigma)
  // sqrt(T/(pi m)), so T^(3/2) is linear and q = -(4 / (3 sqrt(pi))) d(T^(3/2))/dy. The heat
  // flux is the bottom wall's tallied energy input. Tolerance 5 %: the first Sonine kappa0
  // is known to fall about 2 % below the exact Boltzmann conductivity of hard disks, and
  // Enskog corrections at this density are about 1 %.
  const auto c = parse_case("[physics]\nL_over_lambda = 20\npacking_fraction = 2e-3\nalpha = 1\nT_bottom = 1.6\nT_top = 0.6\n"
                            "[walls]\nx = \"periodic\"\n", "fourier");
  Engine engine(EngineSettings::from_case(c));
  const double N = static_cast<double>(engine.size()), L = c.derived.L_sigma;
  while (engine.tally().pair_collisions < 100 * N) engine.step();
  const FieldGrid grid{1, 40, L, L, c.derived.lambda_sigma};
  FieldSampler sampler(grid);
  const double interval = 0.5 * c.derived.lambda_sigma, t0 = engine.time(), in0 = engine.tally().wall_energy_in[2];
  double next = t0 + interval;
  while (engine.tally().pair_collisions < 500 * N) {
    if (engine.next_event_time() > next) sampler.add(engine, next), next += interval;
    else engine.step();
  }
  const double q = (engine.tally().wall_energy_in[2] - in0) / (L * (engine.time() - t0));
  const auto r = sampler.finish(interval, nlohmann::json::object());
  const auto& T = *r.fields.find("T");
  // Weighted least squares of psi = T^(3/2) against y over the middle half.
  double sw = 0, sy = 0, sp = 0, syy = 0, syp = 0;
  for (int j = 10; j < 30; ++j) {
    const double y = (j + 0.5) * grid.dy(), psi = std::pow(T.value[j], 1.5);
    const double err = 1.5 * std::sqrt(T.value[j]) * T.error[j], w = 1 / (err * err);
    sw += w, sy += w * y, sp += w * psi, syy += w * y * y, syp += w * y * psi;
  }
  const double slope = (sw * syp - sy * sp) / (sw * syy - sy * sy), slope_err = std::sqrt(sw / (sw * syy - sy * sy));
  const double q_kappa0 = -4.0 / (3.0 * std::sqrt(std::numbers::pi)) * slope;
  const double ratio = q / q_kappa0, ratio_err = ratio * slope_err / std::abs(slope);
  std::printf("Fourier flow: q = %.5g, kappa0 predicts %.5g: kappa / kappa0 = %.4f +- %.4f\n", q, q_kappa0, ratio, ratio_err);
  RecordProperty("kappa_over_kappa0", std::to_string(ratio));
  EXPECT_LT(ratio_err, 0.01);
  EXPECT_NEAR(ratio, 1.0, 0.05);
}

}  // namespace
