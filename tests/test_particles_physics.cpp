// Particle engine against independent references (physics.md section 6), fixed seeds,
// statistical checks at k standard errors of the measured error bar.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/coefficients.hpp"
#include "zerog/particles/engine.hpp"

#include "sampled_run.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;
using zerog::particles::testing::mean_and_error;
constexpr double pi = std::numbers::pi;
constexpr double kSigmas = 4.0;  // statistical tolerance, in standard errors

Engine make_engine(const std::string& toml, std::vector<Override> set = {}) {
  return Engine(EngineSettings::from_case(parse_case(toml, "test", set)));
}

TEST(ThermalWall, EmittedVelocitiesFollowTheFluxWeightedMaxwellian) {
  // One disk between a bottom wall at T = 1 and a top wall at T = 2.
  auto engine = make_engine("[physics]\nL_sigma = 20\nN = 1\nalpha = 1\nT_bottom = 1\nT_top = 2\n"
                            "[walls]\nx = \"elastic\"\n");
  std::array<std::vector<double>, 2> normal, tangential;
  while (normal[0].size() < 40000 || normal[1].size() < 40000) {
    const auto before = engine.tally().wall_collisions;
    engine.step();
    for (int side = 0; side < 2; ++side)
      if (engine.tally().wall_collisions[2 + side] != before[2 + side]) {
        const Vec v = engine.velocity(0);
        normal[side].push_back(side == 0 ? v[1] : -v[1]);
        tangential[side].push_back(v[0]);
      }
  }
  for (int side = 0; side < 2; ++side) {
    const double T = side == 0 ? 1.0 : 2.0;
    auto& vn = normal[side];
    ASSERT_GT(*std::min_element(vn.begin(), vn.end()), 0.0);
    std::vector<double> vn2, vt2;
    for (double v : vn) vn2.push_back(v * v);
    for (double v : tangential[side]) vt2.push_back(v * v);
    const auto m1 = mean_and_error(vn), m2 = mean_and_error(vn2);
    const auto t1 = mean_and_error(tangential[side]), t2 = mean_and_error(vt2);
    EXPECT_NEAR(m1.mean, std::sqrt(pi * T / 2), kSigmas * m1.error);  // Rayleigh mean
    EXPECT_NEAR(m2.mean, 2 * T, kSigmas * m2.error);                    // <v_n^2> = 2 T/m
    EXPECT_NEAR(t1.mean, 0.0, kSigmas * t1.error);
    EXPECT_NEAR(t2.mean, T, kSigmas * t2.error);
    EXPECT_NEAR(0.5 * (m2.mean + t2.mean), 1.5 * T, kSigmas * (m2.error + t2.error));  // 3T/2 per disk
    // Kolmogorov-Smirnov against F(v) = 1 - exp(-v^2 / 2T); 1.63 is the 1 % critical value.
    std::sort(vn.begin(), vn.end());
    double D = 0;
    for (std::size_t k = 0; k < vn.size(); ++k) {
      const double F = 1 - std::exp(-vn[k] * vn[k] / (2 * T));
      D = std::max({D, std::abs(F - double(k) / vn.size()), std::abs(F - double(k + 1) / vn.size())});
    }
    EXPECT_LT(D * std::sqrt(double(vn.size())), 1.63) << "side " << side;
  }
}

TEST(ThermalWall, ElasticGasBetweenEqualWallsIsInEquilibrium) {
  // alpha = alpha_w = 1: uniform gas at T_wall and no net energy flux through the walls.
  auto engine = make_engine("[physics]\nL_over_lambda = 1.875\nalpha = 1\nalpha_w = 1\n");
  const double N = static_cast<double>(engine.size());
  while (engine.tally().pair_collisions < 20000) engine.step();
  std::vector<double> temperature, flux;
  const double block = 2000.0;  // tau; many wall crossings and free times
  for (int b = 0; b < 200; ++b) {
    double energy_in = 0;
    for (double w : engine.tally().wall_energy_in) energy_in -= w;
    double T_sum = 0;
    for (int k = 0; k < 20; ++k) {
      engine.advance_to(engine.time() + block / 20);
      T_sum += engine.kinetic_energy() / N;
    }
    for (double w : engine.tally().wall_energy_in) energy_in += w;
    temperature.push_back(T_sum / 20);
    flux.push_back(energy_in / block);
  }
  const auto T = mean_and_error(temperature), q = mean_and_error(flux);
  EXPECT_NEAR(T.mean, 1.0, kSigmas * T.error);
  EXPECT_LT(T.error, 0.01);
  EXPECT_NEAR(q.mean, 0.0, kSigmas * q.error);
  RecordProperty("T_mean", std::to_string(T.mean) + " +- " + std::to_string(T.error));
}

class EquilibriumHardDisks : public ::testing::TestWithParam<double> {};

TEST_P(EquilibriumHardDisks, CollisionFrequencyAndPressureMatchHenderson) {
  const double phi = GetParam();
  const int N = 1000;
  const double L = std::sqrt(N * pi / (4 * phi));
  auto engine = make_engine("[physics]\nL_sigma = " + std::to_string(L) + "\nN = 1000\nalpha = 1\n"
                            "[walls]\nx = \"periodic\"\ny = \"periodic\"\n");
  const double n = N / (L * L), T = engine.kinetic_energy() / N;
  while (engine.tally().pair_collisions < 30u * N) engine.step();  // forget the insertion
  std::vector<double> nu, Z;
  for (int b = 0; b < 40; ++b) {
    const auto start = engine.tally();
    const double t0 = engine.time();
    // About 10000 collisions a block (the dilute-limit rate times N/2).
    engine.advance_to(t0 + 20000.0 / (2 * std::sqrt(pi) * n * std::sqrt(T) * N));
    const double dt = engine.time() - t0;
    const double collisions = double(engine.tally().pair_collisions - start.pair_collisions);
    nu.push_back(2 * collisions / (N * dt));
    Z.push_back(1 + (engine.tally().virial - start.virial) / (2 * N * T * dt));
  }
  const double chi = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
  const auto f = mean_and_error(nu), z = mean_and_error(Z);
  const double nu_henderson = 2 * std::sqrt(pi) * n * std::sqrt(T) * chi;
  const double Z_henderson = (1 + phi * phi / 8) / ((1 - phi) * (1 - phi));
  RecordProperty("nu_over_henderson", std::to_string(f.mean / nu_henderson));
  RecordProperty("Z", std::to_string(z.mean) + " +- " + std::to_string(z.error));
  std::printf("phi = %.2f: nu / nu_Henderson = %.5f +- %.5f, Z = %.5f +- %.5f (Henderson %.5f)\n", phi,
              f.mean / nu_henderson, f.error / nu_henderson, z.mean, z.error, Z_henderson);
  EXPECT_NEAR(f.mean, nu_henderson, kSigmas * f.error);
  EXPECT_NEAR(z.mean, Z_henderson, kSigmas * z.error);
  EXPECT_LT(engine.max_overlap(), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(PackingFractions, EquilibriumHardDisks, ::testing::Values(0.1, 0.3));

class HomogeneousCooling : public ::testing::TestWithParam<double> {};

TEST_P(HomogeneousCooling, HaffLawCoolingRateWithinOnePercent) {
  // Periodic box of 12 lambda at phi = 1e-3 (below the shear-instability size of about
  // 29 lambda at alpha = 0.9 and 22 lambda at 0.8). T^(-1/2) grows linearly with slope
  // zeta(T) / (2 sqrt T) = sqrt(pi) n sigma chi zeta* (zeta* with its a2 term).
  const double alpha = GetParam();
  const auto coefficients = transport_coefficients(alpha);
  std::vector<double> slopes, a2_measured;
  double slope_theory = 0;
  for (int replica = 0; replica < 16; ++replica) {
    auto engine = make_engine("[physics]\nL_over_lambda = 12\nalpha = " + std::to_string(alpha) +
                                  "\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n",
                              {{"particles.seed", std::to_string(100 + replica)}});
    const double N = static_cast<double>(engine.size());
    const double n = N / (engine.settings().L * engine.settings().L), phi = n * pi / 4;
    const double chi = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
    slope_theory = std::sqrt(pi) * n * chi * coefficients.zeta;
    const double t_H = 2 / (2 * slope_theory);  // T0 = 1
    // Skip the first 5 collisions per particle (the Sonine coefficient relaxes), fit to 2 t_H.
    while (engine.tally().pair_collisions < 2.5 * N) engine.step();
    std::vector<double> t, y;
    for (int k = 0; k <= 40; ++k) {
      engine.advance_to(std::max(engine.time(), 2 * t_H * k / 40));
      if (engine.time() < 0.1 * t_H) continue;
      double v2 = 0, v4 = 0;
      for (std::int64_t i = 0; i < engine.size(); ++i) {
        const double s = norm2(engine.velocity(i));
        v2 += s, v4 += s * s;
      }
      const double T = v2 / (2 * N);
      t.push_back(engine.time());
      y.push_back(1 / std::sqrt(T));
      a2_measured.push_back((v4 / N) / (2 * (v2 / N) * (v2 / N)) - 1);
    }
    const auto tm = mean_and_error(t).mean, ym = mean_and_error(y).mean;
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < t.size(); ++k) sxy += (t[k] - tm) * (y[k] - ym), sxx += (t[k] - tm) * (t[k] - tm);
    slopes.push_back(sxy / sxx);
  }
  const auto s = mean_and_error(slopes), a2 = mean_and_error(a2_measured);
  std::printf("alpha = %.2f: cooling rate / theory = %.5f +- %.5f; a2 measured %.4f +- %.4f, first Sonine %.4f\n",
              alpha, s.mean / slope_theory, s.error / slope_theory, a2.mean, a2.error, coefficients.a2);
  RecordProperty("rate_over_theory", std::to_string(s.mean / slope_theory));
  RecordProperty("a2_measured", std::to_string(a2.mean));
  EXPECT_NEAR(s.mean / slope_theory, 1.0, 0.01);
  EXPECT_LT(s.error / slope_theory, 0.0033);  // the 1 % check spans at least 3 standard errors
}

INSTANTIATE_TEST_SUITE_P(Alphas, HomogeneousCooling, ::testing::Values(0.9, 0.8));

}  // namespace
