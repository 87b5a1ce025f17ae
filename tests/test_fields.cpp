// Field sampling and convection diagnostics against states where the answer is known.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/flow_diagnostics.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

#include "sampled_run.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;
using zerog::particles::testing::field;
using zerog::particles::testing::sample_run;
constexpr double pi = std::numbers::pi;

TEST(FieldSampler, EquilibriumIsUniformAndErrorBarsCoverTheTruth) {
  // Elastic periodic gas: n = N / L^2, T = 1 (conserved exactly), u = 0. Over replicas the
  // truth must lie within one standard error about 68 % of the time, within two 95 %.
  int inside1 = 0, inside2 = 0, total = 0;
  for (int replica = 0; replica < 6; ++replica) {
    const auto c = parse_case("[physics]\nL_sigma = 80\nN = 400\nalpha = 1\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n",
                              "t", {{"particles.seed", std::to_string(10 + replica)}});
    Engine engine(EngineSettings::from_case(c));
    while (engine.tally().pair_collisions < 4000) engine.step();
    const FieldGrid grid{4, 4, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
    const auto r = sample_run(engine, grid, 2.0, 4000);
    EXPECT_TRUE(r.error_bars_reliable);
    const std::pair<const char*, double> truths[] = {{"n", 400.0 / (80.0 * 80.0)}, {"u_x", 0.0}, {"u_y", 0.0}, {"T", 1.0}};
    for (const auto& [name, truth] : truths) {
      const auto& f = field(r, name);
      for (std::size_t b = 0; b < grid.cells(); ++b) {
        const double z = std::abs(f.value[b] - truth) / f.error[b];
        inside1 += z < 1, inside2 += z < 2, ++total;
      }
    }
  }
  const double p1 = double(inside1) / total, p2 = double(inside2) / total;
  // Binomial spread over 384 values: 2.4 % (1 sigma) at 68 %, 1.1 % at 95 %; allow 3 sigma
  // plus the jackknife's own small-sample bias.
  EXPECT_NEAR(p1, 0.683, 0.09) << inside1 << " of " << total;
  EXPECT_NEAR(p2, 0.954, 0.05) << inside2 << " of " << total;
}

/// Synthetic snapshots: disks uniform in the box with velocity u(r) plus thermal noise.
template <typename Flow>
FieldResult synthetic(const FieldGrid& grid, Flow flow, int snapshots, int disks) {
  FieldSampler sampler(grid);
  Random random(5);
  std::vector<Vec> r(disks), v(disks);
  for (int s = 0; s < snapshots; ++s) {
    for (int i = 0; i < disks; ++i) {
      r[i] = Vec{{random.uniform() * grid.Lx_sigma, random.uniform() * grid.Ly_sigma}};
      v[i] = flow(r[i]) + Vec{{0.1 * random.normal(), 0.1 * random.normal()}};
    }
    sampler.add(r, v);
  }
  return sampler.finish(1.0, nlohmann::json::object());
}

TEST(FieldSampler, RigidRotationHasVorticityTwoOmega) {
  const FieldGrid grid{8, 8, 100, 100, 50};
  const double omega = 0.004;
  const auto r = synthetic(grid, [&](const Vec& p) { return Vec{{-omega * (p[1] - 50), omega * (p[0] - 50)}}; }, 400, 2000);
  const auto& w = field(r, "vorticity");
  for (std::size_t b = 0; b < grid.cells(); ++b) EXPECT_NEAR(w.value[b], 2 * omega, 5 * w.error[b]) << b;
  EXPECT_NEAR(field(r, "T").value[27], 0.01, 5 * field(r, "T").error[27]);  // thermal part only
  ASSERT_EQ(r.cells.size(), 1u);  // one counter-clockwise cell in the middle
  EXPECT_EQ(r.cells[0].sign, 1);
  EXPECT_NEAR(r.cells[0].x, 50, 7);
  EXPECT_NEAR(r.cells[0].y, 50, 7);
}

TEST(FieldSampler, ShearFlowHasVorticityMinusGamma) {
  const FieldGrid grid{6, 6, 60, 60, 30};
  const double gamma = 0.005;
  const auto r = synthetic(grid, [&](const Vec& p) { return Vec{{gamma * (p[1] - 30), 0.0}}; }, 400, 2000);
  const auto& w = field(r, "vorticity");
  for (std::size_t b = 0; b < grid.cells(); ++b) EXPECT_NEAR(w.value[b], -gamma, 5 * w.error[b]) << b;
  EXPECT_LT(field(r, "P_xy").value[14], 0.05);  // the flow is not a stress in an ideal sample
}

std::vector<double> on_grid(const FieldGrid& g, double (*f)(double, double)) {
  std::vector<double> v(g.cells());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) v[g.index(i, j)] = f((i + 0.5) / g.nx, (j + 0.5) / g.ny);
  return v;
}
double one_roll(double x, double y) { return std::sin(pi * x) * std::sin(pi * y); }
double four_rolls(double x, double y) { return std::sin(2 * pi * x) * std::sin(2 * pi * y); }

TEST(StreamFunction, RecoversAnAnalyticStreamFunctionAtSecondOrder) {
  std::vector<double> errors;
  for (int n : {16, 32, 64}) {
    const FieldGrid g{n, n, 1.0, 1.0, 1.0};
    // j_x = d_y psi, j_y = -d_x psi for psi = sin(pi x) sin(pi y) (zero on the walls).
    std::vector<double> jx(g.cells()), jy(g.cells());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = (i + 0.5) / n, y = (j + 0.5) / n;
        jx[g.index(i, j)] = pi * std::sin(pi * x) * std::cos(pi * y);
        jy[g.index(i, j)] = -pi * std::cos(pi * x) * std::sin(pi * y);
      }
    const auto psi = stream_function(g, jx, jy), exact = on_grid(g, one_roll);
    double worst = 0;
    for (std::size_t k = 0; k < psi.size(); ++k) worst = std::max(worst, std::abs(psi[k] - exact[k]));
    errors.push_back(worst);
  }
  EXPECT_LT(errors[2], 0.02);
  EXPECT_GT(std::log2(errors[1] / errors[2]), 1.5);  // converges (second order inside)
}

TEST(CellDetection, FourRollsAndTheirFlowCentreWithAndWithoutNoise) {
  const FieldGrid g{16, 16, 160, 160, 10};
  for (double noise : {0.0, 0.05}) {
    auto psi = on_grid(g, four_rolls);
    Random random(3);
    for (auto& p : psi) p += noise * random.normal();
    const std::vector<double> err(g.cells(), noise > 0 ? noise : 0.01);
    const auto cells = find_cells(g, psi, err);
    ASSERT_EQ(cells.size(), 4u) << "noise " << noise;
    for (const auto& c : cells) {
      EXPECT_NEAR(std::fmod(c.x, 80.0), 40, 6);
      EXPECT_NEAR(std::fmod(c.y, 80.0), 40, 6);
      EXPECT_EQ(c.sign, ((c.x < 80) == (c.y < 80)) ? 1 : -1);  // sin sin: + in the lower left
    }
    const auto centres = find_flow_centres(g, psi, err, cells);
    ASSERT_EQ(centres.size(), 1u) << "noise " << noise;
    EXPECT_NEAR(centres[0].x, 80, 3);
    EXPECT_NEAR(centres[0].y, 80, 3);
  }
}

TEST(CellDetection, NoiseAloneGivesNoCellsAtTheStatedRate) {
  // Pure noise with the right error bars: a false cell in at most ~1 % of fields.
  const FieldGrid g{16, 16, 160, 160, 10};
  const std::vector<double> err(g.cells(), 1.0);
  Random random(11);
  int false_fields = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> psi(g.cells());
    for (auto& p : psi) p = random.normal();
    false_fields += !find_cells(g, psi, err).empty();
  }
  EXPECT_LE(false_fields, 9);  // expected <= 3 of 300 at a 1 % false-alarm rate
}

TEST(FieldSampler, SampledHeatFluxCarriesTheTalliedWallEnergyFlux) {
  // Elastic Fourier flow between walls at 2 and 1: no losses, so the energy flux through
  // every row equals the rate at which the bottom wall injects energy. At packing fraction
  // 1e-3 the collisional part of the flux (not sampled) is about 0.2 %.
  const auto c = parse_case("[physics]\nL_sigma = 400\nN = 204\nalpha = 1\nT_bottom = 2\nT_top = 1\n[walls]\nx = \"elastic\"\n", "t");
  Engine engine(EngineSettings::from_case(c));
  while (engine.tally().events < 200000) engine.step();
  const double t0 = engine.time(), in0 = engine.tally().wall_energy_in[2];
  const FieldGrid grid{3, 6, 400, 400, c.derived.lambda_sigma};
  const auto r = sample_run(engine, grid, 20.0, 40000);
  const double rate = (engine.tally().wall_energy_in[2] - in0) / (engine.time() - t0);
  const auto& q = field(r, "q_y");
  for (int j = 1; j + 1 < grid.ny; ++j) {  // rows away from the Knudsen layers at the walls
    double flux = 0, err2 = 0;
    for (int i = 0; i < grid.nx; ++i) flux += q.value[grid.index(i, j)] * grid.dx(), err2 += std::pow(q.error[grid.index(i, j)] * grid.dx(), 2);
    EXPECT_NEAR(flux, rate, 4 * std::sqrt(err2) + 0.005 * rate) << "row " << j;
  }
}

}  // namespace

namespace {

/// The four-cell pattern's velocity, written out: psi = -sin(2 pi x/L) sin(2 pi y/L),
/// u = d_y psi, v = -d_x psi, divided by its largest speed 2 pi / L.
Vec four_cell_velocity(const Vec& r, double L) {
  const double k = 2 * pi / L;
  return Vec{{-std::sin(k * r[0]) * std::cos(k * r[1]), std::cos(k * r[0]) * std::sin(k * r[1])}};
}

double amplitude_of(const FieldResult& r, const char* name) {
  for (const auto& a : r.amplitudes)
    if (a.name == name) return a.value;
  return std::nan("");
}
double amplitude_error_of(const FieldResult& r, const char* name) {
  for (const auto& a : r.amplitudes)
    if (a.name == name) return a.error;
  return std::nan("");
}

}  // namespace

TEST(PatternAmplitude, AnExactPatternGivesItsSpeedAndNothingInTheOtherPattern) {
  // Bins holding the mean of 0.03 U_p over their area (midpoint rule on 40 x 40 points a
  // bin, relative error ~1e-4): the amplitude is 0.03, and the sine basis being orthogonal
  // on the bins, the other pattern's is zero to round-off.
  const FieldGrid g{8, 8, 4.0, 4.0, 1.0};
  std::vector<double> ux(g.cells()), uy(g.cells());
  const int sub = 40;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      Vec u{{0, 0}};
      for (int q = 0; q < sub; ++q)
        for (int p = 0; p < sub; ++p)
          u += (0.03 / (sub * sub)) *
               four_cell_velocity(Vec{{(i + (p + 0.5) / sub) * g.dx(), (j + (q + 0.5) / sub) * g.dy()}}, 4.0);
      ux[g.index(i, j)] = u[0], uy[g.index(i, j)] = u[1];
    }
  ASSERT_EQ(flow_patterns()[0].name, std::string("four_cell"));
  EXPECT_NEAR(pattern_amplitude(g, flow_patterns()[0], ux, uy), 0.03, 0.03 * 1e-3);
  EXPECT_NEAR(pattern_amplitude(g, flow_patterns()[1], ux, uy), 0.0, 1e-15);
  // The four cells of this field: clockwise in the lower left (psi minimum), as A > 0 says.
  const auto psi = stream_function(g, ux, uy);
  const auto cells = find_cells(g, psi, std::vector<double>(g.cells(), 1e-6));
  ASSERT_EQ(cells.size(), 4u);
  for (const auto& c : cells)
    if (c.x < 2 && c.y < 2) {
      EXPECT_EQ(c.sign, -1);
    }
}

TEST(PatternAmplitude, BinsThatCannotResolveAPatternGiveNoAmplitude) {
  // One column of bins (a 1D flow): each bin averages the pattern out, so its amplitude is
  // not defined, where a projection on round-off would give any number.
  const FieldGrid column{1, 20, 4.0, 4.0, 1.0};
  std::vector<double> ux(column.cells(), 0.01), uy(column.cells(), 0.0);
  for (const auto& pattern : flow_patterns()) EXPECT_TRUE(std::isnan(pattern_amplitude(column, pattern, ux, uy)));
  const FieldGrid resolved{4, 4, 4.0, 4.0, 1.0};  // 2 x 2 bins average each cell out too
  std::vector<double> u2(resolved.cells(), 0.0);
  u2[resolved.index(0, 0)] = 0.01;
  EXPECT_TRUE(std::isfinite(pattern_amplitude(resolved, flow_patterns()[0], u2, u2)));
}

TEST(PatternAmplitude, SyntheticPatternWithNoiseIsRecoveredWithItsErrorBar) {
  // Disks uniform in the box moving with A U_p plus thermal noise: over independent
  // fields the amplitude averages to A and its spread matches the jackknife error bar.
  const double L = 40, A = 0.02;
  const FieldGrid g{8, 8, L, L, 10};
  const int fields = 24;
  double sum = 0, sum2 = 0, error2 = 0;
  for (int f = 0; f < fields; ++f) {
    FieldSampler sampler(g);
    Random random(100 + f);
    std::vector<Vec> r(200), v(200);
    for (int s = 0; s < 400; ++s) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        r[i] = Vec{{random.uniform() * L, random.uniform() * L}};
        v[i] = A * four_cell_velocity(r[i], L) + Vec{{0.2 * random.normal(), 0.2 * random.normal()}};
      }
      sampler.add(r, v);
    }
    const auto result = sampler.finish(1.0, nlohmann::json::object());
    const double a = amplitude_of(result, "four_cell");
    sum += a, sum2 += a * a, error2 += std::pow(amplitude_error_of(result, "four_cell"), 2);
    EXPECT_LT(std::abs(amplitude_of(result, "eight_cell")), 4 * amplitude_error_of(result, "eight_cell"));
  }
  const double mean = sum / fields, spread = std::sqrt((sum2 / fields - mean * mean) * fields / (fields - 1));
  const double error = std::sqrt(error2 / fields);
  // The mean within 3 standard errors of the mean; the spread of 24 values is known to
  // about 15 %, so the jackknife error must match it to 40 %.
  EXPECT_NEAR(mean, A, 3 * spread / std::sqrt(fields));
  EXPECT_NEAR(error / spread, 1.0, 0.4) << "jackknife " << error << ", spread " << spread;
}

TEST(PatternAmplitude, EquilibriumReplicasAverageToZeroWithinTheirErrorBars) {
  // alpha = alpha_w = 1 in the small box with thermal walls: equilibrium, no flow. The
  // amplitudes of 8 replicas (fixed seeds) combined lie within 2 standard errors of zero,
  // and the replicas scatter about their mean as their own error bars say (chi^2 test).
  const int replicas = 8;
  std::vector<Engine> engines;
  std::vector<FieldSampler> samplers;
  std::vector<FieldResult> results;
  Case c;
  for (int k = 0; k < replicas; ++k) {
    c = parse_case("[physics]\nL_over_lambda = 1.875\npacking_fraction = 1e-3\nalpha = 1\nalpha_w = 1\n"
                   "[walls]\nx = \"inelastic\"\ny = \"thermal\"\n",
                   "t", {{"particles.seed", std::to_string(1 + k)}});
    Engine engine(EngineSettings::from_case(c));
    while (engine.tally().pair_collisions < 220 * 500) engine.step();
    const FieldGrid grid{8, 8, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
    const double interval = 0.5 * c.derived.lambda_sigma / std::sqrt(pi / 2);
    samplers.emplace_back(grid);
    double next = engine.time() + interval;
    while (samplers.back().snapshots() < 4000) {
      if (engine.next_event_time() > next) samplers.back().add(engine, next), next += interval;
      else engine.step();
    }
    results.push_back(samplers.back().finish(interval, nlohmann::json::object()));
  }
  std::vector<const FieldSampler*> runs;
  for (const auto& s : samplers) runs.push_back(&s);
  const auto combined = FieldSampler::finish(runs, 0.5 * c.derived.lambda_sigma / std::sqrt(pi / 2), nlohmann::json::object());
  double chi2 = 0;
  int dof = 0;
  for (const char* name : {"four_cell", "eight_cell"}) {
    const double mean = amplitude_of(combined, name), error = amplitude_error_of(combined, name);
    EXPECT_LT(std::abs(mean), 2 * error) << name << ": " << mean << " +- " << error;
    double replica_mean = 0;
    for (const auto& r : results) replica_mean += amplitude_of(r, name) / replicas;
    for (const auto& r : results) chi2 += std::pow((amplitude_of(r, name) - replica_mean) / amplitude_error_of(r, name), 2);
    dof += replicas - 1;
  }
  // chi^2 of 14 degrees of freedom: 99.8 % of draws lie in [4.07, 36.12].
  EXPECT_GT(chi2, 4.07) << "the replicas scatter less than their error bars say";
  EXPECT_LT(chi2, 36.12) << "the replicas scatter more than their error bars say";
  EXPECT_EQ(dof, 14);
}
