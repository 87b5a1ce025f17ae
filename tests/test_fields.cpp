// Field sampling and convection diagnostics against states where the answer is known.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/flow_diagnostics.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;
constexpr double pi = std::numbers::pi;

const Field& field(const FieldResult& r, const char* name) { return *r.fields.find(name); }

/// Runs an engine and samples it every `interval` for `snapshots` snapshots.
FieldResult sample_run(Engine& engine, const FieldGrid& grid, double interval, int snapshots) {
  FieldSampler sampler(grid);
  double next = engine.time() + interval;
  while (sampler.snapshots() < snapshots) {
    if (engine.next_event_time() > next) sampler.add(engine, next), next += interval;
    else engine.step();
  }
  return sampler.finish(interval, nlohmann::json::object());
}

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
