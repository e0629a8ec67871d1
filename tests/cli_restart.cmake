# cli_restart.cmake: checkpoint and restart through the CLI: a run of 150 steps writes snapshots
# and a checkpoint; a restart under another scene is refused (exit code 4, the key named); a
# restart to 300 steps continues; the XDMF index is checked by an independent reader.
# Invoked by CTest with -DCLI=... -DSCENE=... -DOUT=... -DPYTHON=... -DCHECK=...
file(REMOVE_RECURSE ${OUT})
set(common ${SCENE} --particles 2000 --warmup 0.02 --threads 2 --quiet --out ${OUT} --snapshots 0.025)
execute_process(COMMAND ${CLI} run ${common} --steps 150 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/checkpoint.h5)
  message(FATAL_ERROR "first part failed (${rc}) or wrote no checkpoint:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CLI} run ${SCENE} --particles 2001 --warmup 0.02 --quiet --out ${OUT} --steps 300
                        --restart ${OUT}/checkpoint.h5
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 4 OR NOT err MATCHES "from another scene: particles.count = 2001 here, 2000 in the checkpoint")
  message(FATAL_ERROR "a restart under another scene was not refused as expected (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${CLI} run ${common} --steps 300 --restart ${OUT}/checkpoint.h5
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "restart failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${PYTHON} ${CHECK} ${OUT}/particles.xdmf 6 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the XDMF index does not check out:\n${out}\n${err}")
endif()
message(STATUS "${out}")
# a transient lattice gas is snapshotted with the particles: its own XDMF index, checked the same way
get_filename_component(scenes ${SCENE} DIRECTORY)
execute_process(COMMAND ${CLI} run ${scenes}/wurster_transient.toml --particles 500 --steps 60 --quiet --out ${OUT}/transient --snapshots 0.01
                        --warmup 0.005 --threads 2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "transient run failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${PYTHON} ${CHECK} ${OUT}/transient/gas.xdmf 3 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the gas XDMF index does not check out:\n${out}\n${err}")
endif()
message(STATUS "${out}")
