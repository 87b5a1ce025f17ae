// Linear stability: the Jacobian of the discrete granular Navier-Stokes residual, and the
// spectrum against the analytic hydrodynamic modes of uniform gases (elastic, and the
// homogeneous cooling state in its scaled variables), the elastic box with thermal walls,
// and grid convergence in a granular box.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <petscsys.h>

#include "zerog/continuum/stability.hpp"
#include "zerog/continuum/threshold.hpp"
#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "wavy_state.hpp"

namespace {
using namespace zerog;
using namespace zerog::continuum;
constexpr double pi = 3.14159265358979323846;

Case make_case(const std::string& walls_x, const std::string& walls_y, double alpha, double alpha_w, double L) {
  return parse_case("[physics]\nL_over_lambda = " + std::to_string(L) + "\nalpha = " + std::to_string(alpha) +
                        "\nalpha_w = " + std::to_string(alpha_w) + "\n[walls]\nx = \"" + walls_x + "\"\ny = \"" +
                        walls_y + "\"\n",
                    "t");
}

/// Internal units (lambda, sqrt(T0/m)), so that the analytic rates compare directly.
FlowProblem internal(const Case& c) {
  auto p = FlowProblem::from_case(c);
  p.rate_unit = 1.0;
  return p;
}

TEST(Stability, AnalyticJacobianMatchesFiniteDifferences) {
  const FlowGrid g{5, 4};
  for (const auto& [x, y, alpha] : {std::tuple{"inelastic", "thermal", 0.8}, {"periodic", "thermal", 0.8},
                                    {"elastic", "thermal", 0.9}, {"thermal", "inelastic", 0.7},
                                    {"periodic", "periodic", 0.8}}) {
    const auto p = internal(make_case(x, y, alpha, x == std::string("periodic") && y == std::string("periodic") ? 1.0 : 0.6, 3.0));
    EXPECT_LT(flow_jacobian_error(p, g, zerog::testing::wavy_state(g)), 1e-7) << x << " " << y;
  }
}

/// The nearest computed eigenvalue to `s` and its distance.
double distance_to_spectrum(const Spectrum& spectrum, std::complex<double> s) {
  double best = 1e300;
  for (const auto& m : spectrum.modes) best = std::min(best, std::abs(std::complex<double>(m.re, m.im) - s));
  return best;
}

TEST(Stability, PeriodicElasticGasHasTheNavierStokesDispersionRelation) {
  // Uniform gas (n = T = 1, eta = 1, kappa = 4 in lambda units): shear s = -k^2, and the
  // longitudinal modes are the eigenvalues of
  //   s (n, u, T) = (-i k u, -i k (n + T) - k^2 u, -i k u - 4 k^2 T).
  // L = 30 lambda keeps the k = 2 pi / L modes well inside the band of modes near s = -1/eta
  // (the density mode's large-k limit), so that a few dozen eigenvalues reach them.
  const auto c = make_case("periodic", "periodic", 1.0, 1.0, 30.0);
  const auto p = internal(c);
  const double L = p.Lx, k = 2 * pi / L;
  Eigen::Matrix3cd M;
  const std::complex<double> ik(0, k);
  M << 0, -ik, 0, -ik, -k * k, -ik, 0, -ik, -4 * k * k;
  const Eigen::ComplexEigenSolver<Eigen::Matrix3cd> longitudinal(M);
  std::vector<std::complex<double>> exact{{-k * k, 0}};
  for (int m = 0; m < 3; ++m) exact.push_back(longitudinal.eigenvalues()[m]);
  std::vector<std::vector<double>> errors(exact.size());
  for (int n : {12, 24, 48}) {
    const FlowGrid g{n, n};
    const auto spectrum = solve_stability(p, g, flow_base_state(p, c, g), 40);
    for (std::size_t m = 0; m < exact.size(); ++m) errors[m].push_back(distance_to_spectrum(spectrum, exact[m]));
  }
  for (std::size_t m = 0; m < exact.size(); ++m) {
    std::printf("mode %.6f%+.6fi: errors %.3e %.3e %.3e, orders %.3f %.3f\n", exact[m].real(), exact[m].imag(),
                errors[m][0], errors[m][1], errors[m][2], std::log2(errors[m][0] / errors[m][1]),
                std::log2(errors[m][1] / errors[m][2]));
    EXPECT_LT(errors[m][2], 2e-3 * std::abs(exact[m]));
    EXPECT_GT(std::log2(errors[m][1] / errors[m][2]), 1.8);
    EXPECT_LT(std::log2(errors[m][1] / errors[m][2]), 2.2);
  }
}

/// The largest growth rate among modes of pure transverse velocity with zero mean (the
/// shear modes at k != 0).
double shear_rate(const Spectrum& s) {
  double best = -1e300;
  for (const auto& m : s.modes) {
    constexpr int n = field_of(navier_stokes_unknowns, "n"), u_x = field_of(navier_stokes_unknowns, "u_x"),
                  u_y = field_of(navier_stokes_unknowns, "u_y"), T = field_of(navier_stokes_unknowns, "T");
    double thermo = 0, flow = 0, mean = 0;
    for (std::size_t c = 0; c < m.real[n].size(); ++c) {
      thermo = std::max({thermo, std::abs(m.real[n][c]), std::abs(m.real[T][c])});
      flow = std::max({flow, std::abs(m.real[u_x][c]), std::abs(m.real[u_y][c])});
      mean += m.real[u_x][c] + m.real[u_y][c];
    }
    if (m.im == 0 && thermo < 1e-8 * flow && std::abs(mean) < 1e-8 * flow * m.real[n].size()) best = std::max(best, m.re);
  }
  return best;
}

TEST(Stability, HomogeneousCoolingShearModeGrowthRate) {
  // In the scaled variables: s = zeta*/2 - eta* k^2, unstable for L > 2 pi lambda sqrt(2 eta*/zeta*).
  const auto k = transport_coefficients(0.9);
  const double critical = 2 * pi * std::sqrt(2 * k.eta / k.zeta);
  EXPECT_NEAR(critical, 29.3, 0.05);  // docs/physics.md section 5
  for (double size : {0.8 * critical, 1.25 * critical}) {
    const auto c = make_case("periodic", "periodic", 0.9, 1.0, size);
    const auto p = internal(c);
    const double L = p.Lx;  // from the integer N
    const FlowGrid g{24, 24};
    const double wave = 2 * pi / L, exact = k.zeta / 2 - k.eta * wave * wave;
    // The discrete shear mode: the Laplacian's symbol at this wave number.
    const double h = L / g.nx, discrete = k.zeta / 2 - k.eta * std::pow(2 / h * std::sin(wave * h / 2), 2);
    const double s = shear_rate(solve_stability(p, g, flow_base_state(p, c, g), 24));
    std::printf("L = %.3f lambda: shear rate %.8f, analytic %.8f, discrete symbol %.8f\n", L, s, exact, discrete);
    EXPECT_NEAR(s, discrete, 1e-9);
    EXPECT_NEAR(s, exact, 0.02 * std::abs(exact));
    EXPECT_EQ(s > 0, L > critical);
  }
}

TEST(Stability, HomogeneousCoolingCriticalSizeFromTheOnsetSearch) {
  // The onset search along L / lambda finds where the shear mode turns unstable: the
  // discrete critical size, (2 n / L) sin(pi / n) = sqrt(zeta* / (2 eta*)), and within the
  // discretisation error of the analytic one. The frame modes (uniform flow) are excluded.
  const auto k = transport_coefficients(0.9);
  const int n = 24;
  const double rate = std::sqrt(k.zeta / (2 * k.eta));
  const double analytic = 2 * pi / rate, discrete = 2 * n * std::sin(pi / n) / rate;
  const auto onset = find_onset(
      [&](double L) {
        auto c = make_case("periodic", "periodic", 0.9, 1.0, L);
        c.continuum.grid = {n, n};
        return c;
      },
      "L_over_lambda", {16, 24, 32, 40}, 1e-3, 24);
  ASSERT_TRUE(onset.value.has_value()) << onset.status;
  std::printf("critical size %.5f lambda (bracket %.5f - %.5f), discrete %.5f, analytic %.5f; sector %s\n",
              *onset.value, onset.low, onset.high, discrete, analytic, onset.sector.c_str());
  EXPECT_NEAR(*onset.value, discrete, 1e-3);
  EXPECT_NEAR(*onset.value, analytic, 0.01 * analytic);
  EXPECT_EQ(onset.frequency, 0.0);
}

TEST(Stability, OnsetSearchReportsAStableRangeWithoutInventingAThreshold) {
  // The elastic box with thermal walls is stable at every alpha_w (no dissipation anywhere
  // at alpha_w = 1, only sidewall losses below): no threshold, the least stable mode given.
  const auto onset = find_onset(
      [&](double aw) {
        auto c = make_case("inelastic", "thermal", 1.0, aw, 4.0);
        c.continuum.grid = {16, 16};
        return c;
      },
      "alpha_w", {1.0, 0.5, 0.0}, 1e-3, 8);
  EXPECT_FALSE(onset.value.has_value());
  EXPECT_EQ(onset.status, "stable on the whole range");
  EXPECT_EQ(onset.scan.size(), 3u);
  ASSERT_TRUE(onset.least_stable.solved);
  EXPECT_LT(onset.least_stable.re, 0.0);
}

TEST(Stability, ShiftInvertFindsTheLeadingEigenvalueOfTheWholeSpectrum) {
  // The eigenvalues nearest zero must include the one of largest real part. In the small
  // box the band of density modes (s near -p / eta) lies nearer zero than the hydrodynamic
  // modes, so check against every eigenvalue of the pencil (dense LAPACK, 12^2 grid).
  const auto c = make_case("inelastic", "thermal", 0.6, 0.3, 1.875);
  const auto p = internal(c);
  const FlowGrid g{12, 12};
  const auto base = flow_base_state(p, c, g);
  const auto nearest = solve_stability(p, g, base, 8);
  PetscOptionsSetValue(nullptr, "-stab_eps_type", "lapack");
  PetscOptionsSetValue(nullptr, "-stab_st_type", "shift");
  PetscOptionsSetValue(nullptr, "-stab_eps_which", "largest_real");
  const auto all = solve_stability(p, g, base, static_cast<int>(g.size()));
  for (const char* name : {"-stab_eps_type", "-stab_st_type", "-stab_eps_which"}) PetscOptionsClearValue(nullptr, name);
  ASSERT_GE(nearest.leading, 0);
  ASSERT_GE(all.leading, 0);
  const auto& a = nearest.modes[nearest.leading];
  const auto& b = all.modes[all.leading];
  std::printf("leading: shift-invert %.10f%+.10fi, whole spectrum (%zu eigenvalues) %.10f%+.10fi\n", a.re, a.im,
              all.modes.size(), b.re, b.im);
  EXPECT_GT(all.modes.size(), g.size() / 2);
  EXPECT_NEAR(a.re, b.re, 1e-8 * std::abs(b.re));
}

/// The leading eigenvalue (the least stable mode that keeps the particle number) at
/// 16^2, 32^2 and 64^2, and the observed order of its convergence.
double leading_order(const Case& c, int nev, bool check_stable) {
  const auto p = internal(c);
  std::vector<std::complex<double>> leading;
  for (int n : {16, 32, 64}) {
    const FlowGrid g{n, n};
    const auto s = solve_stability(p, g, flow_base_state(p, c, g), nev);
    int zero_modes = 0;
    for (const auto& m : s.modes) {
      if (m.conserved == "particle number") {
        ++zero_modes;
        EXPECT_LT(std::abs(m.re), 1e-9);
      } else if (check_stable) {
        EXPECT_LT(m.re, 0.0);
      }
    }
    EXPECT_EQ(zero_modes, 1);
    EXPECT_GE(s.leading, 0);
    if (s.leading < 0) return 0;
    const auto& m = s.modes[s.leading];
    leading.push_back({m.re, std::abs(m.im)});
    std::printf("%d^2: leading %.8f %+.8fi (%s)\n", n, m.re, m.im, m.sector.c_str());
  }
  const double order = std::log2(std::abs(leading[0] - leading[1]) / std::abs(leading[1] - leading[2]));
  std::printf("observed order %.3f\n", order);
  return order;
}

TEST(Stability, ElasticBoxWithThermalWallsIsStableAndConverges) {
  // L = 15 lambda: the hydrodynamic modes lie nearer zero than the band of grid-dependent
  // modes that gathers near s = -0.5 (density modes at k lambda >> 1, outside Navier-Stokes).
  const double order = leading_order(make_case("inelastic", "thermal", 1.0, 1.0, 15.0), 8, true);
  EXPECT_GT(order, 1.7);
  EXPECT_LT(order, 2.3);
}

TEST(Stability, LeadingEigenvalueConvergesInAGranularBox) {
  const double order = leading_order(make_case("inelastic", "thermal", 0.9, 0.6, 15.0), 8, false);
  EXPECT_GT(order, 1.7);
  EXPECT_LT(order, 2.3);
}

TEST(Stability, SpectrumFileHoldsTheBaseStateOfEveryModel) {
  // The base n and T of stability.h5, read by name from any model's unknowns (a 13-moment
  // grid once gave sigma values for T, read as if it had four fields a cell).
  auto c = make_case("inelastic", "thermal", 0.9, 0.6, 3.0);
  c.continuum.walls = ContinuumWalls::kinetic;
  for (const char* model : {"navier-stokes", "grad13"}) {
    c.continuum.model = model;
    const auto p = FlowProblem::from_case(c);
    const auto g = p.grid({4, 4});
    std::vector<double> base(g.size());
    for (std::size_t k = 0; k < base.size(); ++k) base[k] = 1.0 + static_cast<double>(k);  // each entry its own value
    const auto set = spectrum_fields(Spectrum{}, c, g, base, 0);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t cell = static_cast<std::size_t>(j) * g.nx + i;
        EXPECT_EQ(set.find("T")->value[cell], base[g.index(g.field("T"), i, j)]) << model;
        EXPECT_EQ(set.find("n")->value[cell], base[g.index(g.field("n"), i, j)] * c.derived.number_density) << model;
      }
  }
}

}  // namespace
