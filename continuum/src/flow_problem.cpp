#include "zerog/continuum/flow_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "assembly.hpp"
#include "models.hpp"
#include "zerog/continuum/base_state.hpp"
#include "zerog/continuum/petsc_environment.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

}  // namespace

void check_flow_grid(const FlowProblem& p, const FlowGrid& g) {
  check_continuum_grid(p.model == FlowModel::r13, p.walls, g.nx, g.ny);
}

int FlowGrid::field(std::string_view name) const {
  const int f = find_field(unknowns, name);
  if (f < 0) throw std::logic_error(fmt::format("FlowGrid: no unknown \"{}\" on this grid", name));
  return f;
}

FlowGrid FlowProblem::grid(const std::array<int, 2>& cells) const {
  return {cells[0], cells[1], model_unknowns(model)};
}

FlowProblem FlowProblem::from_case(const Case& c) {
  check_case_for(c, CaseUse::flow_problem);  // the rules zerog check applies too (core/src/case.cpp)
  FlowProblem p;
  p.Lx = p.Ly = c.derived.L_over_lambda;
  p.walls = {c.walls.x, c.walls.y};
  p.wall_temperature = {c.physics.T_wall, c.physics.T_wall, c.physics.T_bottom, c.physics.T_top};
  p.alpha_w = c.physics.alpha_w;
  p.k = transport_coefficients(c.physics.alpha);
  if (const auto why = p.k.singularity(); !why.empty() && why.find("kappa* - mu*") == std::string::npos)
    throw RuntimeFailure(fmt::format("no Navier-Stokes transport at alpha = {}: {}", c.physics.alpha, why));
  p.rate_unit = 1.0 / c.derived.lambda_sigma;
  p.wall_model = c.continuum.walls;
  p.model = c.continuum.model == "grad13" ? FlowModel::grad13
            : c.continuum.model == "r13"  ? FlowModel::r13
                                          : FlowModel::navier_stokes;
  // The regularisation smooths the moments itself: the grid-scale damping is Grad13's alone.
  if (p.model == FlowModel::r13) p.moment_damping = 0;
  // g in sigma / tau^2 = g T0 / (m sigma) = g lambda_sigma T0 / (m lambda).
  p.gravity = c.physics.gravity * c.derived.lambda_sigma;
  if (!p.driven()) p.cooling_frame = p.k.zeta;
  return p;
}

std::vector<double> flow_residual(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_flow_grid(p, g);
  std::vector<double> F(g.size());
  auto read = [&](std::size_t index) { return q[index]; };
  with_model<double>(p, g, read, [&](const auto& eq) {
    for (std::size_t r = 0; r < F.size(); ++r) F[r] = eq.row(r);
  });
  return F;
}

std::vector<double> flow_mass(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  std::vector<double> b(g.size());
  const bool px = p.walls[0] == WallKind::periodic, py = p.walls[1] == WallKind::periodic;
  const int density = g.field("n");
  auto n = [&](int i, int j) { return q[g.index(density, (i + g.nx) % g.nx, (j + g.ny) % g.ny)]; };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const bool x_wall = i == 0 && !px, y_wall = j == 0 && !py;
      for (int field = 0; field < g.fields; ++field) {
        const Unknown& u = g.unknowns[field];
        const bool on_x = on_x_line(u.position), on_y = on_y_line(u.position);
        double entry = 1.0;
        if ((on_x && x_wall) || (on_y && y_wall)) entry = 0.0;  // the row holds a wall condition
        else if (u.mass == MassEntry::density)  // n at the unknown's position
          entry = on_x && on_y ? 0.25 * (n(i - 1, j - 1) + n(i, j - 1) + n(i - 1, j) + n(i, j))
                  : on_x       ? 0.5 * (n(i - 1, j) + n(i, j))
                  : on_y       ? 0.5 * (n(i, j - 1) + n(i, j))
                               : n(i, j);
        b[g.index(field, i, j)] = entry;
      }
    }
  return b;
}

std::vector<double> grad13_from_navier_stokes(const FlowProblem& grad13, const FlowGrid& grid,
                                              const std::vector<double>& navier_stokes) {
  FlowProblem ns = grad13;
  ns.model = FlowModel::navier_stokes;
  const FlowGrid ns_grid = grid.with(navier_stokes_unknowns);
  auto read = [&](std::size_t index) { return navier_stokes[index]; };
  const NavierStokes<double, decltype(read)> eq(ns, ns_grid, read);
  const int sigma_xx = grid.field("sigma_xx"), sigma_xy = grid.field("sigma_xy"), q_x = grid.field("q_x"),
            q_y = grid.field("q_y");
  std::vector<double> q(grid.size(), 0.0);
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      for (int field = 0; field < ns_grid.fields; ++field)
        q[grid.index(grid.field(ns_grid.unknowns[field].name), i, j)] = navier_stokes[ns_grid.index(field, i, j)];
      q[grid.index(sigma_xx, i, j)] = eq.stress_xx(i, j);
      q[grid.index(sigma_xy, i, j)] = eq.stress_xy(i, j);
      q[grid.index(q_x, i, j)] = eq.heat_flux_x(i, j);
      q[grid.index(q_y, i, j)] = eq.heat_flux_y(i, j);
    }
  return q;
}

std::vector<double> flow_base_state(const FlowProblem& p, const Case& c, const FlowGrid& g) {
  check_flow_grid(p, g);
  if (p.model != FlowModel::navier_stokes) {
    FlowProblem ns = p;
    ns.model = FlowModel::navier_stokes;
    return grad13_from_navier_stokes(p, g, flow_base_state(ns, c, g.with(navier_stokes_unknowns)));
  }
  const int density = g.field("n"), temperature = g.field("T");
  std::vector<double> q(g.size(), 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) q[g.index(density, i, j)] = q[g.index(temperature, i, j)] = 1.0;
  if (!p.driven()) return q;
  // The hydrostatic state: fixed walls, no gravity (the start of the steady-flow continuation).
  Case hydrostatic = c;
  hydrostatic.continuum.walls = ContinuumWalls::fixed;
  hydrostatic.continuum.model = "navier-stokes";
  hydrostatic.physics.gravity = 0.0;
  const auto base = solve_base_state(BaseStateProblem::from_case(hydrostatic), g.nx, g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double T = base.T[static_cast<std::size_t>(j) * g.nx + i];
      q[g.index(density, i, j)] = base.P / T;
      q[g.index(temperature, i, j)] = T;
    }
  return q;
}

std::pair<PetscInt, PetscInt> owned_rows(PetscInt size) {
  PetscInt local = PETSC_DECIDE, global = size;
  check(PetscSplitOwnership(PETSC_COMM_WORLD, &local, &global), "PetscSplitOwnership");
  PetscInt end = 0;
  MPI_Scan(&local, &end, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  return {end - local, end};
}

Sparsity flow_sparsity(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_flow_grid(p, g);
  Sparsity s;
  std::tie(s.start, s.end) = owned_rows(static_cast<PetscInt>(g.size()));
  std::vector<std::size_t> seen;
  auto record = [&](std::size_t index) {
    seen.push_back(index);
    return q[index];
  };
  with_model<double>(p, g, record, [&](const auto& eq) {
    for (PetscInt r = s.start; r < s.end; ++r) {
      seen.clear();
      eq.row(static_cast<std::size_t>(r));
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      s.columns.emplace_back(seen.begin(), seen.end());
    }
  });
  return s;
}

void jacobian_row(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q, std::size_t r,
                  const std::vector<PetscInt>& columns, std::vector<double>& values) {
  values.resize(columns.size());
  std::size_t seed = 0;
  auto seeded = [&](std::size_t index) { return Dual<double>(q[index], index == seed ? 1.0 : 0.0); };
  with_model<Dual<double>>(p, g, seeded, [&](const auto& eq) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      seed = static_cast<std::size_t>(columns[k]);
      values[k] = eq.row(r).d;
    }
  });
}

Mat preallocated_matrix(const Sparsity& sparsity, PetscInt size) {
  std::vector<PetscInt> diagonal_count, off_count;
  for (const auto& row : sparsity.columns) {
    PetscInt inside = 0;
    for (PetscInt c : row) inside += (c >= sparsity.start && c < sparsity.end);
    diagonal_count.push_back(inside);
    off_count.push_back(static_cast<PetscInt>(row.size()) - inside);
  }
  const PetscInt local = sparsity.end - sparsity.start;
  Mat A = nullptr;
  check(MatCreate(PETSC_COMM_WORLD, &A), "MatCreate");
  check(MatSetSizes(A, local, local, size, size), "MatSetSizes");
  check(MatSetType(A, MATAIJ), "MatSetType");
  check(MatXAIJSetPreallocation(A, 1, diagonal_count.data(), off_count.data(), nullptr, nullptr), "preallocation");
  return A;
}

void use_mumps_lu(KSP ksp) {
  PC pc = nullptr;
  check(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  check(PCSetType(pc, PCLU), "PCSetType");
  // MUMPS: 2.4x faster than PETSc's own LU at 128^2 on one core, and parallel.
  check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
}

Mat assemble_jacobian(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q, double scale) {
  const Sparsity s = flow_sparsity(p, g, q);
  Mat A = preallocated_matrix(s, static_cast<PetscInt>(g.size()));
  std::vector<double> values;
  for (PetscInt r = s.start; r < s.end; ++r) {
    const auto& columns = s.columns[static_cast<std::size_t>(r - s.start)];
    jacobian_row(p, g, q, static_cast<std::size_t>(r), columns, values);
    for (double& v : values) v *= scale;
    check(MatSetValues(A, 1, &r, static_cast<PetscInt>(columns.size()), columns.data(), values.data(), INSERT_VALUES),
          "MatSetValues");
  }
  check(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  return A;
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

std::vector<JacobianEntry> flow_jacobian(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_flow_grid(p, g);
  std::vector<std::size_t> seen;
  auto record = [&](std::size_t index) {
    seen.push_back(index);
    return q[index];
  };
  std::vector<JacobianEntry> entries;
  std::vector<double> values;
  for (std::size_t r = 0; r < g.size(); ++r) {
    seen.clear();
    with_model<double>(p, g, record, [&](const auto& eq) { eq.row(r); });
    std::vector<PetscInt> columns(seen.begin(), seen.end());
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    jacobian_row(p, g, q, r, columns, values);
    for (std::size_t k = 0; k < columns.size(); ++k)
      entries.push_back({r, static_cast<std::size_t>(columns[k]), values[k]});
  }
  return entries;
}

double flow_jacobian_error(const FlowProblem& p, const FlowGrid& g, const std::vector<double>& q) {
  check_flow_grid(p, g);
  double difference = 0, norm = 0;
  std::vector<double> plus = q, minus = q;
  std::vector<std::vector<double>> analytic(g.size(), std::vector<double>(g.size(), 0.0));
  for (const auto& e : flow_jacobian(p, g, q)) analytic[e.row][e.column] = e.value;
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

}  // namespace zerog::continuum
