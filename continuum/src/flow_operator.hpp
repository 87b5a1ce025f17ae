#pragma once
// The one evaluation of a flow problem on its grid (flow_problem.hpp), over the model's table
// of unknowns: the rows of F, the columns each row reads, the exact Jacobian (a derivative
// pass per column with Dual<double> on the same row code), the mass matrix B, the mirror
// images of a state, and PETSc vectors gathered as unknowns. The steady solver (flow.cpp),
// the stability (stability.cpp) and the public functions of flow_problem.hpp all evaluate
// through it.
#include <span>
#include <vector>

#include <petscmat.h>
#include <petscvec.h>

#include "assembly.hpp"
#include "zerog/continuum/flow_problem.hpp"

namespace zerog::continuum {

class FlowOperator {
 public:
  /// Which equations the rows hold: those of B dq/dt = F, or the steady ones with the first
  /// mass row replaced by the particle number, mean(n) - mean_density (the mass rows sum to
  /// zero, so one of them is redundant).
  enum class Rows { dynamic, steady };
  /// Which rows this rank evaluates: its share of PETSC_COMM_WORLD's split (the PETSc
  /// matrices and vectors), or every row (serial results on each rank).
  enum class Share { owned, all };

  /// Throws InputError for a grid the discretisation does not cover (check_flow_grid).
  FlowOperator(const FlowProblem& p, const FlowGrid& g, Rows rows = Rows::dynamic, Share share = Share::owned);
  FlowOperator(const FlowOperator&) = delete;
  FlowOperator& operator=(const FlowOperator&) = delete;
  ~FlowOperator();

  /// The problem the rows evaluate (a continuation changes its parameters between solves).
  FlowProblem& problem() { return p_; }
  const FlowGrid& grid() const { return g_; }
  /// This rank's rows [start, end).
  PetscInt start() const { return start_; }
  PetscInt end() const { return end_; }

  /// Rows [start, end) of F at q into out[r - start].
  void residual(const std::vector<double>& q, std::span<double> out) const;
  /// The columns of this rank's rows, recorded at q on the first call (they do not depend on
  /// the state) and kept.
  const Sparsity& sparsity(const std::vector<double>& q);
  /// The nonzero entries of dF/dq at q on this rank's rows (records the sparsity at q if not yet).
  std::vector<JacobianEntry> jacobian_entries(const std::vector<double>& q);
  /// A matrix with this rank's rows, preallocated exactly for the sparsity (Share::owned).
  Mat matrix() const;
  /// J = scale dF/dq at q on this rank's rows (a matrix of `matrix()`), assembled.
  PetscErrorCode assemble(Mat J, const std::vector<double>& q, double scale = 1.0) const;
  /// A new matrix scale dF/dq at q (records the sparsity at q if not yet).
  Mat jacobian(const std::vector<double>& q, double scale = 1.0);
  /// The diagonal of B at q on every row (1 for n, n for u and T, 0 on the wall-face
  /// conditions: the table's MassEntry), and B as a PETSc matrix on this rank's rows
  /// (Share::owned).
  std::vector<double> mass(const std::vector<double>& q) const;
  Mat mass_matrix(const std::vector<double>& q) const;
  /// Relative Frobenius distance between the exact dF/dq at q and central differences of F,
  /// column by column (Share::all; for the tests).
  double jacobian_error(const std::vector<double>& q);

  /// Whether q is inside the equations' domain: n > 0 and T > 0 everywhere.
  bool in_domain(const std::vector<double>& q) const;
  /// The mirror image of q under x -> Lx - x (axis 0) or y -> Ly - y (axis 1): every unknown
  /// moves with its position (centres, faces, corners) and takes its mirror sign.
  std::vector<double> reflect(const std::vector<double>& q, int axis) const;
  /// A PETSc vector of this layout gathered on every rank as unknowns (collective).
  std::vector<double> gather(Vec v) const;

 private:
  /// visit(r, columns, values) for each row r in [from, to) with dF_r/dq at q on its columns.
  template <class Visit>
  void each_jacobian_row(const std::vector<double>& q, PetscInt from, PetscInt to, Visit&& visit) const;

  FlowProblem p_;
  FlowGrid g_;
  Rows rows_;
  Share share_;
  PetscInt start_ = 0, end_ = 0;
  int density_, temperature_;  ///< the fields n and T
  bool recorded_ = false;
  Sparsity sparsity_;
  mutable Vec all_ = nullptr;
  mutable VecScatter scatter_ = nullptr;
};

}  // namespace zerog::continuum
