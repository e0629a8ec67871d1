# spoutflow_tests: Catch2 tests on the host backends (OpenMP with 2 threads, and Serial), via CTest.
find_package(Catch2 REQUIRED)
include(Catch)

add_executable(spoutflow_tests test_main.cpp test_scene.cpp test_sdf.cpp test_push.cpp test_impact_models.cpp
               test_wall_models_push.cpp test_lattice.cpp)
target_link_libraries(spoutflow_tests PRIVATE spoutflow_engine Catch2::Catch2)
target_compile_definitions(spoutflow_tests PRIVATE SPOUTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if("CUDA" IN_LIST Kokkos_DEVICES)
  # Discovery runs the binary after linking, and a CUDA binary needs a GPU: register it whole.
  add_test(NAME spoutflow_tests COMMAND spoutflow_tests)
else()
  catch_discover_tests(spoutflow_tests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false")
endif()

# The command line, end to end: bad input is refused with a message and exit code 2.
set(_cli $<TARGET_FILE:spoutflow>)
add_test(NAME cli.help COMMAND ${_cli} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "run.*validate")
add_test(NAME cli.validate_flagship COMMAND ${_cli} validate ${PROJECT_SOURCE_DIR}/scenes/wurster.toml)
set_tests_properties(cli.validate_flagship PROPERTIES PASS_REGULAR_EXPRESSION "valid")
add_test(NAME cli.missing_scene COMMAND ${_cli} run ${PROJECT_SOURCE_DIR}/scenes/no-such-scene.toml)
set_tests_properties(cli.missing_scene PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.bad_particles COMMAND ${_cli} run ${PROJECT_SOURCE_DIR}/scenes/wurster.toml --particles 0)
set_tests_properties(cli.bad_particles PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.small_run COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${PROJECT_SOURCE_DIR}/scenes/wurster.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-small -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_small_run.cmake)
