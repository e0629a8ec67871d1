# spoutflow_bench_push: particle-steps/s of the full push of the flagship scene (table to stdout).
add_executable(spoutflow_bench_push bench_push.cpp)
target_link_libraries(spoutflow_bench_push PRIVATE spoutflow_engine CLI11::CLI11)   # the CLI's option parser
set_target_properties(spoutflow_bench_push PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# spoutflow_bench_lattice: MLUPS of the D3Q19 lattice on closed cubes vs the STREAM-triad roofline (table to stdout).
add_executable(spoutflow_bench_lattice bench_lattice.cpp)
target_link_libraries(spoutflow_bench_lattice PRIVATE spoutflow_engine CLI11::CLI11)
set_target_properties(spoutflow_bench_lattice PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# spoutflow_validate_lattice: the lid-driven cavity against Ghia et al. (1982) (table to stdout).
add_executable(spoutflow_validate_lattice validate_lattice.cpp)
target_link_libraries(spoutflow_validate_lattice PRIVATE spoutflow_engine CLI11::CLI11)
set_target_properties(spoutflow_validate_lattice PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The benchmarks' command lines, as the CLI's are tested (tests/cli_expect.cmake: the exit code
# and the message together): --help lists every option with its default, and bad options or a
# scene that cannot be read are refused (exit code 2) before anything is measured. Nothing is
# timed; the one run (--no-stream on an 8^3 cube) takes milliseconds and checks only its text.
if(SPOUTFLOW_BUILD_TESTS)
  set(_expect ${PROJECT_SOURCE_DIR}/tests/cli_expect.cmake)
  set(_push $<TARGET_FILE:spoutflow_bench_push>)
  set(_lat $<TARGET_FILE:spoutflow_bench_lattice>)
  # every option and its default, in the order --help lists them
  # (each default ends its line: "=20" is not "=200")
  set(_push_help "scene[^\n]*=scenes/wurster_analytic\\.toml[ \n]" "--max-n[^\n]*=10000000[ \n]" "--steps[^\n]*=20[ \n]"
      "--reps[^\n]*=3[ \n]" "--models-n[^\n]*=100000[ \n]" "--models-time[^\n]*=0\\.3[ \n]"
      "--tables[^\n]*=\\[?scaling,models,stats,sort[] \n]" "--sort-n[^\n]*=1000000[ \n]" "--lattice-scene[^\n]*=scenes/wurster\\.toml[ \n]")
  list(JOIN _push_help ".*" _push_help)
  add_test(NAME perf.push_help COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS=--help -DRC=0 "-DMATCH=${_push_help}" -P ${_expect})
  add_test(NAME perf.push_max_n_not_a_number COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS=--max-n|abc -DRC=2
           "-DMATCH=--max-n.*abc" -P ${_expect})
  add_test(NAME perf.push_max_n_below_first_size COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS=--max-n|5000 -DRC=2
           "-DMATCH=--max-n.*5000 not in range 10000 to 4294967295" -P ${_expect})
  add_test(NAME perf.push_unknown_table COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS=--tables|scaling,bogus -DRC=2
           "-DMATCH=--tables.*bogus" -P ${_expect})
  add_test(NAME perf.push_unknown_option COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS=--max-m|100000 -DRC=2
           "-DMATCH=unknown argument '--max-m'" -P ${_expect})
  # the default scene is relative to the repository root: from the build folder it is missing
  add_test(NAME perf.push_missing_default_scene COMMAND ${CMAKE_COMMAND} -DCLI=${_push} -DARGS= -DRC=2
           "-DMATCH=scenes/wurster_analytic\\.toml: cannot open scene file.*run from the repository root" -P ${_expect})
  # the sort table's scene is read before the first table runs, not an hour in
  add_test(NAME perf.push_missing_lattice_scene COMMAND ${CMAKE_COMMAND} -DCLI=${_push}
           -DARGS=${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|--lattice-scene|no-such.toml -DRC=2
           "-DMATCH=no-such\\.toml: cannot open scene file" -P ${_expect})
  set(_lat_help "--sizes[^\n]*=\\[?64,128,192,256[] \n]" "--precision[^\n]*=both[ \n]" "--reps[^\n]*=3[ \n]"
      "--updates[^\n]*=2e\\+?0?8[ \n]" "--smagorinsky[^\n]*=0\\.1[ \n]" "--collision[^\n]*=trt[ \n]" "--no-stream")
  list(JOIN _lat_help ".*" _lat_help)
  add_test(NAME perf.lattice_help COMMAND ${CMAKE_COMMAND} -DCLI=${_lat} -DARGS=--help -DRC=0 "-DMATCH=${_lat_help}" -P ${_expect})
  add_test(NAME perf.lattice_precision_half COMMAND ${CMAKE_COMMAND} -DCLI=${_lat} -DARGS=--precision|half -DRC=2
           "-DMATCH=--precision.*half.*float.*double.*both" -P ${_expect})
  add_test(NAME perf.lattice_sizes_not_a_number COMMAND ${CMAKE_COMMAND} -DCLI=${_lat} -DARGS=--sizes|64,abc -DRC=2
           "-DMATCH=--sizes.*abc" -P ${_expect})
  add_test(NAME perf.lattice_sizes_out_of_range COMMAND ${CMAKE_COMMAND} -DCLI=${_lat} -DARGS=--sizes|0 -DRC=2
           "-DMATCH=--sizes.*0 not in range 4 to 1024" -P ${_expect})
  add_test(NAME perf.lattice_no_stream COMMAND ${CMAKE_COMMAND} -DCLI=${_lat}
           -DARGS=--no-stream|--sizes|8|--precision|float|--reps|1|--updates|1000 -DRC=0
           "-DMATCH=bandwidth: not measured \\(--no-stream\\).*\\|    8\\^3 \\|[^\n]*\\|         - \\|          - \\|" -P ${_expect})
  add_test(NAME perf.lattice_regularized_runs COMMAND ${CMAKE_COMMAND} -DCLI=${_lat}
           -DARGS=--no-stream|--sizes|8|--precision|double|--reps|1|--updates|1000|--collision|regularized -DRC=0
           "-DMATCH=D3Q19 recursive-regularised.*\\|    8\\^3 \\|" -P ${_expect})
  set(_val $<TARGET_FILE:spoutflow_validate_lattice>)
  add_test(NAME perf.validate_help COMMAND ${CMAKE_COMMAND} -DCLI=${_val} -DARGS=--help -DRC=0
           "-DMATCH=--case[^\n]*=\\[?cavity,shear.*--re[^\n]*=\\[?100,1000.*--cells[^\n]*=\\[?32,64,128.*--shear-dtau[^\n]*=1e-0?5" -P ${_expect})
  add_test(NAME perf.validate_re_without_table COMMAND ${CMAKE_COMMAND} -DCLI=${_val} -DARGS=--re|400 -DRC=2
           "-DMATCH=--re.*400.*100.*1000" -P ${_expect})
  add_test(NAME perf.validate_odd_cells COMMAND ${CMAKE_COMMAND} -DCLI=${_val} -DARGS=--cells|33 -DRC=2
           "-DMATCH=--cells 33: must be even" -P ${_expect})
  # the jet end to end on a tiny box: the table row and the plane file (its numbers: tests/test_lattice_jet.cpp)
  add_test(NAME perf.validate_jet COMMAND ${CMAKE_COMMAND} -DCLI=${_val}
           -DARGS=--case|jet|--jet-d|3|--jet-length|6|--jet-width|4|--jet-spinup|1|--jet-average|1|--jet-fit|2|--jet-fit-to|5|--collision|trt|--jet-csv|jet_planes.csv
           -DRC=0 "-DMATCH=free round jet.*\\| 3 \\| [0-9.]+ \\| 60000 \\| 0.18 \\| trt \\| 13x13x18 \\|" -P ${_expect})
  add_test(NAME perf.validate_jet_fit_range COMMAND ${CMAKE_COMMAND} -DCLI=${_val}
           -DARGS=--case|jet|--jet-length|10|--jet-fit-to|12 -DRC=2 "-DMATCH=--jet-fit 8 --jet-fit-to 12: need" -P ${_expect})
  set_tests_properties(perf.lattice_regularized_runs perf.validate_help perf.validate_re_without_table perf.validate_odd_cells
                       perf.validate_jet perf.validate_jet_fit_range
                       PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 60
                                  ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false")
  set_tests_properties(perf.push_help perf.push_max_n_not_a_number perf.push_max_n_below_first_size perf.push_unknown_table
                       perf.push_unknown_option perf.push_missing_default_scene perf.push_missing_lattice_scene
                       perf.lattice_help perf.lattice_precision_half perf.lattice_sizes_not_a_number
                       perf.lattice_sizes_out_of_range perf.lattice_no_stream
                       PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 60
                                  ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false")
endif()
