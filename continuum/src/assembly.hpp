#pragma once
// The PETSc side of the flow's Jacobian (FlowOperator, flow_operator.hpp): each rank's rows,
// the columns a row reads, an exactly preallocated matrix, and LU by MUMPS.
#include <utility>
#include <vector>

#include <petscksp.h>
#include <petscmat.h>

namespace zerog::continuum {

/// This rank's rows [start, end) of a PETSc matrix of `size` rows (PETSc's default split).
std::pair<PetscInt, PetscInt> owned_rows(PetscInt size);

/// The columns each row of F in [start, end) reads (they do not depend on the state).
struct Sparsity {
  PetscInt start = 0, end = 0;
  std::vector<std::vector<PetscInt>> columns;  ///< per row, sorted
};

/// A matrix with this rank's rows of `sparsity`, preallocated exactly.
Mat preallocated_matrix(const Sparsity& sparsity, PetscInt size);

/// A KSP that solves with an LU factorisation by MUMPS (serial and across ranks).
void use_mumps_lu(KSP ksp);

}  // namespace zerog::continuum
