#include "zerog/continuum/stability.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <petscmat.h>
#include <slepceps.h>

#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

/// Forward-mode derivative along one unknown: A = dF/dq is then exact to round-off and
/// comes from the very code that evaluates F.
struct Dual {
  double v = 0, d = 0;
  Dual(double value = 0, double derivative = 0) : v(value), d(derivative) {}
};
Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
Dual operator-(Dual a) { return {-a.v, -a.d}; }
Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
Dual operator*(double a, Dual b) { return {a * b.v, a * b.d}; }
Dual operator/(Dual a, double b) { return {a.v / b, a.d / b}; }
Dual& operator-=(Dual& a, Dual b) { return a = a - b; }
Dual sqrt(Dual a) {
  const double r = std::sqrt(a.v);
  return {r, a.d / (2.0 * r)};
}

/// The discrete granular Navier-Stokes equations, one row at a time; `read(index)` gives an
/// unknown as a scalar of type S. Walls: u_n = 0 everywhere; thermal walls no-slip,
/// inelastic and elastic walls perfect slip (ghost velocities mirror the inside one).
template <class S, class Read>
class Equations {
 public:
  Equations(const FlowProblem& p, const FlowGrid& g, Read read)
      : p_(p), g_(g), read_(read), hx_(p.Lx / g.nx), hy_(p.Ly / g.ny),
        px_(p.walls[0] == WallKind::periodic), py_(p.walls[1] == WallKind::periodic),
        no_slip_x_(p.walls[0] == WallKind::thermal), no_slip_y_(p.walls[1] == WallKind::thermal) {}

  S row(std::size_t r) const {
    const int field = static_cast<int>(r % 4), cell = static_cast<int>(r / 4);
    const int i = cell % g_.nx, j = cell / g_.nx;
    switch (field) {
      case 0: return mass(i, j);
      case 1: return momentum_x(i, j);
      case 2: return momentum_y(i, j);
      default: return energy(i, j);
    }
  }

 private:
  int wrap_x(int i) const { return px_ ? (i % g_.nx + g_.nx) % g_.nx : i; }
  int wrap_y(int j) const { return py_ ? (j % g_.ny + g_.ny) % g_.ny : j; }
  S get(int field, int i, int j) const { return read_(g_.index(field, wrap_x(i), wrap_y(j))); }
  S n(int i, int j) const { return get(0, i, j); }
  S T(int i, int j) const { return get(3, i, j); }
  S pressure(int i, int j) const { return n(i, j) * T(i, j); }
  S eta(int i, int j) const {
    using std::sqrt;
    return p_.k.eta * sqrt(T(i, j));
  }
  bool wall_face_x(int i) const { return !px_ && (i == 0 || i == g_.nx); }
  bool wall_face_y(int j) const { return !py_ && (j == 0 || j == g_.ny); }

  /// u_x on face i of row j; rows -1 and ny are ghosts across the y walls.
  S U(int i, int j) const {
    if (!py_ && (j < 0 || j >= g_.ny)) {
      const S inside = U(i, j < 0 ? 0 : g_.ny - 1);
      return no_slip_y_ ? -inside : inside;
    }
    if (wall_face_x(i)) return S(0.0);
    return get(1, i, j);
  }
  S V(int i, int j) const {
    if (!px_ && (i < 0 || i >= g_.nx)) {
      const S inside = V(i < 0 ? 0 : g_.nx - 1, j);
      return no_slip_x_ ? -inside : inside;
    }
    if (wall_face_y(j)) return S(0.0);
    return get(2, i, j);
  }

  /// tau_xx = -tau_yy at a cell centre (no bulk viscosity, d = 2).
  S tau_xx(int i, int j) const {
    return eta(i, j) * ((U(i + 1, j) - U(i, j)) / hx_ - (V(i, j + 1) - V(i, j)) / hy_);
  }
  /// tau_xy at the corner (x_i, y_j): zero on a slip wall, one-sided on a no-slip one.
  S tau_xy(int i, int j) const {
    const bool xwall = wall_face_x(i), ywall = wall_face_y(j);
    if (xwall && ywall) return S(0.0);
    if (ywall) {
      if (!no_slip_y_) return S(0.0);
      const int in = j == 0 ? 0 : g_.ny - 1;
      const double sign = j == 0 ? 1.0 : -1.0;
      return 0.5 * (eta(i - 1, in) + eta(i, in)) * (sign * U(i, in) / (0.5 * hy_));
    }
    if (xwall) {
      if (!no_slip_x_) return S(0.0);
      const int in = i == 0 ? 0 : g_.nx - 1;
      const double sign = i == 0 ? 1.0 : -1.0;
      return 0.5 * (eta(in, j - 1) + eta(in, j)) * (sign * V(in, j) / (0.5 * hx_));
    }
    const S eta_corner = 0.25 * (eta(i - 1, j - 1) + eta(i, j - 1) + eta(i - 1, j) + eta(i, j));
    return eta_corner * ((U(i, j) - U(i, j - 1)) / hy_ + (V(i, j) - V(i - 1, j)) / hx_);
  }

  S mass(int i, int j) const {
    auto flux_x = [&](int f) { return wall_face_x(f) ? S(0.0) : 0.5 * (n(f - 1, j) + n(f, j)) * U(f, j); };
    auto flux_y = [&](int f) { return wall_face_y(f) ? S(0.0) : 0.5 * (n(i, f - 1) + n(i, f)) * V(i, f); };
    return -(flux_x(i + 1) - flux_x(i)) / hx_ - (flux_y(j + 1) - flux_y(j)) / hy_;
  }

  S momentum_x(int i, int j) const {
    if (wall_face_x(i)) return -get(1, i, j);  // u_n = 0
    const S nf = 0.5 * (n(i - 1, j) + n(i, j)), u = U(i, j);
    S f = -(pressure(i, j) - pressure(i - 1, j)) / hx_ + (tau_xx(i, j) - tau_xx(i - 1, j)) / hx_ +
          (tau_xy(i, j + 1) - tau_xy(i, j)) / hy_;
    const S v = 0.25 * (V(i - 1, j) + V(i, j) + V(i - 1, j + 1) + V(i, j + 1));
    f -= nf * (u * (U(i + 1, j) - U(i - 1, j)) / (2 * hx_) + v * (U(i, j + 1) - U(i, j - 1)) / (2 * hy_));
    return f + 0.5 * p_.cooling_frame * nf * u;
  }

  S momentum_y(int i, int j) const {
    if (wall_face_y(j)) return -get(2, i, j);
    const S nf = 0.5 * (n(i, j - 1) + n(i, j)), v = V(i, j);
    S f = -(pressure(i, j) - pressure(i, j - 1)) / hy_ - (tau_xx(i, j) - tau_xx(i, j - 1)) / hy_ +
          (tau_xy(i + 1, j) - tau_xy(i, j)) / hx_;
    const S u = 0.25 * (U(i, j - 1) + U(i + 1, j - 1) + U(i, j) + U(i + 1, j));
    f -= nf * (u * (V(i + 1, j) - V(i - 1, j)) / (2 * hx_) + v * (V(i, j + 1) - V(i, j - 1)) / (2 * hy_));
    return f + 0.5 * p_.cooling_frame * nf * v;
  }

  /// The heat flux along +axis through a wall face: `c`, `in`, `in2` the cells from the
  /// wall inward, `outward` +1 when the wall's outward normal is +axis.
  S wall_heat_flux(int wall, double outward, S Tc, S Tin, S nc, S nin, S nin2, double h) const {
    using std::sqrt;
    switch (p_.walls[wall / 2]) {
      case WallKind::thermal: {
        const double Tw = p_.wall_temperature[wall];
        const S dT_out = (Tw - Tc) / (0.5 * h);
        const S dn_out = (2.0 * nc - 3.0 * nin + nin2) / h;  // second order at the wall
        const S nw = 1.5 * nc - 0.5 * nin;
        const double kappa_w = 4 * p_.k.kappa * std::sqrt(Tw);
        const S mu_w = 4 * p_.k.mu * Tw * std::sqrt(Tw) / nw;
        return outward * (-kappa_w * dT_out - mu_w * dn_out);
      }
      case WallKind::inelastic: {
        // Energy lost per unit length and time: (1 - alpha_w^2) p sqrt(T / (2 pi m)).
        const S Tw = 1.5 * Tc - 0.5 * Tin, nw = 1.5 * nc - 0.5 * nin;
        const double loss = (1 - p_.alpha_w * p_.alpha_w) / std::sqrt(2 * std::numbers::pi);
        return outward * loss * nw * Tw * sqrt(Tw);
      }
      default: return S(0.0);
    }
  }
  S heat_flux_x(int f, int j) const {
    using std::sqrt;
    if (!wall_face_x(f)) {
      const S Tf = 0.5 * (T(f - 1, j) + T(f, j)), nf = 0.5 * (n(f - 1, j) + n(f, j));
      return -4 * p_.k.kappa * sqrt(Tf) * (T(f, j) - T(f - 1, j)) / hx_ -
             4 * p_.k.mu * Tf * sqrt(Tf) / nf * (n(f, j) - n(f - 1, j)) / hx_;
    }
    const bool left = f == 0;
    const int c = left ? 0 : g_.nx - 1, step = left ? 1 : -1;
    return wall_heat_flux(left ? 0 : 1, left ? -1.0 : 1.0, T(c, j), T(c + step, j), n(c, j), n(c + step, j),
                          n(c + 2 * step, j), hx_);
  }
  S heat_flux_y(int i, int f) const {
    using std::sqrt;
    if (!wall_face_y(f)) {
      const S Tf = 0.5 * (T(i, f - 1) + T(i, f)), nf = 0.5 * (n(i, f - 1) + n(i, f));
      return -4 * p_.k.kappa * sqrt(Tf) * (T(i, f) - T(i, f - 1)) / hy_ -
             4 * p_.k.mu * Tf * sqrt(Tf) / nf * (n(i, f) - n(i, f - 1)) / hy_;
    }
    const bool bottom = f == 0;
    const int c = bottom ? 0 : g_.ny - 1, step = bottom ? 1 : -1;
    return wall_heat_flux(bottom ? 2 : 3, bottom ? -1.0 : 1.0, T(i, c), T(i, c + step), n(i, c), n(i, c + step),
                          n(i, c + 2 * step), hy_);
  }

  S energy(int i, int j) const {
    using std::sqrt;
    const S nc = n(i, j), Tc = T(i, j);
    auto advect_x = [&](int f) { return wall_face_x(f) ? S(0.0) : U(f, j) * (T(f, j) - T(f - 1, j)) / hx_; };
    auto advect_y = [&](int f) { return wall_face_y(f) ? S(0.0) : V(i, f) * (T(i, f) - T(i, f - 1)) / hy_; };
    const S advection = 0.5 * (advect_x(i) + advect_x(i + 1) + advect_y(j) + advect_y(j + 1));
    const S divergence = (U(i + 1, j) - U(i, j)) / hx_ + (V(i, j + 1) - V(i, j)) / hy_;
    const S txx = tau_xx(i, j), a = tau_xy(i, j), b = tau_xy(i + 1, j), c = tau_xy(i, j + 1), d = tau_xy(i + 1, j + 1);
    const S heating = (txx * txx + 0.25 * (a * a + b * b + c * c + d * d)) / eta(i, j);  // tau : grad u
    const S heat = (heat_flux_x(i + 1, j) - heat_flux_x(i, j)) / hx_ + (heat_flux_y(i, j + 1) - heat_flux_y(i, j)) / hy_;
    const S cooling = p_.k.zeta * nc * nc * Tc * sqrt(Tc);
    return -nc * advection - nc * Tc * divergence + heating - heat - cooling + p_.cooling_frame * nc * Tc;
  }

  const FlowProblem& p_;
  const FlowGrid& g_;
  Read read_;
  double hx_, hy_;
  bool px_, py_, no_slip_x_, no_slip_y_;
};

template <class S, class Read>
Equations<S, Read> equations(const FlowProblem& p, const FlowGrid& g, Read read) {
  return Equations<S, Read>(p, g, read);
}

void check_grid(const FlowGrid& g) {
  if (g.nx < 4 || g.ny < 4)
    throw InputError(fmt::format("continuum.grid = [{}, {}]: the stability grid needs at least 4 cells a side", g.nx, g.ny));
}

/// The columns of each owned row and dF/dq there: a recording pass finds which unknowns a
/// row reads, then one derivative pass per unknown.
struct RowJacobian {
  std::vector<PetscInt> columns;
  std::vector<double> values;
};

RowJacobian jacobian_row(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q, std::size_t r) {
  RowJacobian row;
  std::vector<std::size_t> seen;
  auto record = [&](std::size_t index) {
    seen.push_back(index);
    return q[index];
  };
  equations<double>(p, g, record).row(r);
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (std::size_t column : seen) {
    auto seeded = [&](std::size_t index) { return Dual(q[index], index == column ? 1.0 : 0.0); };
    row.columns.push_back(static_cast<PetscInt>(column));
    row.values.push_back(equations<Dual>(p, g, seeded).row(r).d);
  }
  return row;
}

/// This rank's rows [start, end) of a PETSc matrix of `size` rows (PETSc's default split).
std::pair<PetscInt, PetscInt> owned_rows(PetscInt size) {
  PetscInt local = PETSC_DECIDE, global = size;
  check(PetscSplitOwnership(PETSC_COMM_WORLD, &local, &global), "PetscSplitOwnership");
  PetscInt end = 0;
  MPI_Scan(&local, &end, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  return {end - local, end};
}

/// A = scale dF/dq at q, assembled on this rank's rows with exact preallocation.
Mat assemble_jacobian(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q, double scale) {
  const auto size = static_cast<PetscInt>(g.size());
  const auto [start, end] = owned_rows(size);
  std::vector<RowJacobian> rows;
  std::vector<PetscInt> diagonal_count, off_count;
  for (PetscInt r = start; r < end; ++r) {
    rows.push_back(jacobian_row(p, g, q, static_cast<std::size_t>(r)));
    PetscInt inside = 0;
    for (PetscInt c : rows.back().columns) inside += (c >= start && c < end);
    diagonal_count.push_back(inside);
    off_count.push_back(static_cast<PetscInt>(rows.back().columns.size()) - inside);
  }
  Mat A = nullptr;
  check(MatCreate(PETSC_COMM_WORLD, &A), "MatCreate");
  check(MatSetSizes(A, end - start, end - start, size, size), "MatSetSizes");
  check(MatSetType(A, MATAIJ), "MatSetType");
  check(MatXAIJSetPreallocation(A, 1, diagonal_count.data(), off_count.data(), nullptr, nullptr), "preallocation");
  for (PetscInt r = start; r < end; ++r) {
    auto& row = rows[static_cast<std::size_t>(r - start)];
    for (double& v : row.values) v *= scale;
    check(MatSetValues(A, 1, &r, static_cast<PetscInt>(row.columns.size()), row.columns.data(), row.values.data(),
                       INSERT_VALUES), "MatSetValues");
  }
  check(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  return A;
}

Mat assemble_diagonal(const std::vector<double>& diagonal) {
  const auto size = static_cast<PetscInt>(diagonal.size());
  const auto [start, end] = owned_rows(size);
  Mat B = nullptr;
  check(MatCreate(PETSC_COMM_WORLD, &B), "MatCreate");
  check(MatSetSizes(B, end - start, end - start, size, size), "MatSetSizes");
  check(MatSetType(B, MATAIJ), "MatSetType");
  check(MatSeqAIJSetPreallocation(B, 1, nullptr), "MatSeqAIJSetPreallocation");
  check(MatMPIAIJSetPreallocation(B, 1, nullptr, 0, nullptr), "MatMPIAIJSetPreallocation");
  for (PetscInt r = start; r < end; ++r)
    check(MatSetValue(B, r, r, diagonal[static_cast<std::size_t>(r)], INSERT_VALUES), "MatSetValue");
  check(MatAssemblyBegin(B, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(B, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  return B;
}

std::vector<double> gather(Vec v) {
  Vec all = nullptr;
  VecScatter scatter = nullptr;
  check(VecScatterCreateToAll(v, &scatter, &all), "VecScatterCreateToAll");
  check(VecScatterBegin(scatter, v, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
  check(VecScatterEnd(scatter, v, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
  PetscInt n = 0;
  const PetscScalar* x = nullptr;
  check(VecGetSize(all, &n), "VecGetSize");
  check(VecGetArrayRead(all, &x), "VecGetArrayRead");
  std::vector<double> out(x, x + n);
  check(VecRestoreArrayRead(all, &x), "VecRestoreArrayRead");
  VecScatterDestroy(&scatter);
  VecDestroy(&all);
  return out;
}

/// The mirror image of a mode under x -> Lx - x (axis 0) or y -> Ly - y (axis 1): scalars
/// move, the normal velocity also changes sign.
std::vector<double> reflect(const FlowGrid& g, const std::vector<double>& q, int axis) {
  std::vector<double> r(q.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int mi = axis == 0 ? g.nx - 1 - i : i, mj = axis == 1 ? g.ny - 1 - j : j;
      for (int field : {0, 3}) r[g.index(field, i, j)] = q[g.index(field, mi, mj)];
      // Faces: face i mirrors onto face nx - i (the wall face maps to the other wall, u_n = 0).
      const int fi = axis == 0 ? (g.nx - i) % g.nx : i, fj = axis == 1 ? (g.ny - j) % g.ny : j;
      r[g.index(1, i, j)] = (axis == 0 ? -1.0 : 1.0) * q[g.index(1, fi, mj)];
      r[g.index(2, i, j)] = (axis == 1 ? -1.0 : 1.0) * q[g.index(2, mi, fj)];
    }
  return r;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

std::string sector(const FlowGrid& g, const std::vector<double>& xr, const std::vector<double>& xi) {
  const double norm = dot(xr, xr) + dot(xi, xi);
  std::string name;
  for (int axis : {0, 1}) {
    const double parity = (dot(xr, reflect(g, xr, axis)) + dot(xi, reflect(g, xi, axis))) / norm;
    if (std::abs(std::abs(parity) - 1.0) > 1e-3) return "mixed";
    name += fmt::format("{}{}-{}", axis == 0 ? "" : " ", parity > 0 ? "even" : "odd", axis == 0 ? "x" : "y");
  }
  return name;
}

/// n', u'_x, u'_y, T' at cell centres (face velocities averaged).
std::array<std::vector<double>, 4> centred_fields(const FlowGrid& g, const std::vector<double>& q) {
  std::array<std::vector<double>, 4> f;
  for (auto& v : f) v.assign(static_cast<std::size_t>(g.nx) * g.ny, 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * g.nx + i;
      f[0][c] = q[g.index(0, i, j)];
      f[3][c] = q[g.index(3, i, j)];
      const double right = i + 1 < g.nx ? q[g.index(1, i + 1, j)] : q[g.index(1, 0, j)];
      const double top = j + 1 < g.ny ? q[g.index(2, i, j + 1)] : q[g.index(2, i, 0)];
      f[1][c] = 0.5 * (q[g.index(1, i, j)] + right);  // a wall face holds 0
      f[2][c] = 0.5 * (q[g.index(2, i, j)] + top);
    }
  return f;
}

/// |sum of a field| / (sqrt(cells) ||x||): 1 for a pure uniform change of that field. For
/// the density, round-off for every mode with s != 0 (the mass rows are in flux form, so
/// s sum n' = 0); for a velocity in a fully periodic box, likewise apart from the frame modes.
double field_content(const FlowGrid& g, const std::vector<double>& q, int field) {
  double sum = 0;
  for (std::size_t c = static_cast<std::size_t>(field); c < q.size(); c += 4) sum += q[c];
  const double norm = std::sqrt(dot(q, q) * static_cast<double>(g.nx) * g.ny);
  return norm > 0 ? std::abs(sum) / norm : 0.0;
}

}  // namespace

FlowProblem FlowProblem::from_case(const Case& c) {
  FlowProblem p;
  p.Lx = p.Ly = c.derived.L_over_lambda;
  p.walls = {c.walls.x, c.walls.y};
  p.wall_temperature = {c.physics.T_wall, c.physics.T_wall, c.physics.T_bottom, c.physics.T_top};
  p.alpha_w = c.physics.alpha_w;
  p.k = transport_coefficients(c.physics.alpha);
  if (const auto why = p.k.singularity(); !why.empty() && why.find("kappa* - mu*") == std::string::npos)
    throw RuntimeFailure(fmt::format("no Navier-Stokes transport at alpha = {}: {}", c.physics.alpha, why));
  p.rate_unit = 1.0 / c.derived.lambda_sigma;
  if (!p.driven()) {
    for (WallKind w : p.walls)
      if (w == WallKind::inelastic && c.physics.alpha_w < 1.0)
        throw InputError(fmt::format("{}: physics.alpha_w = {} with walls.x = \"{}\", walls.y = \"{}\": without thermal "
                                     "walls the box has no steady or homogeneous state to perturb; accepted: a pair "
                                     "of thermal walls, or walls that lose no energy", c.source, c.physics.alpha_w,
                                     to_string(c.walls.x), to_string(c.walls.y)));
    p.cooling_frame = p.k.zeta;
  }
  return p;
}

std::vector<double> flow_residual(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_grid(g);
  std::vector<double> F(g.size());
  auto read = [&](std::size_t index) { return q[index]; };
  const auto eq = equations<double>(p, g, read);
  for (std::size_t r = 0; r < F.size(); ++r) F[r] = eq.row(r);
  return F;
}

std::vector<double> flow_mass(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  std::vector<double> b(g.size());
  const bool px = p.walls[0] == WallKind::periodic, py = p.walls[1] == WallKind::periodic;
  auto n = [&](int i, int j) { return q[g.index(0, (i + g.nx) % g.nx, (j + g.ny) % g.ny)]; };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      b[g.index(0, i, j)] = 1.0;
      b[g.index(1, i, j)] = (i == 0 && !px) ? 0.0 : 0.5 * (n(i - 1, j) + n(i, j));
      b[g.index(2, i, j)] = (j == 0 && !py) ? 0.0 : 0.5 * (n(i, j - 1) + n(i, j));
      b[g.index(3, i, j)] = n(i, j);
    }
  return b;
}

std::vector<double> flow_base_state(const FlowProblem& p, const Case& c, const FlowGrid& g) {
  check_grid(g);
  std::vector<double> q(g.size(), 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) q[g.index(0, i, j)] = q[g.index(3, i, j)] = 1.0;
  if (!p.driven()) return q;
  const auto base = solve_base_state(BaseStateProblem::from_case(c), g.nx, g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double T = base.T[static_cast<std::size_t>(j) * g.nx + i];
      q[g.index(0, i, j)] = base.P / T;
      q[g.index(3, i, j)] = T;
    }
  return q;
}

double flow_jacobian_error(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_grid(g);
  double difference = 0, norm = 0;
  std::vector<double> plus = q, minus = q;
  std::vector<std::vector<double>> analytic(g.size(), std::vector<double>(g.size(), 0.0));
  for (std::size_t r = 0; r < g.size(); ++r) {
    const auto row = jacobian_row(p, g, q, r);
    for (std::size_t k = 0; k < row.columns.size(); ++k) analytic[r][static_cast<std::size_t>(row.columns[k])] = row.values[k];
  }
  for (std::size_t c = 0; c < g.size(); ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(q[c]));
    plus[c] = q[c] + h, minus[c] = q[c] - h;
    const auto Fp = flow_residual(p, g, plus), Fm = flow_residual(p, g, minus);
    plus[c] = minus[c] = q[c];
    for (std::size_t r = 0; r < g.size(); ++r) {
      const double fd = (Fp[r] - Fm[r]) / (2 * h);
      difference += (fd - analytic[r][c]) * (fd - analytic[r][c]);
      norm += analytic[r][c] * analytic[r][c];
    }
  }
  return std::sqrt(difference / norm);
}

Spectrum solve_stability(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& base, int nev) {
  check_grid(g);
  const auto start_time = std::chrono::steady_clock::now();
  // A in 1/tau, so that eigenvalues and the -stab_eps_target option are growth rates in 1/tau.
  Mat A = assemble_jacobian(p, g, base, p.rate_unit);
  Mat B = assemble_diagonal(flow_mass(p, g, base));

  EPS eps = nullptr;
  check(EPSCreate(PETSC_COMM_WORLD, &eps), "EPSCreate");
  check(EPSSetOptionsPrefix(eps, "stab_"), "EPSSetOptionsPrefix");
  check(EPSSetOperators(eps, A, B), "EPSSetOperators");
  check(EPSSetProblemType(eps, EPS_GNHEP), "EPSSetProblemType");
  check(EPSSetType(eps, EPSKRYLOVSCHUR), "EPSSetType");
  // A wide Krylov space: where the band of density modes near s = -p / eta clusters, the
  // default (2 nev) restarts for tens of seconds (48^2 small box: 24 s; with 64: 7 s).
  check(EPSSetDimensions(eps, nev, std::max(64, 2 * nev + 16), PETSC_DEFAULT), "EPSSetDimensions");
  check(EPSSetTolerances(eps, 1e-10, 500), "EPSSetTolerances");
  // A small positive target: A itself is singular (the particle-number mode at s = 0).
  const double slowest = p.k.eta * std::pow(std::numbers::pi / std::max(p.Lx, p.Ly), 2);
  check(EPSSetTarget(eps, 1e-2 * slowest * p.rate_unit), "EPSSetTarget");
  check(EPSSetWhichEigenpairs(eps, EPS_TARGET_MAGNITUDE), "EPSSetWhichEigenpairs");
  {
    ST st = nullptr;
    KSP ksp = nullptr;
    PC pc = nullptr;
    check(EPSGetST(eps, &st), "EPSGetST");
    check(STSetType(st, STSINVERT), "STSetType");
    check(STGetKSP(st, &ksp), "STGetKSP");
    check(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, PCLU), "PCSetType");
    // MUMPS: 2.4x faster than PETSc's own LU at 128^2 on one core, and parallel.
    check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
  }
  check_petsc(EPSSetFromOptions(eps), "EPSSetFromOptions", true);
  check(EPSSolve(eps), "EPSSolve");

  Spectrum spectrum;
  spectrum.unknowns = g.size();
  PetscInt converged = 0, iterations = 0;
  check(EPSGetConverged(eps, &converged), "EPSGetConverged");
  check(EPSGetIterationNumber(eps, &iterations), "EPSGetIterationNumber");
  spectrum.iterations = static_cast<int>(iterations);
  const bool periodic_box = p.walls[0] == WallKind::periodic && p.walls[1] == WallKind::periodic;
  Vec xr = nullptr, xi = nullptr;
  check(MatCreateVecs(A, &xr, nullptr), "MatCreateVecs");
  check(VecDuplicate(xr, &xi), "VecDuplicate");
  for (PetscInt k = 0; k < converged; ++k) {
    PetscScalar kr = 0, ki = 0;
    PetscReal error = 0;
    check(EPSGetEigenpair(eps, k, &kr, &ki, xr, xi), "EPSGetEigenpair");
    check(EPSComputeError(eps, k, EPS_ERROR_RELATIVE, &error), "EPSComputeError");
    const auto real = gather(xr);
    const auto imag = ki != 0.0 ? gather(xi) : std::vector<double>(real.size(), 0.0);
    Mode mode;
    mode.re = kr, mode.im = ki, mode.residual = error;
    mode.sector = sector(g, real, imag);
    if (std::max(field_content(g, real, 0), field_content(g, imag, 0)) > 1e-6) mode.conserved = "particle number";
    else if (periodic_box && std::max({field_content(g, real, 1), field_content(g, imag, 1), field_content(g, real, 2),
                                       field_content(g, imag, 2)}) > 1e-6)
      mode.conserved = "momentum";
    mode.real = centred_fields(g, real);
    mode.imag = centred_fields(g, imag);
    spectrum.modes.push_back(std::move(mode));
  }
  std::stable_sort(spectrum.modes.begin(), spectrum.modes.end(), [](const Mode& a, const Mode& b) { return a.re > b.re; });
  for (std::size_t k = 0; k < spectrum.modes.size(); ++k)
    if (spectrum.modes[k].conserved.empty()) {
      spectrum.leading = static_cast<int>(k);
      break;
    }
  VecDestroy(&xr), VecDestroy(&xi);
  EPSDestroy(&eps);
  MatDestroy(&A), MatDestroy(&B);
  spectrum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return spectrum;
}

}  // namespace zerog::continuum

namespace zerog::continuum {

nlohmann::json spectrum_json(const Spectrum& s) {
  auto list = nlohmann::json::array();
  for (const auto& m : s.modes)
    list.push_back({{"re", m.re}, {"im", m.im}, {"sector", m.sector}, {"residual", m.residual},
                    {"conserved", m.conserved.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.conserved)}});
  nlohmann::json out{{"eigenvalues", list}, {"leading", nullptr}};
  if (s.leading >= 0) out["leading"] = list[static_cast<std::size_t>(s.leading)];
  return out;
}

FieldSet spectrum_fields(const Spectrum& s, const Case& c, const FlowGrid& g, const std::vector<double>& base, int count) {
  FieldSet set{{g.nx, g.ny, c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma}, {}, c.parameters, {}};
  std::vector<double> n(static_cast<std::size_t>(g.nx) * g.ny), T(n.size());
  for (std::size_t cell = 0; cell < n.size(); ++cell)
    n[cell] = base[4 * cell] * c.derived.number_density, T[cell] = base[4 * cell + 3];
  set.fields.push_back({"n", "sigma^-2", n, {}});
  set.fields.push_back({"T", "T0", T, {}});
  static const char* const names[4] = {"n", "ux", "uy", "T"};
  int written = 0;
  for (const auto& m : s.modes) {
    if (!m.conserved.empty() || m.im < 0 || written == count) continue;  // a conjugate adds nothing
    double flow = 0, heat = 0;
    for (int part = 0; part < 2; ++part) {
      const auto& f = part == 0 ? m.real : m.imag;
      for (std::size_t cell = 0; cell < n.size(); ++cell)
        flow = std::max(flow, std::hypot(f[1][cell], f[2][cell])), heat = std::max(heat, std::abs(f[3][cell]));
    }
    const double scale = flow > 1e-12 * heat ? 1.0 / flow : 1.0 / heat;
    for (int part = 0; part < (m.im != 0.0 ? 2 : 1); ++part)
      for (int field = 0; field < 4; ++field) {
        std::vector<double> v = (part == 0 ? m.real : m.imag)[field];
        for (double& x : v) x *= scale;
        set.fields.push_back({fmt::format("mode{}_{}_{}", written, names[field], part == 0 ? "re" : "im"),
                              field == 0 ? "n_bar" : field == 3 ? "T0" : "sqrt(T0/m)", std::move(v), {}});
      }
    set.parameters[fmt::format("mode{}", written)] = {{"re", m.re}, {"im", m.im}, {"sector", m.sector}};
    ++written;
  }
  // The spectrum: sector 0..3 = (even|odd)-x + 2 (even|odd)-y, -1 mixed; conserved 0 none,
  // 1 particle number, 2 momentum.
  std::vector<double> re, im, residual, sector, conserved;
  for (const auto& m : s.modes) {
    re.push_back(m.re), im.push_back(m.im), residual.push_back(m.residual);
    const bool odd_x = m.sector.find("odd-x") != std::string::npos, odd_y = m.sector.find("odd-y") != std::string::npos;
    sector.push_back(m.sector == "mixed" ? -1.0 : odd_x + 2.0 * odd_y);
    conserved.push_back(m.conserved.empty() ? 0.0 : m.conserved == "particle number" ? 1.0 : 2.0);
  }
  set.series = {{"eigenvalue_re", re}, {"eigenvalue_im", im}, {"residual", residual}, {"sector", sector},
                {"conserved", conserved}};
  return set;
}

}  // namespace zerog::continuum
