# cli_output_folder.cmake: paths and output folders through the CLI. Paths in a scene file
# (output.dir, lattice.field_file) are relative to that file's folder from any working folder; a
# scene that extends another does not write into the base's output folder (src/scene.cpp).
# Invoked by CTest with -DCLI=... -DANALYTIC=<scenes/wurster_analytic.toml> -DLATTICE=<tests/scenes/wurster_small.toml>
# -DWORK=<a scratch folder>.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/scenes/reuse ${WORK}/elsewhere)

# run(NAME WHERE ARGS...): `spoutflow run ARGS` in the working folder WHERE must succeed; its
# stderr is left in NAME_err.
function(run name where)
  execute_process(COMMAND ${CLI} run ${ARGN} --threads 2 --quiet WORKING_DIRECTORY ${where}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: spoutflow run ${ARGN} (in ${where}) failed (${rc}):\n${out}\n${err}")
  endif()
  set(${name}_err "${err}" PARENT_SCOPE)
endfunction()

function(require_exists)
  foreach(f ${ARGN})
    if(NOT EXISTS ${f})
      message(FATAL_ERROR "${f} is missing")
    endif()
  endforeach()
endfunction()

function(require_gone)
  foreach(f ${ARGN})
    if(EXISTS ${f})
      message(FATAL_ERROR "${f} is still there")
    endif()
  endforeach()
endfunction()

# (a) A scene's relative paths are relative to its folder, run from another working folder.
# (a coarse lattice and a short spin-up: the field's path is tested, not the flow)
file(WRITE ${WORK}/scenes/solve.toml "extends = \"${LATTICE}\"\n[lattice]\ncells_across = 12\nspinup_time = 0.002\n"
                                     "average_time = 0.001\n[output]\ndir = \"solved\"\n")
file(WRITE ${WORK}/scenes/reuse/reuse.toml
     "extends = \"../solve.toml\"\n[lattice]\nfield_file = \"../solved/gas_field.h5\"\n[output]\ndir = \"out\"\n")
set(tiny -n 200 --steps 4 --warmup 0.001)
run(solve ${WORK}/elsewhere ../scenes/solve.toml ${tiny})
require_exists(${WORK}/scenes/solved/summary.json ${WORK}/scenes/solved/gas_field.h5)
require_gone(${WORK}/elsewhere/solved)
run(reuse ${WORK}/elsewhere ../scenes/reuse/reuse.toml ${tiny})
file(READ ${WORK}/scenes/reuse/out/summary.json reused)
if(NOT reused MATCHES "\"field_file\": \"\\.\\./scenes/solved/gas_field\\.h5\"")
  message(FATAL_ERROR "the reused field is not the one beside the scene:\n${reused}")
endif()

# (b) A scene that extends reuse.toml and sets no output.dir writes into spoutflow-out/<its name>
# in the working folder, not into reuse.toml's folder.
file(WRITE ${WORK}/scenes/variant.toml "extends = \"reuse/reuse.toml\"\n[run]\nseed = 3\n")
run(variant ${WORK}/elsewhere ../scenes/variant.toml ${tiny})
require_exists(${WORK}/elsewhere/spoutflow-out/variant/summary.json)
file(READ ${WORK}/scenes/reuse/out/summary.json after)
if(NOT after STREQUAL reused)
  message(FATAL_ERROR "the variant wrote into its base's output folder ${WORK}/scenes/reuse/out")
endif()

message(STATUS "scene paths: relative to the scene file, output.dir not passed on by extends")
