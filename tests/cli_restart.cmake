# cli_restart.cmake: checkpoint and restart through the CLI: a run of 150 steps writes snapshots
# and a checkpoint and prints the command that continues it; a restart under another scene is
# refused as bad input (exit code 2, the key named, the keys a restart may change listed as the
# README lists them); the printed command, run as printed, continues the run to 300 steps and
# says from which step; the XDMF index is checked by an independent reader.
# Invoked by CTest with -DCLI=... -DSCENE=... -DOUT=... -DPYTHON=... -DCHECK=... -DREADME=...
file(REMOVE_RECURSE ${OUT})
set(common ${SCENE} --particles 2000 --warmup 0.02 --threads 2 --quiet --out ${OUT} --snapshots 0.025)
execute_process(COMMAND ${CLI} run ${common} --steps 150 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/checkpoint.h5)
  message(FATAL_ERROR "first part failed (${rc}) or wrote no checkpoint:\n${out}\n${err}")
endif()
# The hint: the command on the line after "checkpoint: ...", with the options of the state and output.
if(NOT out MATCHES "checkpoint: ([^\n]*)/checkpoint\\.h5 \\(continue with any --time above 0\\.075 s:\\)\n  ([^\n]+)")
  message(FATAL_ERROR "no restart hint after the checkpoint line:\n${out}")
endif()
set(hint "${CMAKE_MATCH_2}")
foreach(option "-n 2000" "--warmup 0.02" "--out ${OUT}" "--snapshots 0.025" "--restart ${OUT}/checkpoint.h5" "--time 0.15")
  string(FIND "${hint}" " ${option}" at)
  if(at LESS 0)
    message(FATAL_ERROR "the restart hint lacks '${option}': ${hint}")
  endif()
endforeach()
execute_process(COMMAND ${CLI} run ${SCENE} --particles 2001 --warmup 0.02 --quiet --out ${OUT} --steps 300
                        --restart ${OUT}/checkpoint.h5
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "from another scene: particles.count = 2001 here, 2000 in the checkpoint")
  message(FATAL_ERROR "a restart under another scene was not refused as bad input (exit code 2) (${rc}):\n${out}\n${err}")
endif()
# The README's list of the keys a restart may change is the code's (src/scene/scene.cpp, restart_changeable).
if(NOT err MATCHES "a restart may change only ([^;]+);")
  message(FATAL_ERROR "the refusal does not list the keys a restart may change:\n${err}")
endif()
set(keys "${CMAKE_MATCH_1}")
file(READ ${README} readme)
string(FIND "${readme}" "${keys}" at)
if(at LESS 0)
  message(FATAL_ERROR "README.md does not list the keys a restart may change as the code does: '${keys}'")
endif()
# The hint as printed (a POSIX shell's word splitting), from the folder it was printed in.
separate_arguments(hint_args UNIX_COMMAND "${hint}")
execute_process(COMMAND ${hint_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the printed restart command failed (${rc}): ${hint}\n${out}\n${err}")
endif()
if(NOT out MATCHES "continued from step 150 \\(t = 0\\.075 s\\) of [^\n]*/checkpoint\\.h5; this run: steps 151 to 300\n")
  message(FATAL_ERROR "the restarted run does not say where it continued from:\n${out}")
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
