#include "zerog/continuum/petsc_environment.hpp"

#include <string>

#include <fmt/format.h>
#include <petscversion.h>
#include <slepcsys.h>
#include <slepcversion.h>
#include <sundials/sundials_config.h>

#include "zerog/core/errors.hpp"

namespace zerog::continuum {
namespace {

std::string& captured() {
  static std::string message;
  return message;
}

PetscErrorCode capture_error(MPI_Comm, int, const char*, const char*, PetscErrorCode code, PetscErrorType type,
                             const char* message, void*) {
  if (type == PETSC_ERROR_INITIAL) captured() = message ? message : "";
  return code;
}

}  // namespace

void check_petsc(int code, const char* what, bool options) {
  if (code == 0) return;
  std::string message = captured();
  if (message.empty()) {
    const char* generic = nullptr;
    PetscErrorMessage(code, &generic, nullptr);
    message = generic ? generic : "unknown error";
  }
  captured().clear();
  if (options) throw InputError(fmt::format("PETSc/SLEPc options after --: {} ({})", message, what));
  throw RuntimeFailure(fmt::format("PETSc: {} failed: {}", what, message));
}

PetscEnvironment::PetscEnvironment(const std::vector<std::string>& options, Ranks ranks) {
  if (ranks == Ranks::each_alone) PETSC_COMM_WORLD = MPI_COMM_SELF;
  std::vector<std::string> storage{"zerog"};
  storage.insert(storage.end(), options.begin(), options.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(storage.size());
  char** args = argv.data();
  if (SlepcInitialize(&argc, &args, nullptr, nullptr) != 0)
    throw RuntimeFailure("cannot initialise PETSc/SLEPc");
  PetscPushErrorHandler(capture_error, nullptr);  // zerog reports errors as one message
}

PetscEnvironment::~PetscEnvironment() { SlepcFinalize(); }

std::string library_versions() {
  return fmt::format("PETSc {}.{}.{}, SLEPc {}.{}.{}, SUNDIALS {}", PETSC_VERSION_MAJOR,
                     PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR, SLEPC_VERSION_MAJOR,
                     SLEPC_VERSION_MINOR, SLEPC_VERSION_SUBMINOR, SUNDIALS_VERSION);
}

}  // namespace zerog::continuum
