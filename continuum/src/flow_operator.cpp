#include "flow_operator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models.hpp"
#include "zerog/continuum/petsc_environment.hpp"

namespace zerog::continuum {
namespace {

void check(PetscErrorCode code, const char* what) { check_petsc(code, what); }

}  // namespace

std::pair<PetscInt, PetscInt> owned_rows(PetscInt size) {
  PetscInt local = PETSC_DECIDE, global = size;
  check(PetscSplitOwnership(PETSC_COMM_WORLD, &local, &global), "PetscSplitOwnership");
  PetscInt end = 0;
  MPI_Scan(&local, &end, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  return {end - local, end};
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
  // MUMPS's working space is its analysis's estimate plus ICNTL(14) % (20 by default); the
  // pivoting of the 13-moment Jacobians can need more (FACTOR_OUTMEMORY), and a KSP whose
  // factorisation failed so fails on every later solve. 50 % unless the user set it (35 was
  // enough for the 1D R13 layer at alpha = 0.7 that needed it).
  const char* prefix = nullptr;
  check(KSPGetOptionsPrefix(ksp, &prefix), "KSPGetOptionsPrefix");
  const std::string workspace = std::string("-") + (prefix ? prefix : "") + "mat_mumps_icntl_14";
  PetscBool set = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, nullptr, workspace.c_str(), &set), "PetscOptionsHasName");
  if (!set) check(PetscOptionsSetValue(nullptr, workspace.c_str(), "50"), "PetscOptionsSetValue");
}

FlowOperator::FlowOperator(const FlowProblem& p, const FlowGrid& g, Rows rows, Share share)
    : p_(p), g_(g), rows_(rows), share_(share), density_(g.field("n")), temperature_(g.field("T")) {
  check_flow_grid(p, g);
  if (share == Share::owned) std::tie(start_, end_) = owned_rows(static_cast<PetscInt>(g.size()));
  else end_ = static_cast<PetscInt>(g.size());
}

FlowOperator::~FlowOperator() {
  if (scatter_) VecScatterDestroy(&scatter_);
  if (all_) VecDestroy(&all_);
}

void FlowOperator::residual(const std::vector<double>& q, std::span<double> out) const {
  auto read = [&](std::size_t index) { return q[index]; };
  with_model<double>(p_, g_, read, [&](const auto& eq) {
    for (PetscInt r = start_; r < end_; ++r) {
      double& f = out[static_cast<std::size_t>(r - start_)];
      if (rows_ == Rows::steady && r == 0) {
        double mean = 0;
        for (std::size_t c = 0; c < q.size(); c += g_.fields) mean += q[c + density_];
        f = mean / (static_cast<double>(g_.nx) * g_.ny) - p_.mean_density;
      } else {
        f = eq.row(static_cast<std::size_t>(r));
      }
    }
  });
}

const Sparsity& FlowOperator::sparsity(const std::vector<double>& q) {
  if (recorded_) return sparsity_;
  sparsity_.start = start_, sparsity_.end = end_;
  std::vector<std::size_t> seen;
  auto record = [&](std::size_t index) {
    seen.push_back(index);
    return q[index];
  };
  with_model<double>(p_, g_, record, [&](const auto& eq) {
    for (PetscInt r = start_; r < end_; ++r) {
      seen.clear();
      eq.row(static_cast<std::size_t>(r));
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      sparsity_.columns.emplace_back(seen.begin(), seen.end());
    }
  });
  if (rows_ == Rows::steady && start_ == 0 && end_ > 0) {  // the particle-number row reads every density
    auto& row = sparsity_.columns.front();
    row.clear();
    for (std::size_t c = 0; c < g_.size(); c += g_.fields) row.push_back(static_cast<PetscInt>(c + density_));
  }
  recorded_ = true;
  return sparsity_;
}

template <class Visit>
void FlowOperator::each_jacobian_row(const std::vector<double>& q, PetscInt from, PetscInt to, Visit&& visit) const {
  if (!recorded_) throw std::logic_error("FlowOperator: the Jacobian before its sparsity");
  std::size_t seed = 0;
  auto seeded = [&](std::size_t index) { return Dual<double>(q[index], index == seed ? 1.0 : 0.0); };
  std::vector<double> values;
  with_model<Dual<double>>(p_, g_, seeded, [&](const auto& eq) {
    for (PetscInt r = from; r < to; ++r) {
      const auto& columns = sparsity_.columns[static_cast<std::size_t>(r - start_)];
      if (rows_ == Rows::steady && r == 0) {
        values.assign(columns.size(), 1.0 / (static_cast<double>(g_.nx) * g_.ny));
      } else {
        values.resize(columns.size());
        for (std::size_t k = 0; k < columns.size(); ++k) {
          seed = static_cast<std::size_t>(columns[k]);
          values[k] = eq.row(static_cast<std::size_t>(r)).d;
        }
      }
      if (!visit(r, columns, values)) return;
    }
  });
}

std::vector<JacobianEntry> FlowOperator::jacobian_entries(const std::vector<double>& q) {
  sparsity(q);
  std::vector<JacobianEntry> entries;
  each_jacobian_row(q, start_, end_, [&](PetscInt r, const std::vector<PetscInt>& columns, const std::vector<double>& values) {
    for (std::size_t k = 0; k < columns.size(); ++k)
      entries.push_back({static_cast<std::size_t>(r), static_cast<std::size_t>(columns[k]), values[k]});
    return true;
  });
  return entries;
}

Mat FlowOperator::matrix() const {
  if (!recorded_) throw std::logic_error("FlowOperator: a matrix before its sparsity");
  return preallocated_matrix(sparsity_, static_cast<PetscInt>(g_.size()));
}

PetscErrorCode FlowOperator::assemble(Mat J, const std::vector<double>& q, double scale) const {
  PetscErrorCode code = 0;
  std::vector<double> scaled;
  each_jacobian_row(q, start_, end_, [&](PetscInt r, const std::vector<PetscInt>& columns, const std::vector<double>& values) {
    const double* v = values.data();
    if (scale != 1.0) {
      scaled = values;
      for (double& x : scaled) x *= scale;
      v = scaled.data();
    }
    code = MatSetValues(J, 1, &r, static_cast<PetscInt>(columns.size()), columns.data(), v, INSERT_VALUES);
    return code == 0;
  });
  PetscCall(code);
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  return 0;
}

Mat FlowOperator::jacobian(const std::vector<double>& q, double scale) {
  sparsity(q);
  Mat A = matrix();
  check(assemble(A, q, scale), "assembling the Jacobian");
  return A;
}

std::vector<double> FlowOperator::mass(const std::vector<double>& q) const {
  const FlowGrid& g = g_;
  std::vector<double> b(g.size());
  const bool px = p_.walls[0] == WallKind::periodic, py = p_.walls[1] == WallKind::periodic;
  auto n = [&](int i, int j) { return q[g.index(density_, (i + g.nx) % g.nx, (j + g.ny) % g.ny)]; };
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

Mat FlowOperator::mass_matrix(const std::vector<double>& q) const {
  const std::vector<double> diagonal = mass(q);
  const auto size = static_cast<PetscInt>(diagonal.size());
  Mat B = nullptr;
  check(MatCreate(PETSC_COMM_WORLD, &B), "MatCreate");
  check(MatSetSizes(B, end_ - start_, end_ - start_, size, size), "MatSetSizes");
  check(MatSetType(B, MATAIJ), "MatSetType");
  check(MatSeqAIJSetPreallocation(B, 1, nullptr), "MatSeqAIJSetPreallocation");
  check(MatMPIAIJSetPreallocation(B, 1, nullptr, 0, nullptr), "MatMPIAIJSetPreallocation");
  for (PetscInt r = start_; r < end_; ++r)
    check(MatSetValue(B, r, r, diagonal[static_cast<std::size_t>(r)], INSERT_VALUES), "MatSetValue");
  check(MatAssemblyBegin(B, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(B, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  return B;
}

double FlowOperator::jacobian_error(const std::vector<double>& q) {
  if (share_ != Share::all) throw std::logic_error("FlowOperator::jacobian_error: on every row only (Share::all)");
  const std::size_t size = g_.size();
  double difference = 0, norm = 0;
  std::vector<double> plus = q, minus = q, Fp(size), Fm(size);
  std::vector<std::vector<double>> analytic(size, std::vector<double>(size, 0.0));
  for (const auto& e : jacobian_entries(q)) analytic[e.row][e.column] = e.value;
  for (std::size_t c = 0; c < size; ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(q[c]));
    plus[c] = q[c] + h, minus[c] = q[c] - h;
    residual(plus, Fp), residual(minus, Fm);
    plus[c] = minus[c] = q[c];
    for (std::size_t r = 0; r < size; ++r) {
      const double fd = (Fp[r] - Fm[r]) / (2 * h);
      difference += (fd - analytic[r][c]) * (fd - analytic[r][c]);
      norm += analytic[r][c] * analytic[r][c];
    }
  }
  return std::sqrt(difference / norm);
}

bool FlowOperator::in_domain(const std::vector<double>& q) const {
  for (std::size_t c = 0; c < q.size(); c += g_.fields)
    if (!(q[c + density_] > 0.0 && q[c + temperature_] > 0.0)) return false;
  return true;
}

std::vector<double> FlowOperator::reflect(const std::vector<double>& q, int axis) const {
  const FlowGrid& g = g_;
  std::vector<double> r(q.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int mi = axis == 0 ? g.nx - 1 - i : i, mj = axis == 1 ? g.ny - 1 - j : j;
      // Faces and corners: index i mirrors onto nx - i (a wall maps to the other wall).
      const int fi = axis == 0 ? (g.nx - i) % g.nx : i, fj = axis == 1 ? (g.ny - j) % g.ny : j;
      for (int field = 0; field < g.fields; ++field) {
        const Unknown& u = g.unknowns[field];
        const int from_i = on_x_line(u.position) ? fi : mi, from_j = on_y_line(u.position) ? fj : mj;
        r[g.index(field, i, j)] = u.mirror[axis] * q[g.index(field, from_i, from_j)];
      }
    }
  return r;
}

std::vector<double> FlowOperator::gather(Vec v) const {
  if (!scatter_) check(VecScatterCreateToAll(v, &scatter_, &all_), "VecScatterCreateToAll");
  check(VecScatterBegin(scatter_, v, all_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
  check(VecScatterEnd(scatter_, v, all_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
  PetscInt n = 0;
  const PetscScalar* x = nullptr;
  check(VecGetSize(all_, &n), "VecGetSize");
  check(VecGetArrayRead(all_, &x), "VecGetArrayRead");
  std::vector<double> out(x, x + n);
  check(VecRestoreArrayRead(all_, &x), "VecRestoreArrayRead");
  return out;
}

}  // namespace zerog::continuum
