# plot_path_python.cmake: tools/plot_run.py as a user types it, `python3 tools/plot_run.py OUT`
# and `tools/plot_run.py OUT`, where the python3 first on PATH lacks numpy, matplotlib and h5py
# (a pyenv or virtualenv one ahead of Debian's): the script runs itself again with the system
# interpreter that has them and plots. Such a python3 is simulated (SYSTEM_PYTHON -S, which does
# not see dist-packages) so the test means the same on every machine; the real first python3 on
# PATH is tried too. Where no interpreter can plot, the refusal (exit code 3) names the
# interpreters and what they lack, and advises no apt-get for SYSTEM_PYTHON's packages.
# Invoked by CTest with -DSCRIPT=tools/plot_run.py -DRUN_OUT=<a run's output> -DWORK=<scratch>
# -DSYSTEM_PYTHON=/usr/bin/python3; prints "plot_path_python: skipped" where SYSTEM_PYTHON cannot plot.
execute_process(COMMAND ${SYSTEM_PYTHON} -c "import numpy, matplotlib, h5py" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(STATUS "plot_path_python: skipped: ${SYSTEM_PYTHON} has no numpy, matplotlib or h5py")
  return()
endif()
if(NOT EXISTS ${RUN_OUT}/summary.json)
  message(FATAL_ERROR "no summary.json in ${RUN_OUT}: cli.small_run must run first")
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/bin)
# the python3 without the modules, first on PATH
file(WRITE ${WORK}/bin/python3 "#!/bin/sh\nexec ${SYSTEM_PYTHON} -S \"$@\"\n")
execute_process(COMMAND chmod +x ${WORK}/bin/python3)
set(path "${WORK}/bin:$ENV{PATH}")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PATH=${path} python3 -c "import numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(rc EQUAL 0)
  message(FATAL_ERROR "the simulated python3 (${SYSTEM_PYTHON} -S) imports numpy: the test would test nothing")
endif()

# Runs `command...` with PATH (and env) set; checks exit code `want_rc` and that stderr matches `re`.
function(expect name want_rc re)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PATH=${path} MPLBACKEND=Agg ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL want_rc OR NOT err MATCHES "${re}")
    message(FATAL_ERROR "${name}: exit code ${rc} (expected ${want_rc}), stderr should match '${re}'\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  message(STATUS "${name}: exit code ${rc} as expected")
  set(err "${err}" PARENT_SCOPE)
endfunction()
function(expect_plots dir)
  foreach(png vz_profiles.png snapshot_side_view.png)   # the side view needs h5py
    if(NOT EXISTS ${dir}/${png})
      message(FATAL_ERROR "${dir}/${png} was not written")
    endif()
  endforeach()
endfunction()

set(again "running with ${SYSTEM_PYTHON}, which has them")
expect("python3 tools/plot_run.py" 0 "${again}" python3 ${SCRIPT} ${RUN_OUT} --out ${WORK}/typed)
expect_plots(${WORK}/typed)
expect("tools/plot_run.py" 0 "${again}" ${SCRIPT} ${RUN_OUT} --out ${WORK}/shebang)
expect_plots(${WORK}/shebang)

# the python3 first on the real PATH (this machine: pyenv's, without the modules), whatever it has
execute_process(COMMAND sh -c "command -v python3" OUTPUT_VARIABLE first OUTPUT_STRIP_TRAILING_WHITESPACE)
if(first)
  set(path "$ENV{PATH}")
  expect("${first} tools/plot_run.py" 0 "" python3 ${SCRIPT} ${RUN_OUT} --out ${WORK}/first)
  expect_plots(${WORK}/first)
  set(path "${WORK}/bin:$ENV{PATH}")
endif()

# no interpreter that can plot: exit code 3, what each lacks, and no apt-get advice for packages
# that are installed (none is advised here: neither interpreter is Debian's /usr/bin/python3)
expect("no system python" 3 "has no numpy, matplotlib, and there is no ${WORK}/none to run it with"
       ${CMAKE_COMMAND} -E env SPOUTFLOW_PLOT_PYTHON=${WORK}/none python3 ${SCRIPT} ${RUN_OUT} --out ${WORK}/none-out)
expect("a system python without the modules" 3 "and ${WORK}/bin/python3 has no numpy, matplotlib, h5py either"
       ${CMAKE_COMMAND} -E env SPOUTFLOW_PLOT_PYTHON=${WORK}/bin/python3 python3 ${SCRIPT} ${RUN_OUT} --out ${WORK}/none-out)
if(err MATCHES "apt-get")
  message(FATAL_ERROR "apt-get advised for an interpreter that is not Debian's:\n${err}")
endif()
