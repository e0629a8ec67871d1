# cli_expect.cmake: runs the CLI once and checks its exit code and its output, both: a
# PASS_REGULAR_EXPRESSION alone ignores the exit code, and WILL_FAIL passes on any non-zero one,
# a crash or an abort included.
# Invoked by CTest with -DCLI=... -DARGS=a|b|c (arguments separated by |) -DRC=<expected exit code>
# -DMATCH=<regular expression the combined stdout and stderr must match>.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${CLI} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT "${rc}" STREQUAL "${RC}")
  message(FATAL_ERROR "spoutflow ${args}: exit code ${rc}, expected ${RC}\n--- stdout\n${out}\n--- stderr\n${err}")
endif()
if(NOT "${out}${err}" MATCHES "${MATCH}")
  message(FATAL_ERROR "spoutflow ${args}: the output does not match '${MATCH}'\n--- stdout\n${out}\n--- stderr\n${err}")
endif()
message(STATUS "spoutflow ${args}: exit code ${rc}, output matches '${MATCH}'")
