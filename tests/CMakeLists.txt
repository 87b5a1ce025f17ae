find_package(GTest REQUIRED)
include(GoogleTest)

# zerog_gtest(NAME LABEL SOURCES... LIBS ...): one GoogleTest executable, its tests
# discovered under a CTest label (unit: fractions of a second; integration: seconds;
# validation: long, opt-in with ctest -L validation).
function(zerog_gtest name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  # Test names without the parameter values (NO_PRETTY_VALUES): a name with spaces has no
  # entry ctest can read in its cost data, so it would never be scheduled by its length.
  gtest_discover_tests(${name} NO_PRETTY_VALUES PROPERTIES LABELS ${label} ${ARG_PROPERTIES})
endfunction()

# core/ (no PETSc), the particle onset criterion.
zerog_gtest(test_core unit SOURCES test_case.cpp test_coefficients.cpp test_field_file.cpp
            LIBS zerog_core zerog_hdf5 GTest::gtest_main)
zerog_gtest(test_sweep unit SOURCES test_sweep.cpp test_onset.cpp test_compare_report.cpp test_knudsen_layer.cpp LIBS zerog_coupling
            GTest::gtest_main)
target_compile_definitions(test_sweep PRIVATE CASES_DIR="${PROJECT_SOURCE_DIR}/cases")

# The zerog program end to end: exit codes and messages for good and bad input.
zerog_gtest(test_cli integration SOURCES test_cli.cpp LIBS GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE ZEROG_EXE="$<TARGET_FILE:zerog>" CASES_DIR="${PROJECT_SOURCE_DIR}/cases"
                                           SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli zerog)

# The rules of each command beyond the loader's, its limits and messages
# (in-process, and through the program), and a fuzzer of the case loader (the long variant
# under the label long).
zerog_gtest(test_case_rules unit SOURCES test_case_rules.cpp LIBS zerog_particles zerog_hdf5 GTest::gtest_main)
target_compile_definitions(test_case_rules PRIVATE CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
add_executable(test_case_fuzz test_case_fuzz.cpp)
target_link_libraries(test_case_fuzz PRIVATE zerog_core GTest::gtest_main)
target_compile_definitions(test_case_fuzz PRIVATE CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
add_test(NAME case_fuzz COMMAND test_case_fuzz --gtest_filter=CaseFuzz.MutatedShippedCases)
set_tests_properties(case_fuzz PROPERTIES LABELS unit)
add_test(NAME case_fuzz_long COMMAND test_case_fuzz --gtest_also_run_disabled_tests
         --gtest_filter=CaseFuzz.DISABLED_ManyMutatedShippedCases)
set_tests_properties(case_fuzz_long PROPERTIES LABELS long)
zerog_gtest(test_cli_case integration SOURCES test_cli_case.cpp LIBS GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_case PRIVATE ZEROG_EXE="$<TARGET_FILE:zerog>" CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
add_dependencies(test_cli_case zerog)

# The particle engine: invariants, bookkeeping, checkpoints; against published and analytic
# references; the fields and convection diagnostics.
zerog_gtest(test_particles integration SOURCES test_particles.cpp LIBS zerog_particles GTest::gtest_main)
zerog_gtest(test_particles_physics integration SOURCES test_particles_physics.cpp LIBS zerog_particles GTest::gtest_main)
zerog_gtest(test_fields integration SOURCES test_fields.cpp LIBS zerog_particles GTest::gtest_main)
zerog_gtest(test_moving_walls integration SOURCES test_moving_walls.cpp LIBS zerog_particles GTest::gtest_main)
zerog_gtest(test_temperature_wave integration SOURCES test_temperature_wave.cpp LIBS zerog_particles GTest::gtest_main)

# Checkpoints and sampler states: damaged ones never crash, hang or change a run, and a
# fuzzer of real ones (each try in a child process; ZEROG_FUZZ_TRIES tries). The long
# variant runs 20000 tries under the label long.
zerog_gtest(test_checkpoint integration SOURCES test_checkpoint.cpp LIBS zerog_particles GTest::gtest_main)
add_test(NAME checkpoint_fuzz_long COMMAND test_checkpoint --gtest_filter=CheckpointFuzz.*)
set_tests_properties(checkpoint_fuzz_long PROPERTIES LABELS long ENVIRONMENT ZEROG_FUZZ_TRIES=20000)

# Long validations, opt-in.
zerog_gtest(test_validation validation SOURCES test_validation.cpp LIBS zerog_particles GTest::gtest_main)

# Two MPI ranks against one: a sweep (particles), the base state, the spectrum and the steady flow (continuum).
add_test(NAME sweep_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep.sh $<TARGET_FILE:zerog>
         ${PROJECT_SOURCE_DIR}/cases/quick-sweep.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_sweep_work)
set_tests_properties(sweep_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)
if(ZEROG_WITH_CONTINUUM)
  add_test(NAME continuum_sweep_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_continuum_sweep.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR}/cases/quick-sweep.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_continuum_sweep_work)
  set_tests_properties(continuum_sweep_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)
endif()
add_test(NAME replicas_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_replicas.sh $<TARGET_FILE:zerog>
         ${PROJECT_SOURCE_DIR}/cases/small-alpha0.9-alphaw0.7.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_replicas_work)
set_tests_properties(replicas_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)

if(ZEROG_WITH_CONTINUUM)
  # The continuum base state and its stability (PETSc, SLEPc, SUNDIALS); one executable, as each starts MPI.
  # Each test is a singleton MPI process, as the program's end-to-end tests are: they run side by
  # side; only the mpirun tests hold the `mpi` lock (and both of ctest's slots).
  # The kinetic equation's collision operator.
  zerog_gtest(test_kinetic unit SOURCES test_boltzmann_operator.cpp test_kinetic_slab.cpp LIBS zerog_continuum GTest::gtest_main)
  zerog_gtest(test_kinetic_validation validation SOURCES test_kinetic_validation.cpp LIBS zerog_continuum GTest::gtest_main)
  target_compile_definitions(test_kinetic_validation PRIVATE SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  zerog_gtest(test_continuum integration SOURCES test_base_state.cpp test_stability.cpp test_flow.cpp test_grad13.cpp
              LIBS zerog_continuum Eigen3::Eigen GTest::gtest)
  add_test(NAME base_state_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_basestate.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR}/cases/large-alpha0.9-alphaw0.6.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_work)
  set_tests_properties(base_state_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)
  add_test(NAME stability_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_stability.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR}/cases/large-alpha0.9-alphaw0.6.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_stability_work)
  set_tests_properties(stability_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)
  add_test(NAME flow_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_flow.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR}/cases/large-alpha0.9-alphaw0.6.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_flow_work)
  set_tests_properties(flow_mpi PROPERTIES LABELS integration RESOURCE_LOCK mpi PROCESSORS 2)
  # The wall-coefficient extraction on a continuum flow of known jump coefficient.
  add_test(NAME wall_layers_flow COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/wall_layers_flow.sh $<TARGET_FILE:zerog>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/wall_layers_flow_work)
  set_tests_properties(wall_layers_flow PROPERTIES LABELS integration)
  # Long validation, opt-in: the kinetic wall conditions against the particles.
  zerog_gtest(test_validation_flow validation SOURCES test_validation_flow.cpp
              LIBS zerog_continuum zerog_particles GTest::gtest PROPERTIES RESOURCE_LOCK mpi)
endif()

# The tables of docs/*.md against their data files in docs/data (scripts/doc_tables.py).
add_test(NAME doc_tables COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/doc_tables.py --check)
set_tests_properties(doc_tables PROPERTIES LABELS unit)

# The wall-coefficient extraction (scripts/wall_layers.py) on synthetic profiles with a known
# jump, slip and Knudsen layer.
add_test(NAME wall_layers_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/wall_layers.py --self-test)
set_tests_properties(wall_layers_self_test PROPERTIES LABELS unit)
# The creep-coefficient extraction (scripts/thermal_creep.py) on synthetic fields of the
# slip-flow solution with a known coefficient.
add_test(NAME thermal_creep_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/thermal_creep.py --self-test)
set_tests_properties(thermal_creep_self_test PROPERTIES LABELS unit)

# Every option of every command's --help is in its entry of docs/commands.md.
add_test(NAME help_in_docs COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/help_in_docs.py $<TARGET_FILE:zerog>
         ${PROJECT_SOURCE_DIR}/docs/commands.md)
set_tests_properties(help_in_docs PROPERTIES LABELS unit)
add_test(NAME plot_helpers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_helpers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_helpers PROPERTIES LABELS unit)

add_test(NAME install_prefix COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_prefix.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_prefix_work)
set_tests_properties(install_prefix PROPERTIES LABELS integration)
