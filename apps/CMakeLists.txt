add_executable(zerog main.cpp command_check.cpp command_coefficients.cpp command_plot.cpp
                     command_simulate.cpp
                     command_compare.cpp command_onset.cpp command_sweep.cpp)
target_link_libraries(zerog PRIVATE zerog_core zerog_particles zerog_coupling CLI11::CLI11 fmt::fmt MPI::MPI_CXX)
target_compile_definitions(zerog PRIVATE ZEROG_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
if(ZEROG_WITH_CONTINUUM)
  target_sources(zerog PRIVATE command_basestate.cpp command_flow.cpp command_stability.cpp command_threshold.cpp)
  target_link_libraries(zerog PRIVATE zerog_continuum)
  target_compile_definitions(zerog PRIVATE ZEROG_WITH_CONTINUUM=1)
endif()

# cmake --install build --prefix PREFIX: PREFIX/bin/zerog and the figures' script beside it in
# PREFIX/share/zerog, where the installed program looks first (command_plot.cpp).
include(GNUInstallDirs)
install(TARGETS zerog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/zerog_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/zerog)
