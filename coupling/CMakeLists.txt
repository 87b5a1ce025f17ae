# Particle and continuum side by side.
add_library(zerog_coupling src/compare.cpp src/knudsen_layer.cpp src/onset.cpp src/point_folders.cpp src/sweep.cpp
                           src/sweep_side_by_side.cpp)
target_include_directories(zerog_coupling PUBLIC include)
target_link_libraries(zerog_coupling PUBLIC zerog_core zerog_particles PRIVATE fmt::fmt tomlplusplus::tomlplusplus)
if(ZEROG_WITH_CONTINUUM)
  # The sweep against Navier-Stokes (base states and thresholds at the sweep's parameters),
  # and a continuum model over a sweep's grid along its branches.
  target_sources(zerog_coupling PRIVATE src/sweep_comparison.cpp src/continuum_sweep.cpp)
  target_link_libraries(zerog_coupling PUBLIC zerog_continuum)
endif()
