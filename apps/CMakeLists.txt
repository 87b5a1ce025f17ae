add_executable(zerog main.cpp command_check.cpp command_coefficients.cpp command_plot.cpp
                     command_simulate.cpp
                     command_compare.cpp command_onset.cpp command_sweep.cpp)
target_link_libraries(zerog PRIVATE zerog_core zerog_particles zerog_coupling CLI11::CLI11 fmt::fmt MPI::MPI_CXX)
if(ZEROG_WITH_CONTINUUM)
  target_sources(zerog PRIVATE command_basestate.cpp command_flow.cpp command_stability.cpp command_threshold.cpp)
  target_link_libraries(zerog PRIVATE zerog_continuum)
  target_compile_definitions(zerog PRIVATE ZEROG_WITH_CONTINUUM=1)
endif()

# cmake --install build --prefix PREFIX: PREFIX/bin/zerog and the zerog Python package in
# PREFIX/lib/python3.X/dist-packages (on Python's path for the prefix /usr/local, cmake's
# default), where the installed program looks first for its figures (command_plot.cpp).
include(GNUInstallDirs)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(ZEROG_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
target_compile_definitions(zerog PRIVATE ZEROG_PYTHON_INSTALL_DIR="${ZEROG_PYTHON_INSTALL_DIR}"
                                         ZEROG_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/python")
install(TARGETS zerog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/zerog DESTINATION ${ZEROG_PYTHON_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py")
