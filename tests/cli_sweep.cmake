# cli_sweep.cmake: `spoutflow sweep` end to end on the small lattice scene: two members that
# differ only in a wall's e_n share the gas field the first one solved, and the second member's
# tables are identical, byte for byte, to `spoutflow run` of the same scene with that key set
# alone (which solves the field itself); sweep.csv has one row per member with the key's value;
# a bad swept value is refused before anything runs.
# Invoked by CTest with -DCLI=... -DSCENE=... -DOUT=...
file(REMOVE_RECURSE ${OUT})
set(common ${SCENE} --particles 600 --time 0.3 --warmup 0.15 --threads 2 --quiet)
execute_process(COMMAND ${CLI} sweep ${common} --set walls.vessel.e_n=0.5,0.9 --out ${OUT}/sweep
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "spoutflow sweep failed (${rc}):\n${out}\n${err}")
endif()
if(NOT out MATCHES "one gas field, solved by member_0")
  message(FATAL_ERROR "the members did not share the gas field:\n${out}")
endif()
execute_process(COMMAND ${CLI} run ${common} --set walls.vessel.e_n=0.9 --out ${OUT}/alone
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "spoutflow run --set failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${OUT}/sweep/sweep/member_1/summary.json member)
if(NOT member MATCHES "\"field_file\": \"[^\"]*member_0/gas_field.h5\"")
  message(FATAL_ERROR "member_1 did not read member_0's gas field:\n${member}")
endif()
foreach(table zones impacts vz_histogram profile_height profile_radius concentration cycle_time residence_time circulation
              timeseries passes_per_particle)
  file(READ ${OUT}/sweep/sweep/member_1/${table}.csv a)
  file(READ ${OUT}/alone/${table}.csv b)
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${table}.csv of sweep member_1 differs from the same scene run alone:\n--- sweep\n${a}\n--- alone\n${b}")
  endif()
endforeach()
file(STRINGS ${OUT}/sweep/sweep/sweep.csv rows)
list(LENGTH rows n)
list(GET rows 0 head)
list(GET rows 2 second)
if(NOT n EQUAL 3 OR NOT head MATCHES "^member,folder,walls.vessel.e_n,draft_tube_share," OR NOT second MATCHES "^1,member_1,0.9,")
  message(FATAL_ERROR "sweep.csv: expected a header and two members (e_n 0.5, 0.9):\n${rows}")
endif()
# The members' e_n reached the vessel wall: its impacts applied 0.5 and 0.9.
file(READ ${OUT}/sweep/sweep/sweep.json json)
foreach(k 0 1)
  string(JSON en GET "${json}" members ${k} set walls.vessel.e_n)
  file(READ ${OUT}/sweep/sweep/member_${k}/summary.json s)
  string(JSON applied GET "${s}" walls vessel mean_e_n)
  if(NOT applied EQUAL en)
    message(FATAL_ERROR "member_${k}: e_n ${en} swept, the vessel applied ${applied}")
  endif()
endforeach()
# A value out of range in the last member fails before the first member runs.
execute_process(COMMAND ${CLI} sweep ${common} --set walls.vessel.e_n=0.5,1.5 --out ${OUT}/bad
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--set: walls.vessel.e_n = 1.5: must be >= 0 and <= 1" OR EXISTS ${OUT}/bad/sweep/member_0/summary.json)
  message(FATAL_ERROR "a bad swept value: expected exit 2 naming the key before any member ran, got ${rc}:\n${err}")
endif()
