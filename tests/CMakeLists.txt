find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of core/ (no PETSc), fractions of a second each.
add_executable(test_core test_case.cpp test_coefficients.cpp test_field_file.cpp)
target_link_libraries(test_core PRIVATE zerog_core GTest::gtest_main zerog_hdf5)
gtest_discover_tests(test_core PROPERTIES LABELS unit)

# The zerog program end to end: exit codes and messages for good and bad input.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE ZEROG_EXE="$<TARGET_FILE:zerog>" CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
add_dependencies(test_cli zerog)
gtest_discover_tests(test_cli PROPERTIES LABELS integration)

# The particle engine: invariants, bookkeeping, checkpoints (seconds).
add_executable(test_particles test_particles.cpp)
target_link_libraries(test_particles PRIVATE zerog_particles GTest::gtest_main)
gtest_discover_tests(test_particles PROPERTIES LABELS integration)

# The particle engine against published and analytic references (statistical, seconds).
add_executable(test_particles_physics test_particles_physics.cpp)
target_link_libraries(test_particles_physics PRIVATE zerog_particles GTest::gtest_main)
gtest_discover_tests(test_particles_physics PROPERTIES LABELS integration)

# Hydrodynamic fields and convection diagnostics (seconds).
add_executable(test_fields test_fields.cpp)
target_link_libraries(test_fields PRIVATE zerog_particles GTest::gtest_main)
gtest_discover_tests(test_fields PROPERTIES LABELS integration)

if(ZEROG_WITH_CONTINUUM)
  # The continuum base state (PETSc, SUNDIALS); one executable, as each starts MPI.
  add_executable(test_base_state test_base_state.cpp)
  target_link_libraries(test_base_state PRIVATE zerog_continuum GTest::gtest)
  gtest_discover_tests(test_base_state PROPERTIES LABELS integration RESOURCE_LOCK mpi)
endif()
if(ZEROG_WITH_CONTINUUM)
  add_test(NAME base_state_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_basestate.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR}/cases/large-alpha0.9-alphaw0.6.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_work)
  set_tests_properties(base_state_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi)
endif()

# Long validations, opt-in: ctest -L validation.
add_executable(test_validation test_validation.cpp)
target_link_libraries(test_validation PRIVATE zerog_particles GTest::gtest_main)
gtest_discover_tests(test_validation PROPERTIES LABELS validation)

# Sweeps and the particle onset criterion.
add_executable(test_sweep test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE zerog_coupling GTest::gtest_main)
gtest_discover_tests(test_sweep PROPERTIES LABELS unit)
add_test(NAME sweep_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep.sh $<TARGET_FILE:zerog>
         ${PROJECT_SOURCE_DIR}/cases/quick-sweep.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_sweep_work)
set_tests_properties(sweep_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi)
