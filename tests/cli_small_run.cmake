# cli_small_run.cmake: the CLI end to end on a small flagship run: exit code 0, a summary.json,
# particles moving up in the draft tube, and the same statistics on 1 and 2 threads.
# Invoked by CTest with -DCLI=... -DSCENE=... -DOUT=...
foreach(threads 1 2)
  execute_process(COMMAND ${CLI} run ${SCENE} --particles 3000 --time 0.6 --warmup 0.3 --threads ${threads} --quiet
                          --out ${OUT}/t${threads}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "spoutflow run with ${threads} threads failed (${rc}):\n${out}\n${err}")
  endif()
  if(NOT EXISTS ${OUT}/t${threads}/summary.json)
    message(FATAL_ERROR "no summary.json in ${OUT}/t${threads}")
  endif()
  file(READ ${OUT}/t${threads}/summary.json json${threads})
  # drop the lines that legitimately differ: timing, throughput and thread count
  string(REGEX REPLACE "\"(wall_clock_s|particle_steps_per_s|threads)\": [^,\n]*,?" "" stats${threads} "${json${threads}}")
endforeach()
if(NOT stats1 STREQUAL stats2)
  message(FATAL_ERROR "statistics differ between 1 and 2 threads:\n--- 1 thread\n${stats1}\n--- 2 threads\n${stats2}")
endif()
string(JSON tube_vz GET "${json2}" zones draft_tube mean_vz_m_per_s)
string(JSON ann_vz GET "${json2}" zones annulus mean_vz_m_per_s)
string(JSON inside GET "${json2}" wall_violations)
if(NOT tube_vz GREATER 0.1)
  message(FATAL_ERROR "particles do not rise in the draft tube: mean v_z = ${tube_vz} m/s")
endif()
if(NOT inside EQUAL 0)
  message(FATAL_ERROR "${inside} particles ended inside a wall")
endif()
message(STATUS "1 and 2 threads agree; draft tube v_z = ${tube_vz} m/s, annulus v_z = ${ann_vz} m/s")
