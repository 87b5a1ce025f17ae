# Finds every dependency once and checks that the stack is the one zerog is written for.
find_package(PkgConfig REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(Threads REQUIRED)

# MPI first: the parallel HDF5 headers include mpi.h and SUNDIALS' config needs MPI::MPI_C.
find_package(MPI REQUIRED COMPONENTS C CXX)

# HDF5: the OpenMPI build that PETSc links. A serial libhdf5 beside it ends with two HDF5
# libraries in one process, so refuse it.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR
    "zerog: FindHDF5 picked a serial HDF5 (${HDF5_C_LIBRARIES}). Install libhdf5-openmpi-dev "
    "and remove libhdf5-dev (scripts/install-deps.sh installs the right one).")
endif()
set(_zerog_hdf5_dirs ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
list(FILTER _zerog_hdf5_dirs INCLUDE REGEX "openmpi")
if(NOT _zerog_hdf5_dirs)
  message(FATAL_ERROR "zerog: HDF5 include directories (${HDF5_C_INCLUDE_DIRS}) are not the OpenMPI build")
endif()
add_library(zerog_hdf5 INTERFACE)
target_include_directories(zerog_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(zerog_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_compile_definitions(zerog_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})

if(ZEROG_WITH_CONTINUUM)
  pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
  pkg_check_modules(SLEPC REQUIRED IMPORTED_TARGET SLEPc>=3.18)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(SUNDIALS 6 REQUIRED COMPONENTS kinsol cvode nvecserial sunlinsoldense sunmatrixdense)
  # update-alternatives can silently repoint /usr/lib/petsc at a complex or 64-bit-index
  # build; the solvers are written for real doubles and 32-bit PetscInt.
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_INCLUDES ${PETSC_INCLUDE_DIRS} ${MPI_CXX_INCLUDE_DIRS})
  check_cxx_source_compiles([=[
    #include <petscsys.h>
    #if !defined(PETSC_USE_REAL_DOUBLE) || defined(PETSC_USE_COMPLEX) || defined(PETSC_USE_64BIT_INDICES)
    #error wrong PETSc flavour
    #endif
    int main() { return 0; }
  ]=] ZEROG_PETSC_IS_REAL_DOUBLE_32BIT)
  unset(CMAKE_REQUIRED_INCLUDES)
  if(NOT ZEROG_PETSC_IS_REAL_DOUBLE_32BIT)
    message(FATAL_ERROR
      "zerog: PETSc at ${PETSC_INCLUDE_DIRS} is not a real, double-precision, 32-bit-index build. "
      "Point update-alternatives (petsc) back at the real build (petsc-dev).")
  endif()
endif()
