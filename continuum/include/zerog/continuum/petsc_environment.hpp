#pragma once
// PETSc and SLEPc are initialised once per process, before any solver, and finalised at
// exit; this object does both, and says which library versions the solvers run on.
#include <string>
#include <vector>

namespace zerog::continuum {

class PetscEnvironment {
 public:
  /// The solvers' communicator: every rank together (one solve spread over the ranks), or
  /// each rank alone (independent solves side by side; MPI must be initialised already).
  enum class Ranks { together, each_alone };
  /// `options` are PETSc/SLEPc command-line options (those after `--`).
  explicit PetscEnvironment(const std::vector<std::string>& options = {}, Ranks ranks = Ranks::together);
  PetscEnvironment(const PetscEnvironment&) = delete;
  PetscEnvironment& operator=(const PetscEnvironment&) = delete;
  ~PetscEnvironment();
};

/// Throws for a failed PETSc call (PETSc's own error report is captured, not printed, once
/// a PetscEnvironment exists): InputError when reading the options database failed
/// (the options after `--` are user input), RuntimeFailure otherwise; both carry PETSc's
/// own message.
void check_petsc(int code, const char* what, bool options = false);

/// "PETSc 3.18.5, SLEPc 3.18.2, SUNDIALS 6.4.1": what the continuum solvers are built on.
std::string library_versions();

}  // namespace zerog::continuum
