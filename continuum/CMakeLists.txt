# Granular Navier-Stokes with PETSc, SLEPc and SUNDIALS.
add_library(zerog_continuum src/petsc_environment.cpp src/base_state.cpp src/flow.cpp src/flow_problem.cpp src/flow_operator.cpp src/flow_start.cpp src/flow_outputs.cpp src/stability.cpp src/threshold.cpp
            src/kinetic/boltzmann_operator.cpp src/kinetic/slab.cpp)
target_include_directories(zerog_continuum PUBLIC include)
target_link_libraries(zerog_continuum PUBLIC zerog_core Eigen3::Eigen PkgConfig::SLEPC PkgConfig::PETSC MPI::MPI_CXX
                                             zerog_hdf5 SUNDIALS::kinsol SUNDIALS::nvecserial
                                             SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
                                      PRIVATE fmt::fmt)
