add_library(zerog_continuum petsc_environment.cpp)
target_include_directories(zerog_continuum PUBLIC include)
target_link_libraries(zerog_continuum PUBLIC zerog_core PkgConfig::SLEPC PkgConfig::PETSC MPI::MPI_CXX
                                             zerog_hdf5 SUNDIALS::kinsol SUNDIALS::cvode)
