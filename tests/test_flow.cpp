// The steady flow (zerog flow): fixed walls return the base state; manufactured solutions
// with the kinetic wall conditions converge at second order for every wall type; the exact
// Jacobian against finite differences with kinetic walls; the elastic gas between equal
// thermal walls is uniform; the elastic Fourier flow against its exact 1D solution and the
// derived jump coefficient.
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "zerog/core/gauss_legendre.hpp"
#include "fourier_exact.hpp"
#include "manufactured.hpp"
#include "wavy_state.hpp"
#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/kinetic_walls.hpp"
#include "zerog/core/case.hpp"

namespace {
using namespace zerog;
using namespace zerog::continuum;
using zerog::testing::ManufacturedCase;
using zerog::testing::Exact;
using zerog::testing::Jet;
using zerog::testing::constant;
using zerog::testing::d_x;
using zerog::testing::d_y;
using zerog::testing::power;
// The Navier-Stokes unknowns of a cell (flow_unknowns.hpp).
constexpr int kN = field_of(navier_stokes_unknowns, "n"), kUx = field_of(navier_stokes_unknowns, "u_x"),
              kUy = field_of(navier_stokes_unknowns, "u_y"), kT = field_of(navier_stokes_unknowns, "T");
constexpr double pi = std::numbers::pi;

Case flow_case(const std::string& text, std::vector<Override> set = {}) { return parse_case(text, "t", set); }

// --- The kinetic wall formulas against quadrature of the half-range integrals ---------------

/// The 2D Grad distribution with the Sonine term (kinetic_walls.hpp), m = 1, at velocity v.
struct Grad {
  double n, T, ux, uy, sxx, sxy, qx, qy, a2;
  double operator()(double vx, double vy) const {
    const double cx = vx - ux, cy = vy - uy, c2 = cx * cx + cy * cy, p = n * T, x = c2 / (2 * T);
    const double phi = (sxx * (cx * cx - cy * cy) + 2 * sxy * cx * cy) / (2 * p * T) +
                       (qx * cx + qy * cy) * (c2 / (4 * T) - 1) / (p * T) + a2 * (x * x / 2 - 2 * x + 1);
    return n / (2 * pi * T) * std::exp(-x) * (1 + phi);
  }
};

/// The integral of g(vx, vy) f over vy > 0 (all vx): Gauss-Legendre on [-12, 12] sqrt(T) x [0, 12] sqrt(T).
template <class G>
double upper_half(const Grad& f, G g) {
  static const auto across = zerog::gauss_legendre(120, -12, 12);
  static const auto up = zerog::gauss_legendre(80, 0, 12);
  const double s = std::sqrt(f.T);
  double sum = 0;
  for (std::size_t i = 0; i < across.x.size(); ++i)
    for (std::size_t j = 0; j < up.x.size(); ++j) {
      const double vx = f.ux + s * across.x[i], vy = s * up.x[j];
      sum += across.w[i] * up.w[j] * s * s * g(vx, vy) * f(vx, vy);
    }
  return sum;
}

TEST(KineticWalls, FormulasMatchQuadratureOfTheHalfRangeIntegrals) {
  // A wall at y = 0 with the gas above (inward normal +y). Maxwell's conditions: for the
  // moments psi odd in v_y, the emitted half (v_y > 0) of the wall's distribution carries the
  // integral of psi that the gas distribution has over v_y > 0. Evaluated by quadrature of
  // the Grad distribution and solved for the stress and heat flux they allow.
  const double n = 1.3, T = 0.7, Tw = 1.1, u = 0.08, a2 = -0.03, sxx = 0.02, qx = -0.015, alpha_w = 0.6;
  const double p = n * T;
  // v_x v_y: the wall emits none (at rest, isotropic in v_x); linear in sigma_xy. The closed
  // form leaves out the product u_t sigma_tt (second order): compare at sigma_xx = 0.
  auto shear = [&](double sxy) {
    return upper_half(Grad{n, T, u, 0, 0, sxy, qx, 0, a2}, [](double vx, double vy) { return vx * vy; });
  };
  const double sigma_xy = -shear(0) / (shear(1) - shear(0));
  EXPECT_NEAR(-sigma_xy, kinetic::thermal_wall_shear(T, p, u, qx, a2), 1e-12);
  // v_y v^2 / 2: a disk emitted by the flux Maxwellian at Tw carries 3 Tw / 2 on average, and
  // the wall emits the particle flux the gas has over v_y > 0 (v_y: zero net mass flux). The
  // closed form is linear in u, sigma, q: compare at u = 0.
  auto energy = [&](double qy) {
    const Grad g{n, T, 0, 0, sxx, 0, qx, qy, a2};
    return upper_half(g, [](double vx, double vy) { return vy * (vx * vx + vy * vy) / 2; }) -
           1.5 * Tw * upper_half(g, [](double, double vy) { return vy; });
  };
  const double qy = -energy(0) / (energy(1) - energy(0));
  EXPECT_NEAR(qy, kinetic::thermal_wall_heat(T, p, sxx, Tw, a2), 1e-12);  // sigma_tt = sigma_xx here
  // An inelastic wall at y = 0: the loss is (1 - alpha_w^2) times the flux of v_y^2 / 2 that
  // the incoming half (v_y < 0) brings, which is the upper half of the mirror image
  // f(v_x, -v_y) (q_y -> -q_y); the heat flux into the gas is minus the loss.
  auto loss_given = [&](double qn) {
    const Grad mirrored{n, T, 0.05, 0, sxx, 0, 0.01, -qn, a2};
    return (1 - alpha_w * alpha_w) * upper_half(mirrored, [](double, double vy) { return vy * vy * vy / 2; });
  };
  const double a = loss_given(0), c = loss_given(1) - a, loss = a / (1 + c);
  EXPECT_NEAR(loss, kinetic::inelastic_wall_loss(T, p, -sxx, alpha_w, a2), 1e-12);  // sigma_nn = sigma_yy
  std::printf("slip stress %.12f, heat flux into the gas %.12f, sidewall loss %.12f\n", sigma_xy, qy, loss);
}

// --- Manufactured solutions -------------------------------------------------------------

/// The continuous steady Navier-Stokes operator at a point: what the discrete rows approximate.
struct Continuum {
  const FlowProblem& p;
  const Exact& e;
  struct Point {
    Jet n, u, v, T, p, eta, txx, txy, qx, qy;
  };
  Point at(double x, double y) const {
    Point s{e.n(x, y), e.u(x, y), e.v(x, y), e.T(x, y), {}, {}, {}, {}, {}, {}};
    s.p = s.n * s.T;
    s.eta = p.k.eta * power(s.T, 0.5);
    s.txx = s.eta * (d_x(s.u) - d_y(s.v));
    s.txy = s.eta * (d_y(s.u) + d_x(s.v));
    const Jet kappa = 4 * p.k.kappa * power(s.T, 0.5), mu = 4 * p.k.mu * power(s.T, 1.5) / s.n;
    s.qx = constant(0.0) - (kappa * d_x(s.T) + mu * d_x(s.n));
    s.qy = constant(0.0) - (kappa * d_y(s.T) + mu * d_y(s.n));
    return s;
  }
  double momentum_x(double x, double y) const {
    const auto s = at(x, y);
    return -s.p.x + s.txx.x + s.txy.y - s.n.v * (s.u.v * s.u.x + s.v.v * s.u.y);
  }
  double momentum_y(double x, double y) const {
    const auto s = at(x, y);
    return -s.p.y - s.txx.y + s.txy.x - s.n.v * (s.u.v * s.v.x + s.v.v * s.v.y);
  }
  double energy(double x, double y) const {
    const auto s = at(x, y);
    const double heating = (s.txx.v * s.txx.v + s.txy.v * s.txy.v) / s.eta.v;
    return -s.n.v * (s.u.v * s.T.x + s.v.v * s.T.y) - s.p.v * (s.u.x + s.v.y) + heating - (s.qx.x + s.qy.y) -
           p.k.zeta * s.n.v * s.n.v * std::pow(s.T.v, 1.5);
  }
  /// The mass flux n u_x (axis 0) or n u_y (axis 1) integrated over a face (3-point Gauss),
  /// so that the cell averages of div(n u) telescope exactly.
  double face_flux(int axis, double fixed, double from, double to) const {
    static const double nodes[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, weights[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double s = 0.5 * (from + to) + 0.5 * (to - from) * nodes[k];
      const auto pt = axis == 0 ? at(fixed, s) : at(s, fixed);
      sum += weights[k] * pt.n.v * (axis == 0 ? pt.u.v : pt.v.v);
    }
    return 0.5 * (to - from) * sum;
  }
  /// The wall forcing (flow_problem.hpp) that the exact solution needs at a wall point.
  double wall(int wall, int condition, double s) const {
    const bool x_wall = wall < 2, high = wall % 2 == 1;
    const double x = x_wall ? (high ? e.L : 0.0) : s, y = x_wall ? s : (high ? e.L : 0.0);
    const auto pt = at(x, y);
    const double in = high ? -1.0 : 1.0;  // the inward normal along the wall's axis
    const Jet& T = pt.T;
    const double dT_in = in * (x_wall ? T.x : T.y), dn_in = in * (x_wall ? pt.n.x : pt.n.y);
    const double q_in = -(4 * p.k.kappa * std::sqrt(T.v) * dT_in + 4 * p.k.mu * std::pow(T.v, 1.5) / pt.n.v * dn_in);
    const double tau_nn = x_wall ? pt.txx.v : -pt.txx.v;  // tau_yy = -tau_xx
    const WallKind kind = p.walls[wall / 2];
    if (kind == WallKind::thermal) {
      if (condition == 0)
        return q_in - p.heat_accommodation * kinetic::thermal_wall_heat(T.v, pt.p.v, tau_nn, p.wall_temperature[wall],
                                                                          p.k.a2);  // sigma_tt = tau_nn
      const Jet& ut = x_wall ? pt.v : pt.u;
      const double du_in = in * (x_wall ? ut.x : ut.y), q_t = x_wall ? pt.qy.v : pt.qx.v;
      return p.k.eta * std::sqrt(T.v) * du_in -
             p.shear_accommodation * kinetic::thermal_wall_shear(T.v, pt.p.v, ut.v, p.creep_factor * q_t, p.k.a2);
    }
    if (condition == 1) return pt.txy.v;
    if (kind == WallKind::inelastic)
      return q_in + kinetic::inelastic_wall_loss(T.v, pt.p.v, -tau_nn, p.alpha_w, p.k.a2);
    return q_in;
  }
};

class KineticManufactured : public ::testing::TestWithParam<ManufacturedCase> {};

TEST_P(KineticManufactured, SecondOrderForEveryWallType) {
  const auto& mc = GetParam();
  const Case c = flow_case(
      "[physics]\nL_over_lambda = 4\nalpha = 0.9\nalpha_w = 0.6\nT_bottom = 1.0\nT_top = 0.9\n"
      "[walls]\nx = \"" +
      mc.walls_x + "\"\ny = \"" + mc.walls_y + "\"\n[continuum]\nwalls = \"kinetic\"\n");
  FlowProblem base = FlowProblem::from_case(c);
  base.wall_temperature = {1.0, 0.9, 1.0, 0.9};
  Exact exact;
  exact.L = base.Lx, exact.periodic_x = mc.walls_x == "periodic";
  std::vector<double> worst_errors, rms_errors;
  for (int cells : {16, 32, 64}) {
    FlowProblem p = base;
    const FlowGrid g{cells, cells};
    const double h = p.Lx / cells;
    const Continuum op{p, exact};
    p.forcing.assign(g.size(), 0.0);
    std::vector<double> start(g.size(), 0.0);
    double mean = 0;
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) {
        const double xc = (i + 0.5) * h, yc = (j + 0.5) * h;
        const double flux =
            op.face_flux(0, (i + 1) * h, j * h, (j + 1) * h) - op.face_flux(0, i * h, j * h, (j + 1) * h) +
            op.face_flux(1, (j + 1) * h, i * h, (i + 1) * h) - op.face_flux(1, j * h, i * h, (i + 1) * h);
        p.forcing[g.index(kN, i, j)] = flux / (h * h);
        const bool x_wall_face = !exact.periodic_x && i == 0, y_wall_face = j == 0;
        if (!x_wall_face) p.forcing[g.index(kUx, i, j)] = -op.momentum_x(i * h, yc);
        if (!y_wall_face) p.forcing[g.index(kUy, i, j)] = -op.momentum_y(xc, j * h);
        p.forcing[g.index(kT, i, j)] = -op.energy(xc, yc);
        start[g.index(kN, i, j)] = exact.n(xc, yc).v, start[g.index(kT, i, j)] = exact.T(xc, yc).v;
        start[g.index(kUx, i, j)] = x_wall_face ? 0.0 : exact.u(i * h, yc).v;
        start[g.index(kUy, i, j)] = y_wall_face ? 0.0 : exact.v(xc, j * h).v;
        mean += start[g.index(kN, i, j)] / (cells * cells);
      }
    p.mean_density = mean;
    p.wall_forcing = [&op](int wall, int condition, double s) { return op.wall(wall, condition, s); };
    const auto solution = solve_flow(p, c, g, &start);
    EXPECT_EQ(solution.continuation_steps, 0);
    double worst = 0, squares = 0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      const double e = std::abs(solution.q[k] - start[k]);
      worst = std::max(worst, e), squares += e * e;
    }
    worst_errors.push_back(worst), rms_errors.push_back(std::sqrt(squares / g.size()));
  }
  auto order = [](const std::vector<double>& e, int k) { return std::log2(e[k] / e[k + 1]); };
  std::printf("%s: rms errors %.3e %.3e %.3e (orders %.3f %.3f), max %.3e %.3e %.3e (orders %.3f %.3f)\n",
              mc.name.c_str(), rms_errors[0], rms_errors[1], rms_errors[2], order(rms_errors, 0), order(rms_errors, 1),
              worst_errors[0], worst_errors[1], worst_errors[2], order(worst_errors, 0), order(worst_errors, 1));
  EXPECT_GT(order(rms_errors, 1), 1.9);
  EXPECT_LT(order(rms_errors, 1), 2.1);
  // The max norm is set by the density of the corner cells, whose order rises toward 2 with
  // the grid (thermal sidewalls: 1.49, 1.69, 1.79 from 16 to 128 cells a side).
  EXPECT_GT(order(worst_errors, 1), 1.6);
  EXPECT_LT(worst_errors[2], 1e-3);  // of fields that vary by 0.05 (u) to 0.3 (T, n)
}

INSTANTIATE_TEST_SUITE_P(Walls, KineticManufactured,
                         ::testing::ValuesIn(zerog::testing::kManufacturedWalls),
                         [](const auto& info) { return info.param.name; });

// --- The other checks --------------------------------------------------------------------

TEST(Flow, JacobianMatchesFiniteDifferencesWithKineticWalls) {
  const FlowGrid g{5, 4};
  for (const auto& [x, y] : {std::pair{"inelastic", "thermal"},
                             {"periodic", "thermal"},
                             {"elastic", "thermal"},
                             {"thermal", "inelastic"},
                             {"thermal", "thermal"}})
    for (double strength : {0.4, 1.0}) {
      auto p = FlowProblem::from_case(flow_case(std::string("[physics]\nL_over_lambda = 3\nalpha = 0.8\nalpha_w = 0.6\n"
                                                            "gravity = 1e-3\n[walls]\nx = \"") +
                                                x + "\"\ny = \"" + y + "\"\n[continuum]\nwalls = \"kinetic\"\n"));
      p.kinetic_strength = strength;
      EXPECT_LT(flow_jacobian_error(p, g, zerog::testing::wavy_state(g)), 1e-7)
          << x << " " << y << " strength " << strength;
    }
}

/// max |a - b| over the entries of one field of two states.
double field_difference(const FlowGrid& g, const std::vector<double>& a, const std::vector<double>& b, int field) {
  double worst = 0;
  for (std::size_t k = static_cast<std::size_t>(field); k < g.size(); k += g.fields)
    worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

TEST(Flow, FixedWallsReturnTheBaseStateInBothBoxes) {
  // From another state (the base state at alpha_w = 1 with a velocity field added), Newton
  // must come back to the hydrostatic base state of zerog basestate: u = 0 to round-off, T
  // and P~ to the solver tolerance.
  for (const char* L : {"15", "1.875"}) {
    const Case c = flow_case(std::string("[physics]\nL_over_lambda = ") + L + "\nalpha = 0.9\nalpha_w = 0.6\n");
    const Case elastic_walls =
        flow_case(std::string("[physics]\nL_over_lambda = ") + L + "\nalpha = 0.9\nalpha_w = 1\n");
    const FlowGrid g{32, 32};
    const auto p = FlowProblem::from_case(c);
    auto start = flow_base_state(FlowProblem::from_case(elastic_walls), elastic_walls, g);
    const auto wavy = zerog::testing::wavy_state(g);
    for (std::size_t k = 0; k < g.size(); k += g.fields)
      start[k + kUx] = 0.01 * wavy[k + kUx], start[k + kUy] = 0.01 * wavy[k + kUy];
    for (int i = 0; i < g.nx; ++i) start[g.index(kUy, i, 0)] = 0.0;
    for (int j = 0; j < g.ny; ++j) start[g.index(kUx, 0, j)] = 0.0;
    const auto flow = solve_flow(p, c, g, &start);
    const auto base = solve_base_state(BaseStateProblem::from_case(c), g.nx, g.ny);
    std::vector<double> expected(g.size(), 0.0);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const double T = base.T[static_cast<std::size_t>(j) * g.nx + i];
        expected[g.index(kN, i, j)] = base.P / T, expected[g.index(kT, i, j)] = T;
      }
    double P = 0;
    for (std::size_t k = 0; k < g.size(); k += g.fields) P += flow.q[k + kN] * flow.q[k + kT] / (g.nx * g.ny);
    std::printf("L = %s: %d Newton iterations; |u| %.2e %.2e, |T - T_base| %.2e, P~ %.12f against %.12f\n", L,
                flow.newton_iterations, field_difference(g, flow.q, expected, kUx),
                field_difference(g, flow.q, expected, kUy), field_difference(g, flow.q, expected, kT), P, base.P);
    EXPECT_GT(flow.newton_iterations, 1);
    EXPECT_LT(field_difference(g, flow.q, expected, kUx), 1e-12);
    EXPECT_LT(field_difference(g, flow.q, expected, kUy), 1e-12);
    EXPECT_LT(field_difference(g, flow.q, expected, kT), 1e-9);
    EXPECT_NEAR(P, base.P, 1e-9);
  }
}

TEST(Flow, NewtonFromAStartBeyondTheFoldGivesUpWhenStalled) {
  // Fixed-wall Navier-Stokes at 36 lambda, alpha = 0.9, on 16^2: the steady states end
  // between alpha_w = 0.8 and 0.6 (the continuum sweep's branch-end test). Newton at 0.6 from
  // the state at 0.8 fails; with give_up_when_stalled it stops once |F| no longer halves over
  // kStallIterations iterations. Where it converges (0.78 from 0.8), it converges as without.
  auto at = [](double alpha_w) {
    return flow_case("[physics]\nL_over_lambda = 36\nalpha = 0.9\nalpha_w = " + std::to_string(alpha_w) + "\n");
  };
  const FlowGrid g{16, 16};
  std::vector<double> start;  // the state at 0.8, followed from alpha_w = 1 (the direct solve stalls at 0.77)
  for (double alpha_w : {1.0, 0.9, 0.8}) {
    const Case c = at(alpha_w);
    start = solve_flow(FlowProblem::from_case(c), c, g, start.empty() ? nullptr : &start).q;
  }
  // The Newton iterations of the solve from the start, before any fallback.
  auto first_newton = [&](double alpha_w, bool give_up, std::vector<double>* q) {
    const Case c = at(alpha_w);
    int iterations = 0;
    bool fell_back = false;
    const FlowProgress count = [&](const std::string& line) {
      if (line.find("failed") != std::string::npos) fell_back = true;
      if (!fell_back && line.rfind("Newton", 0) == 0) ++iterations;
    };
    try {
      auto flow = solve_flow(FlowProblem::from_case(c), c, g, &start, count, {.give_up_when_stalled = give_up});
      if (q) *q = std::move(flow.q);
    } catch (const zerog::RuntimeFailure&) {
      EXPECT_EQ(q, nullptr) << "alpha_w = " << alpha_w;
    }
    return iterations;
  };
  const int stalled = first_newton(0.6, true, nullptr), full = first_newton(0.6, false, nullptr);
  std::vector<double> with_rule, without_rule;
  const int near_with = first_newton(0.78, true, &with_rule), near_without = first_newton(0.78, false, &without_rule);
  std::printf("Newton iterations at alpha_w = 0.6 from 0.8: %d giving up when stalled, %d without; at 0.78: %d, %d\n",
              stalled, full, near_with, near_without);
  EXPECT_LT(stalled, full);
  EXPECT_GT(stalled, kStallIterations);
  EXPECT_EQ(near_with, near_without);
  EXPECT_EQ(with_rule, without_rule);
}

TEST(Flow, ElasticGasBetweenEqualThermalWallsIsUniformWithKineticWalls) {
  const Case c = flow_case("[physics]\nL_over_lambda = 4\nalpha = 1\nalpha_w = 1\n[continuum]\nwalls = \"kinetic\"\n");
  const FlowGrid g{16, 16};
  const auto flow = solve_flow(FlowProblem::from_case(c), c, g);
  const std::vector<double> uniform = flow_base_state(FlowProblem::from_case(c), c, g);
  for (int field : {0, 3}) EXPECT_LT(field_difference(g, flow.q, uniform, field), 1e-13);
  for (int field : {1, 2}) EXPECT_LT(field_difference(g, flow.q, uniform, field), 1e-14);
  EXPECT_NEAR(uniform[3], 1.0, 1e-14);
}

TEST(Flow, ThermalCreepAloneDrivesAnElasticGasAndScalesWithItsCoefficient) {
  // Elastic disks (alpha = 1) with inelastic sidewalls: in Navier-Stokes with kinetic walls
  // the only drive of a flow is thermal creep along the thermal walls, whose temperature
  // varies next to the cold sidewalls (the sidewalls slip freely, and an elastic gas at rest
  // at uniform pressure satisfies the bulk equations whatever its temperature field). With
  // creep_coefficient = 0 the gas is at rest to round-off. A weak creep-driven flow is linear
  // in its drive: at coefficients 0.01 and 0.02 (largest speeds 2e-5 and 3e-5 lambda / tau;
  // its convection of heat makes the flow stronger than linear by 2 % per unit of the
  // coefficient) twice the coefficient gives twice the flow.
  const FlowGrid g{12, 12};
  auto largest_speed = [&](const std::string& creep) {
    const Case c = flow_case("[physics]\nL_over_lambda = 10\nalpha = 1\nalpha_w = 0.9\n[continuum]\nwalls = "
                             "\"kinetic\"\ncreep_coefficient = " + creep + "\n");
    const auto flow = solve_flow(FlowProblem::from_case(c), c, g);
    double u_max = 0;
    for (int field : {kUx, kUy})
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) u_max = std::max(u_max, std::abs(flow.q[g.index(field, i, j)]));
    return u_max;
  };
  const double none = largest_speed("0"), one = largest_speed("0.01"), two = largest_speed("0.02");
  std::printf("largest velocity with creep coefficient 0, 0.01, 0.02: %.3e %.6e %.6e (ratio %.5f)\n", none, one, two,
              two / one);
  EXPECT_LT(none, 1e-12);
  EXPECT_GT(one, 1e-5);
  EXPECT_NEAR(two / one, 2.0, 1e-3);
}

TEST(Flow, ElasticFourierFlowHasTheDerivedTemperatureJump) {
  // Walls at 1.6 and 0.6 (periodic sides), L = 20 lambda: the discrete gas temperatures at the
  // walls converge at second order to the exact solution with the jump condition as derived
  // (Maxwell's coefficient, accommodation 1).
  const double L = 20, Tb = 1.6, Tt = 0.6;
  const auto exact = zerog::testing::fourier_exact(L, Tb, Tt);
  std::printf("exact: gas at the walls %.8f and %.8f (walls %.2f, %.2f), P~ %.8f\n", exact[0], exact[1], Tb, Tt,
              exact[2]);
  std::vector<double> errors;
  for (int n : {16, 32, 64}) {
    const Case c = flow_case(
        "[physics]\nL_over_lambda = 20\nalpha = 1\nT_bottom = 1.6\nT_top = 0.6\n[walls]\nx = "
        "\"periodic\"\n[continuum]\nwalls = \"kinetic\"\njump_coefficient = 3.3421710328413337\ngrid = [4, " +
        std::to_string(n) + "]\n");
    const auto p = FlowProblem::from_case(c);
    const FlowGrid g{4, n};
    const auto flow = solve_flow(p, c, g);
    // The gas at the walls: psi extrapolated linearly from the first two cells (psi is linear).
    auto wall = [&](int j0, int j1) {
      const double a = std::pow(flow.q[g.index(kT, 0, j0)], 1.5), b = std::pow(flow.q[g.index(kT, 0, j1)], 1.5);
      return std::pow(1.5 * a - 0.5 * b, 2.0 / 3.0);
    };
    const double gb = wall(0, 1), gt = wall(n - 1, n - 2);
    errors.push_back(std::max(std::abs(gb - exact[0]), std::abs(gt - exact[1])));
    std::printf("%d cells: gas at the walls %.8f %.8f, error %.3e\n", n, gb, gt, errors.back());
  }
  EXPECT_LT(errors.back(), 1e-5);
  EXPECT_GT(std::log2(errors[1] / errors[2]), 1.8);
  // In the limit of a small temperature difference the jump is c lambda_local dT/dn with the
  // derived coefficient c = 4 sqrt(2 pi) / 3 (docs/continuum.md), lambda_local = 1 / n.
  const double dT = 0.002, small = 1 + dT;
  const auto near = zerog::testing::fourier_exact(L, small, 1.0);
  const double gradient = (near[1] - near[0]) / L, n_wall = near[2] / near[0];
  const double coefficient = (near[0] - small) / (gradient / n_wall);
  std::printf("jump coefficient %.6f against 4 sqrt(2 pi) / 3 = %.6f\n", coefficient, 4 * std::sqrt(2 * pi) / 3);
  EXPECT_NEAR(coefficient, 4 * std::sqrt(2 * pi) / 3, 1e-3 * coefficient);
}

}  // namespace
