# spoutflow_tests: Catch2 tests on the host backends (OpenMP with 2 threads, and Serial), via CTest.
find_package(Catch2 REQUIRED)
include(Catch)

add_executable(spoutflow_tests test_main.cpp test_scene.cpp test_sdf.cpp test_push.cpp test_impact_models.cpp
               test_wall_models_push.cpp test_io.cpp test_restart.cpp test_particle_sort.cpp test_sdf_grid.cpp test_statistics.cpp
               test_lattice.cpp test_lattice_exact.cpp test_lattice_run.cpp test_steady_state.cpp test_lattice_walls.cpp test_scene_setup.cpp test_messages.cpp
               test_output_folder.cpp test_sweep.cpp test_one_pass.cpp test_fit.cpp test_drag_laws.cpp test_field_average.cpp
               test_lattice_regularized.cpp test_lattice_cavity.cpp test_lattice_jet.cpp test_ranks.cpp
               test_lattice_slabs.cpp test_lift.cpp test_magnus.cpp)
# the validation cases shared with perf/ (perf/lattice_case.hpp, cavity_flow.hpp, free_jet.hpp, shear_layer.hpp)
target_include_directories(spoutflow_tests PRIVATE ${PROJECT_SOURCE_DIR}/perf)
target_link_libraries(spoutflow_tests PRIVATE spoutflow_engine Catch2::Catch2)
# test_lattice_regularized.cpp builds the moment-space reference with Eigen (Debian's libeigen3-dev).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(spoutflow_tests PRIVATE Eigen3::Eigen)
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
# validate makes every check run makes before it starts (check_runnable), with the run options applied.
set(_scenes ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(_flagship ${PROJECT_SOURCE_DIR}/scenes/wurster.toml)
add_test(NAME cli.validate_lattice_cells COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_scenes}/lattice_1024.toml
         -DRC=2 "-DMATCH=lattice_1024\\.toml: \\[lattice\\] \\(cells_across = 1024.*more than 2\\^31 - 1 cells.*lattice\\.cells_across <= [0-9]+ for this vessel"
         -P ${_expect})
add_test(NAME cli.validate_lattice_memory COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_scenes}/lattice_800.toml
         -DRC=5 "-DMATCH=lattice_800\\.toml: \\[lattice\\].*do not fit in 80 % of the .* available: lower lattice\\.cells_across"
         -P ${_expect})
add_test(NAME cli.validate_lattice_stability COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_scenes}/lattice_no_subgrid.toml
         -DRC=2 "-DMATCH=smagorinsky = 0\\).*unstable.*refine the lattice to dx <= [0-9.e-]+ m \\(it is 0\\.00625 m.*lattice\\.cells_across >= [0-9]+, beyond the key's limit of 1024: set lattice\\.smagorinsky > 0"
         -P ${_expect})
# More particles than memory: exit 5 with the estimate, the limit and the count that fits (on a
# machine with less than ~390 GB; 4e9 particles at 78+ B each).
add_test(NAME cli.validate_particle_memory COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         -DARGS=validate|${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|-n|4000000000
         -DRC=5 "-DMATCH=particles\\.count = 4000000000 needs [0-9.]+ GiB \\([0-9]+ B/particle, double\\) but only [0-9.]+ GiB are available \\(limit 80 %: at most [0-9]+ particles\\)"
         -P ${_expect})
# An injection region inside the draft tube's wall (r 25.5..27.5 mm, the wall is 25..28 mm): the
# pilot points find no room, exit 2 before any allocation.
add_test(NAME cli.injection_inside_wall COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         "-DARGS=validate|${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|--set|injection.region=cylinder|--set|injection.r_min=0.0255|--set|injection.r_max=0.0275|--set|injection.z_min=0.05|--set|injection.z_max=0.15"
         -DRC=2 "-DMATCH=injection\\.region = \"cylinder\" \\(r 0\\.0255\\.\\.0\\.0275 m, z 0\\.05\\.\\.0\\.15 m\\) lies inside walls"
         -P ${_expect})
# A numerical failure: explicit Euler at tau_p/dt ~ 1e-6 (0.1 um cores) blows up; the watchdog
# freezes every particle in the fate `error`, the fates say so, exit 3.
add_test(NAME cli.numerical_failure COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         "-DARGS=run|${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|-n|200|--steps|20|--warmup|0|-q|--out|${CMAKE_CURRENT_BINARY_DIR}/cli-numerical|--set|particles.diameter=1e-7|--set|run.integrator=euler"
         -DRC=3 "-DMATCH=fates: 0 active, 200 error.*numerical failure: 200 particles became non-finite"
         -P ${_expect})
add_test(NAME cli.validate_bogus_option COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_flagship}|-n|100|--bogus|x
         -DRC=2 "-DMATCH=unknown argument '--bogus'" -P ${_expect})
add_test(NAME cli.validate_kokkos_flag COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_flagship}|--kokkos-disable-warnings
         -DRC=2 "-DMATCH=unknown argument '--kokkos-disable-warnings' \\(validate and keys do not start Kokkos\\)" -P ${_expect})
# README "Scenes": an empty scene runs 100 000 particles at dt 1e-4 s for 1 s.
add_test(NAME cli.validate_empty_scene COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_scenes}/empty.toml
         -DRC=0 "-DMATCH=empty\\.toml: valid\\. 100000 particles \\(double, [0-9.]+ GiB\\), 10000 steps of 0\\.0001 s" -P ${_expect})
# The flagship's 7 s warm-up under --steps 10 (0.005 s): halved to fit, with a notice; a --warmup that does not fit is refused.
add_test(NAME cli.validate_overrides COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=validate|${_flagship}|-n|100|--steps|10
         -DRC=0 "-DMATCH=wurster\\.toml: valid\\. 100 particles .*, 10 steps of 0\\.0005 s.*note: .*wurster\\.toml: run\\.warmup = 7 s is not shorter than the 0\\.005 s of --steps 10 x run\\.dt 0\\.0005 s: the warm-up is shortened to 0\\.0025 s"
         -P ${_expect})
add_test(NAME cli.warmup_flag COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=run|${_flagship}|--time|0.1|--warmup|1
         -DRC=2 "-DMATCH=--warmup 1: must be < the simulated time, 0\\.1 s \\(--time 0\\.1\\)" -P ${_expect})
add_test(NAME cli.time_negative COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=run|${_flagship}|--time|-1
         -DRC=2 "-DMATCH=--time: -1: must be a number of seconds > 0" -P ${_expect})
add_test(NAME cli.unknown_subcommand COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=frobnicate|${_flagship}
         -DRC=2 "-DMATCH=unknown subcommand 'frobnicate': the subcommands are run, compare, validate, sweep, fit, keys" -P ${_expect})
# A --kokkos-* flag this Kokkos does not take is refused before the output folder is made; one it takes runs.
add_test(NAME cli.kokkos_unknown_flag COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         -DARGS=run|${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|-n|10|--steps|2|-q|--out|${CMAKE_CURRENT_BINARY_DIR}/cli-kokkos-bad|--kokkos-bogus=1
         -DRC=2 "-DMATCH=Kokkos [0-9]+\\.[0-9]+\\.[0-9]+ does not know '--kokkos-bogus=1' and would ignore it" -P ${_expect})
add_test(NAME cli.kokkos_known_flag COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         -DARGS=run|${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml|-n|10|--steps|2|-q|--out|${CMAKE_CURRENT_BINARY_DIR}/cli-kokkos-good|--kokkos-disable-warnings
         -DRC=0 "-DMATCH=summary written to" -P ${_expect})
# Every scene key, from the schema; docs/scene-keys.md is that output, byte for byte.
add_test(NAME cli.keys COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DARGS=keys
         -DRC=0 "-DMATCH=\\[lattice\\].*mach_limit .*largest inlet velocity in lattice units" -P ${_expect})
add_test(NAME docs.scene_keys COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DDOC=${PROJECT_SOURCE_DIR}/docs/scene-keys.md
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_scene_keys.cmake)
add_test(NAME cli.small_run COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-small -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_small_run.cmake)
set_tests_properties(cli.small_run PROPERTIES FIXTURES_SETUP small_run_output)
# lattice.collision reaches the solver and the report (the operator itself: test_lattice_regularized.cpp).
add_test(NAME cli.regularized_collision COMMAND ${CMAKE_COMMAND} -DCLI=${_cli}
         "-DARGS=run|${_scenes}/wurster_small.toml|-n|200|--time|0.01|--warmup|0|--snapshots|0|--set|lattice.collision=\"regularized\"|--out|${CMAKE_CURRENT_BINARY_DIR}/cli-regularized"
         -DRC=0 "-DMATCH=gas: lattice 26x26x98 [^\n]*frozen, regularized collision, tau" -P ${_expect})
# A sweep's members share one solved gas field and give the tables of the same scene run alone.
add_test(NAME cli.sweep COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-sweep -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep.cmake)
set_tests_properties(cli.sweep PROPERTIES FIXTURES_SETUP sweep_output)
# Paths in a scene resolve against its file's folder; an output folder holds one run's files only.
add_test(NAME cli.output_folder COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DANALYTIC=${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml
         -DLATTICE=${_scenes}/wurster_small.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-output-folder
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_folder.cmake)

# The Debian python3 (with python3-h5py, -numpy, -matplotlib from the bootstrap), ahead of any
# pyenv or virtualenv python on PATH that lacks those modules.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  # Mutated scenes and command lines end with exit 0 or 2 and a message naming the file, never a
  # crash or a hang (tests/scene_fuzz.py; a fixed seed, 600 mutants: about 20 s).
  add_test(NAME fuzz.scenes COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scene_fuzz.py ${_cli}
           ${CMAKE_CURRENT_BINARY_DIR}/fuzz --cases 600 --seed 1)
  set_tests_properties(fuzz.scenes PROPERTIES TIMEOUT 600)
  # Fault injection on every file a run writes (tests/fault_injection.py): runs killed at random
  # points and continued from their checkpoint bit for bit; full disks and a read-only folder
  # (root, where mounts are allowed; SKIPPED otherwise, with the reason); damaged checkpoint.h5
  # and gas_field.h5 refused or harmless. The transient 12-cell lattice: every kind of file.
  set(_fault ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fault_injection.py)
  set(_fault_scene ${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_transient.toml)
  add_test(NAME fault.kill COMMAND ${_fault} kill ${_cli} ${CMAKE_CURRENT_BINARY_DIR}/fault-kill ${_fault_scene}
           --trials 10 --seed 1 -n 2000 --time 0.06 --warmup 0.01 --snapshots 0.005 --set output.checkpoint_interval=0.005
           --set lattice.spinup_time=0.005)
  add_test(NAME fault.disk COMMAND ${_fault} disk ${_cli} ${CMAKE_CURRENT_BINARY_DIR}/fault-disk ${_fault_scene}
           -n 500 --steps 12 --warmup 0.002 --set lattice.spinup_time=0.002)
  add_test(NAME fault.damage COMMAND ${_fault} damage ${_cli} ${CMAKE_CURRENT_BINARY_DIR}/fault-damage ${_fault_scene}
           --offsets 30 --seed 1 -n 1000 --warmup 0.002)
  set_tests_properties(fault.kill fault.disk fault.damage PROPERTIES TIMEOUT 900 PROCESSORS 2)
  set_tests_properties(fault.disk PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()
# tools/plot_run.py on the small run's output, headless (skipped, 77, without its modules), and
# checkpoint/restart through the CLI with an independent reader of the XDMF index.
if(Python3_FOUND)
  add_test(NAME plot.small_run
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py ${PROJECT_SOURCE_DIR}/tools/plot_run.py
                   ${CMAKE_CURRENT_BINARY_DIR}/cli-small/t2 ${CMAKE_CURRENT_BINARY_DIR}/plot-small)
  set_tests_properties(plot.small_run PROPERTIES FIXTURES_REQUIRED small_run_output SKIP_RETURN_CODE 77)
  add_test(NAME plot.sweep
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py ${PROJECT_SOURCE_DIR}/tools/plot_run.py
                   --sweep ${CMAKE_CURRENT_BINARY_DIR}/cli-sweep/sweep/sweep ${CMAKE_CURRENT_BINARY_DIR}/plot-sweep)
  set_tests_properties(plot.sweep PROPERTIES FIXTURES_REQUIRED sweep_output SKIP_RETURN_CODE 77)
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
  # `spoutflow fit` recovers the distributor's e_n from a synthetic measurement made with another seed
  add_test(NAME cli.fit
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_fit.py ${_cli}
                   ${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml ${CMAKE_CURRENT_BINARY_DIR}/cli-fit)
  # the wall-model study's script end to end on the analytic scene, tiny (runs, tables, every figure)
  add_test(NAME study.wall_models_smoke
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/studies/wall_models/run_study.py all --cli ${_cli}
                   --scene ${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml -n 300 --time 1.5 --warmup 0.75 --threads 1
                   --force --out ${CMAKE_CURRENT_BINARY_DIR}/study-smoke)
  # perf/lattice_resolution.py: its observed order and centreline against analytic fields, then end to end (tiny)
  add_test(NAME perf.lattice_resolution
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lattice_resolution_test.py
                   ${PROJECT_SOURCE_DIR}/perf/lattice_resolution.py ${_cli} ${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/lattice-resolution)
  set_tests_properties(perf.lattice_resolution PROPERTIES SKIP_RETURN_CODE 77)
  # perf/stability_map.py end to end: the flagship's 24-cell jet at C_s = 0.05 over 0.05 s of gas, where
  # TRT's field check stops the spin-up and the regularised operator runs through (perf/RESULTS.md 12)
  add_test(NAME perf.stability_map COMMAND ${CMAKE_COMMAND} -DCLI=${Python3_EXECUTABLE}
           "-DARGS=${PROJECT_SOURCE_DIR}/perf/stability_map.py|--cli|${_cli}|--scene|${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml|--cells|24|--smagorinsky|0.05|--mach|0.08|--gas-time|0.05|--threads|2|--work|${CMAKE_CURRENT_BINARY_DIR}/stability-map"
           -DRC=0 "-DMATCH=\\| 24 \\| 0\\.05 \\| 0\\.08 \\| - \\| trt \\| \\*\\*unstable\\*\\* \\(step [0-9]+: [^\n]*\n\\| 24 \\| 0\\.05 \\| 0\\.08 \\| [0-9.e-]+ \\| regularized \\| stable \\([0-9]+ steps\\)"
           -P ${_expect})
  add_test(NAME cli.restart COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml
           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-restart -DPYTHON=${Python3_EXECUTABLE}
           -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py -DREADME=${PROJECT_SOURCE_DIR}/README.md
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_restart.cmake)
  # MPI: the same tables on 1, 2 and 3 ranks (3: uneven blocks) for each gas, and failures on 2 ranks
  # that end every rank with one message (tests/mpi_ranks.py); one OpenMP thread per rank.
  if(SPOUTFLOW_WITH_MPI AND MPIEXEC_EXECUTABLE)
    set(_mpi_ranks ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_ranks.py)
    set(_small ${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_small.toml)
    set(_transient ${CMAKE_CURRENT_SOURCE_DIR}/scenes/wurster_transient.toml)
    add_test(NAME mpi.identity_analytic COMMAND ${_mpi_ranks} identity ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-analytic ${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml
             -n 301 --time 0.4 --warmup 0.2 --snapshots 0.1)
    add_test(NAME mpi.identity_frozen_lattice COMMAND ${_mpi_ranks} identity ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-frozen ${_small} -n 400 --time 0.1 --warmup 0.05)
    add_test(NAME mpi.identity_transient COMMAND ${_mpi_ranks} identity ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-transient ${_transient} -n 400 --time 0.05 --warmup 0.02 --snapshots 0.01)
    add_test(NAME mpi.identity_two_way COMMAND ${_mpi_ranks} identity ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-two-way ${_transient} -n 400 --time 0.05 --warmup 0.02
             --set lattice.coupling=two-way)
    # a checkpoint written on R ranks continued on R' (2 -> 3, 3 -> 1, 1 -> 2) gives the whole run's tables
    add_test(NAME mpi.restart_analytic COMMAND ${_mpi_ranks} restart ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-restart-analytic ${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml
             -n 301 --time 0.4 --half 0.2 --warmup 0.1)
    add_test(NAME mpi.restart_two_way COMMAND ${_mpi_ranks} restart ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-restart-two-way ${_transient} -n 400 --time 0.05 --half 0.03 --warmup 0.02
             --set lattice.coupling=two-way)
    add_test(NAME mpi.failure COMMAND ${_mpi_ranks} failure ${_cli} ${MPIEXEC_EXECUTABLE}
             ${CMAKE_CURRENT_BINARY_DIR}/mpi-failure ${PROJECT_SOURCE_DIR}/scenes/wurster_analytic.toml)
    set_tests_properties(mpi.identity_analytic mpi.identity_frozen_lattice mpi.identity_transient mpi.identity_two_way
                         mpi.restart_analytic mpi.restart_two_way mpi.failure PROPERTIES PROCESSORS 2 TIMEOUT 900)
  else()
    message(WARNING "spoutflow: built without MPI (or no mpiexec): the mpi.* tests are not registered")
  endif()
  # every spoutflow command in the README's code blocks, run (small) from a folder like the repository root
  add_test(NAME docs.readme_commands
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py ${PROJECT_SOURCE_DIR}/README.md
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:spoutflow> ${CMAKE_CURRENT_BINARY_DIR}/readme-commands)
else()
  message(WARNING "spoutflow: no python3: the plot and XDMF/restart CLI tests are not registered")
endif()
