#include "zerog/continuum/petsc_environment.hpp"

#include <fmt/format.h>
#include <petscversion.h>
#include <slepcsys.h>
#include <slepcversion.h>
#include <sundials/sundials_config.h>

#include "zerog/core/errors.hpp"

namespace zerog::continuum {

PetscEnvironment::PetscEnvironment(const std::vector<std::string>& options) {
  std::vector<std::string> storage{"zerog"};
  storage.insert(storage.end(), options.begin(), options.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(storage.size());
  char** args = argv.data();
  if (SlepcInitialize(&argc, &args, nullptr, nullptr) != 0)
    throw RuntimeFailure("cannot initialise PETSc/SLEPc");
}

PetscEnvironment::~PetscEnvironment() { SlepcFinalize(); }

std::string library_versions() {
  return fmt::format("PETSc {}.{}.{}, SLEPc {}.{}.{}, SUNDIALS {}", PETSC_VERSION_MAJOR,
                     PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR, SLEPC_VERSION_MAJOR,
                     SLEPC_VERSION_MINOR, SLEPC_VERSION_SUBMINOR, SUNDIALS_VERSION);
}

}  // namespace zerog::continuum
