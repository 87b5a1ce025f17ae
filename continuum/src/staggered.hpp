#pragma once
// What the continuum models share on the staggered grid of flow_problem.hpp: the unknowns
// as scalars of any type S, the walls' geometry, the mass balance and the inertia of the
// momentum balances. `Model` (CRTP) supplies the face velocities with their ghosts beyond
// the walls, U(i, j) and V(i, j).
#include <cmath>
#include <utility>

#include "zerog/continuum/dual.hpp"
#include "zerog/continuum/flow_problem.hpp"

namespace zerog::continuum {

template <class Model, class S, class Read>
class Staggered {
 public:
  Staggered(const FlowProblem& p, const FlowGrid& g, Read read)
      : p_(p), g_(g), read_(read), hx_(p.Lx / g.nx), hy_(p.Ly / g.ny), px_(p.walls[0] == WallKind::periodic),
        py_(p.walls[1] == WallKind::periodic) {}

  // The hydrodynamic fields, numbered alike in every model's table (flow_unknowns.hpp).
  static constexpr int n_field = field_of(navier_stokes_unknowns, "n"),
                       u_x_field = field_of(navier_stokes_unknowns, "u_x"),
                       u_y_field = field_of(navier_stokes_unknowns, "u_y"),
                       T_field = field_of(navier_stokes_unknowns, "T");

  S n(int i, int j) const { return get(n_field, i, j); }
  S T(int i, int j) const { return get(T_field, i, j); }
  S pressure(int i, int j) const { return n(i, j) * T(i, j); }

 protected:
  const Model& model() const { return static_cast<const Model&>(*this); }
  int wrap_x(int i) const { return px_ ? (i % g_.nx + g_.nx) % g_.nx : i; }
  int wrap_y(int j) const { return py_ ? (j % g_.ny + g_.ny) % g_.ny : j; }
  S get(int field, int i, int j) const { return read_(g_.index(field, wrap_x(i), wrap_y(j))); }
  static S psi_of(S temperature) {
    using std::sqrt;
    return temperature * sqrt(temperature);
  }
  static S positive(S x) { return value_of(x) > 1e-300 ? x : S(1e-300); }
  bool wall_face_x(int i) const { return !px_ && (i == 0 || i == g_.nx); }
  bool wall_face_y(int j) const { return !py_ && (j == 0 || j == g_.ny); }
  /// The field and cell of a row.
  std::pair<int, std::pair<int, int>> locate(std::size_t r) const {
    const int field = static_cast<int>(r % g_.fields), cell = static_cast<int>(r / g_.fields);
    return {field, {cell % g_.nx, cell / g_.nx}};
  }
  S forced(std::size_t r, S f) const { return p_.forcing.empty() ? f : f + p_.forcing[r]; }

  // --- walls: 0 left, 1 right, 2 bottom, 3 top; k the cell (face) index along the wall,
  // depth d the cell's distance from it in cells.
  int along(int wall) const { return wall < 2 ? g_.ny : g_.nx; }
  double normal_step(int wall) const { return wall < 2 ? hx_ : hy_; }
  double tangent_step(int wall) const { return wall < 2 ? hy_ : hx_; }
  bool periodic_along(int wall) const { return wall < 2 ? py_ : px_; }
  WallKind kind(int wall) const { return p_.walls[wall / 2]; }
  std::pair<int, int> cell(int wall, int k, int d) const {
    switch (wall) {
      case 0: return {d, k};
      case 1: return {g_.nx - 1 - d, k};
      case 2: return {k, d};
      default: return {k, g_.ny - 1 - d};
    }
  }
  S at_depth(int field, int wall, int k, int d) const {
    const auto [i, j] = cell(wall, k, d);
    return get(field, i, j);
  }
  S pressure_at_depth(int wall, int k, int d) const {
    const auto [i, j] = cell(wall, k, d);
    return pressure(i, j);
  }
  /// A cell-centred quantity extrapolated to wall face k at second order from the first two cells.
  template <class F>
  S extrapolated(int wall, int k, F value) const {
    const auto [i0, j0] = cell(wall, k, 0);
    const auto [i1, j1] = cell(wall, k, 1);
    return 1.5 * value(i0, j0) - 0.5 * value(i1, j1);
  }
  /// d p / d n (inward) at the wall, second order from three cells.
  S pressure_slope_in(int wall, int k) const {
    return (-2.0 * pressure_at_depth(wall, k, 0) + 3.0 * pressure_at_depth(wall, k, 1) -
            pressure_at_depth(wall, k, 2)) /
           normal_step(wall);
  }
  double forcing(int wall, int condition, double s) const {
    return p_.wall_forcing ? p_.wall_forcing(wall, condition, s) : 0.0;
  }

  S mass(int i, int j) const {
    auto flux_x = [&](int f) { return wall_face_x(f) ? S(0.0) : 0.5 * (n(f - 1, j) + n(f, j)) * model().U(f, j); };
    auto flux_y = [&](int f) { return wall_face_y(f) ? S(0.0) : 0.5 * (n(i, f - 1) + n(i, f)) * model().V(i, f); };
    return -(flux_x(i + 1) - flux_x(i)) / hx_ - (flux_y(j + 1) - flux_y(j)) / hy_;
  }

  /// n (u . grad) u on the x-face (i, j) and on the y-face (i, j), and n at the face.
  S inertia_x(int i, int j, const S& nf) const {
    const Model& m = model();
    const S u = m.U(i, j), v = 0.25 * (m.V(i - 1, j) + m.V(i, j) + m.V(i - 1, j + 1) + m.V(i, j + 1));
    return nf * (u * (m.U(i + 1, j) - m.U(i - 1, j)) / (2 * hx_) + v * (m.U(i, j + 1) - m.U(i, j - 1)) / (2 * hy_));
  }
  S inertia_y(int i, int j, const S& nf) const {
    const Model& m = model();
    const S v = m.V(i, j), u = 0.25 * (m.U(i, j - 1) + m.U(i + 1, j - 1) + m.U(i, j) + m.U(i + 1, j));
    return nf * (u * (m.V(i + 1, j) - m.V(i - 1, j)) / (2 * hx_) + v * (m.V(i, j + 1) - m.V(i, j - 1)) / (2 * hy_));
  }
  /// n u . grad T at the centre of cell (i, j) (mean of the face upwind-free differences).
  S temperature_advection(int i, int j) const {
    const Model& m = model();
    auto advect_x = [&](int f) { return wall_face_x(f) ? S(0.0) : m.U(f, j) * (T(f, j) - T(f - 1, j)) / hx_; };
    auto advect_y = [&](int f) { return wall_face_y(f) ? S(0.0) : m.V(i, f) * (T(i, f) - T(i, f - 1)) / hy_; };
    return n(i, j) * 0.5 * (advect_x(i) + advect_x(i + 1) + advect_y(j) + advect_y(j + 1));
  }
  S divergence(int i, int j) const {
    const Model& m = model();
    return (m.U(i + 1, j) - m.U(i, j)) / hx_ + (m.V(i, j + 1) - m.V(i, j)) / hy_;
  }

  const FlowProblem& p_;
  const FlowGrid& g_;
  Read read_;
  double hx_, hy_;
  bool px_, py_;
};

}  // namespace zerog::continuum
