# spoutflow_tests: Catch2 tests on the host backends (OpenMP with 2 threads, and Serial), via CTest.
find_package(Catch2 REQUIRED)
include(Catch)

add_executable(spoutflow_tests test_main.cpp test_scene.cpp test_sdf.cpp test_push.cpp test_impact_models.cpp
               test_wall_models_push.cpp test_io.cpp test_restart.cpp test_particle_sort.cpp test_sdf_grid.cpp test_statistics.cpp
               test_lattice.cpp test_lattice_run.cpp test_steady_state.cpp test_lattice_walls.cpp test_scene_setup.cpp)
target_link_libraries(spoutflow_tests PRIVATE spoutflow_engine Catch2::Catch2)
target_compile_definitions(spoutflow_tests PRIVATE SPOUTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# test_io.cpp reads checkpoints with the HDF5 C API itself, independently of H5In.
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(spoutflow_tests SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(spoutflow_tests PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(spoutflow_tests PRIVATE ${HDF5_C_DEFINITIONS})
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
# cli_expect.cmake checks the exit code and the message together.
set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.cmake)
add_test(NAME cli.validate_flagship COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${PROJECT_SOURCE_DIR}/scenes/wurster.toml
         -DRC=0 "-DMATCH=wurster\\.toml: valid\\. 150000 particles" -P ${_expect})
add_test(NAME cli.missing_scene COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=run|${PROJECT_SOURCE_DIR}/scenes/no-such-scene.toml
         -DRC=2 "-DMATCH=no-such-scene\\.toml.*cannot open scene file" -P ${_expect})
add_test(NAME cli.bad_particles COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=run|${PROJECT_SOURCE_DIR}/scenes/wurster.toml|--particles|0
         -DRC=2 "-DMATCH=--particles.*0 not in range" -P ${_expect})
add_test(NAME cli.small_run COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-small -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_small_run.cmake)
set_tests_properties(cli.small_run PROPERTIES FIXTURES_SETUP small_run_output)

# The Debian python3 (with python3-h5py, -numpy, -matplotlib from the bootstrap), ahead of any
# pyenv or virtualenv python on PATH that lacks those modules.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter)
# tools/plot_run.py on the small run's output, headless (skipped, 77, without its modules), and
# checkpoint/restart through the CLI with an independent reader of the XDMF index.
if(Python3_FOUND)
  add_test(NAME plot.small_run
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py ${PROJECT_SOURCE_DIR}/tools/plot_run.py
                   ${CMAKE_CURRENT_BINARY_DIR}/cli-small/t2 ${CMAKE_CURRENT_BINARY_DIR}/plot-small)
  set_tests_properties(plot.small_run PROPERTIES FIXTURES_REQUIRED small_run_output SKIP_RETURN_CODE 77)
  # tools/plot_run.py as a user types it, with a python3 without the modules first on PATH (the
  # script falls back on /usr/bin/python3: registered where that is the interpreter found here)
  if(Python3_EXECUTABLE STREQUAL "/usr/bin/python3")
  add_test(NAME plot.path_python
           COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/tools/plot_run.py -DRUN_OUT=${CMAKE_CURRENT_BINARY_DIR}/cli-small/t2
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot-path -DSYSTEM_PYTHON=${Python3_EXECUTABLE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_path_python.cmake)
  set_tests_properties(plot.path_python PROPERTIES FIXTURES_REQUIRED small_run_output
                       SKIP_REGULAR_EXPRESSION "plot_path_python: skipped")
  endif()
  # the terminal velocity of one core in still air through the CLI, against Schiller-Naumann solved in the script
  add_test(NAME cli.terminal_velocity
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_terminal_velocity.py ${_cli}
                   ${CMAKE_CURRENT_SOURCE_DIR}/scenes/terminal_core.toml ${CMAKE_CURRENT_BINARY_DIR}/cli-terminal)
  add_test(NAME cli.restart COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-restart -DPYTHON=${Python3_EXECUTABLE}
           -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py -DREADME=${PROJECT_SOURCE_DIR}/README.md
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_restart.cmake)
else()
  message(WARNING "spoutflow: no python3: the plot and XDMF/restart CLI tests are not registered")
endif()
