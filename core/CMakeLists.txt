configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
add_library(zerog_core
  src/case.cpp
  src/coefficients.cpp
  src/field_file.cpp
  src/flow_diagnostics.cpp
  src/output.cpp
  src/run_identity.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(zerog_core PUBLIC include)
target_link_libraries(zerog_core
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE tomlplusplus::tomlplusplus zerog_hdf5)
