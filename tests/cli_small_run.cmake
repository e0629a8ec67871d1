# cli_small_run.cmake: the CLI end to end on a small flagship run: exit code 0, a summary.json,
# particles moving up in the draft tube and circulating through it, the tube and annulus
# velocities within a band of a reference run (a wrong gravity or drag falls outside), and the same statistics
# (summary.json and every CSV table) on 1 and 2 threads.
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
  string(REGEX REPLACE "\"(wall_clock_s|statistics_wall_clock_s|sort_wall_clock_s|particle_steps_per_s|threads|spinup_wall_s|spinup_mlups)\": [^,\n]*,?" "" stats${threads} "${json${threads}}")
endforeach()
if(NOT stats1 STREQUAL stats2)
  message(FATAL_ERROR "statistics differ between 1 and 2 threads:\n--- 1 thread\n${stats1}\n--- 2 threads\n${stats2}")
endif()
# Every table of the statistics exists and is the same on 1 and 2 threads.
foreach(table zones impacts vz_histogram profile_height profile_radius concentration cycle_time residence_time circulation
              timeseries)
  if(NOT EXISTS ${OUT}/t1/${table}.csv)
    message(FATAL_ERROR "no ${table}.csv in ${OUT}/t1")
  endif()
  file(READ ${OUT}/t1/${table}.csv csv1)
  file(READ ${OUT}/t2/${table}.csv csv2)
  if(NOT csv1 STREQUAL csv2)
    message(FATAL_ERROR "${table}.csv differs between 1 and 2 threads")
  endif()
endforeach()
string(JSON rate GET "${json2}" circulation circulation_rate_particles_per_s)
string(JSON passes GET "${json2}" circulation residence_time_tube count)
if(NOT rate GREATER 0 OR NOT passes GREATER 0)
  message(FATAL_ERROR "no circulation through the draft tube recorded: rate ${rate} 1/s, ${passes} passes")
endif()
string(JSON tube_vz GET "${json2}" zones draft_tube mean_vz_m_per_s)
string(JSON ann_vz GET "${json2}" zones annulus mean_vz_m_per_s)
string(JSON inside GET "${json2}" wall_violations)
if(NOT tube_vz GREATER 0.1)
  message(FATAL_ERROR "particles do not rise in the draft tube: mean v_z = ${tube_vz} m/s")
endif()
# The physics, against a reference run of this scene (seed 2026, 3000 cores, 0.6 s measured from
# 0.3 s; 2026-12-17): draft tube v_z = 4.081 m/s, annulus v_z = -0.4068 m/s. The same run with
# seed 1 gives 4.194 and -0.3922 (+2.8 %, -3.6 %): another compiler's round-off can only make
# another realisation of the same statistics, so the bands are 2-5 times that spread, +-8 % and
# +-20 %. Half the gravity gives 3.606 and -0.2379 (-11.6 %, -41 %), outside both; a wrong drag
# moves the cores' slip velocity (6.8 m/s terminal) by more.
if(tube_vz LESS 3.75 OR tube_vz GREATER 4.41)
  message(FATAL_ERROR "draft tube v_z = ${tube_vz} m/s, outside 4.08 m/s +- 8 % of the reference run")
endif()
if(ann_vz LESS -0.49 OR ann_vz GREATER -0.33)
  message(FATAL_ERROR "annulus v_z = ${ann_vz} m/s, outside -0.407 m/s +- 20 % of the reference run")
endif()
if(NOT inside EQUAL 0)
  message(FATAL_ERROR "${inside} particles ended inside a wall")
endif()
message(STATUS "1 and 2 threads agree; draft tube v_z = ${tube_vz} m/s, annulus v_z = ${ann_vz} m/s")
