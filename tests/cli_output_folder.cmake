# cli_output_folder.cmake: paths and output folders through the CLI. Paths in a scene file
# (output.dir, lattice.field_file) are relative to that file's folder from any working folder; a
# scene that extends another does not write into the base's output folder; a run into a folder
# removes the files of an earlier run that it did not overwrite, and nothing else; a restart keeps
# the snapshots up to its step and removes only later ones (src/scene/scene.cpp, src/io/output_folder.hpp).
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

# The particle snapshots in DIR and those its particles.xdmf lists must both be exactly the
# steps given (6 digits each).
function(require_snapshots dir)
  set(want "")
  foreach(step ${ARGN})
    list(APPEND want "snapshots/particles_${step}.h5")
  endforeach()
  file(GLOB on_disk RELATIVE ${dir} ${dir}/snapshots/particles_*.h5)
  list(SORT on_disk)
  if(NOT "${on_disk}" STREQUAL "${want}")
    message(FATAL_ERROR "${dir}: snapshots ${on_disk}, expected ${want}")
  endif()
  file(READ ${dir}/particles.xdmf xdmf)
  string(REGEX MATCHALL "snapshots/particles_[0-9]+\\.h5" listed "${xdmf}")
  list(REMOVE_DUPLICATES listed)
  if(NOT "${listed}" STREQUAL "${want}")
    message(FATAL_ERROR "${dir}/particles.xdmf lists ${listed}, expected ${want}")
  endif()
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

# (c) A second run with fewer steps: the first run's later snapshots go, a user's files stay.
set(small ${ANALYTIC} -n 200 --warmup 0.005 --snapshots 0.005)
run(first ${WORK} ${small} --steps 40 --out stale)
require_snapshots(${WORK}/stale 000010 000020 000030 000040)
file(WRITE ${WORK}/stale/notes.txt "mine")
file(WRITE ${WORK}/stale/snapshots/mine.txt "mine")
run(second ${WORK} ${small} --steps 20 --out stale)
require_snapshots(${WORK}/stale 000010 000020)
if(NOT second_err MATCHES "spoutflow: removed 2 files of an earlier run from stale: snapshots/particles_000030\\.h5, snapshots/particles_000040\\.h5\n")
  message(FATAL_ERROR "the second run does not say what it removed:\n${second_err}")
endif()
# A third without tracking, profiles, snapshots or checkpoint: the folder holds its files alone.
file(WRITE ${WORK}/scenes/bare.toml
     "extends = \"${ANALYTIC}\"\n[statistics]\ntracking = \"off\"\nprofiles = \"off\"\n[output]\ncheckpoint = \"none\"\n")
run(third ${WORK} scenes/bare.toml -n 200 --warmup 0.005 --steps 20 --snapshots 0 --out stale)
file(READ ${WORK}/stale/summary.json json)
set(want summary.json notes.txt snapshots/mine.txt)   # and the tables summary.json lists
string(JSON tables LENGTH "${json}" tables)
math(EXPR last "${tables} - 1")
foreach(i RANGE ${last})
  string(JSON t GET "${json}" tables ${i})
  list(APPEND want ${t})
endforeach()
list(SORT want)
file(GLOB_RECURSE left RELATIVE ${WORK}/stale ${WORK}/stale/*)
list(SORT left)
if(NOT "${left}" STREQUAL "${want}")
  message(FATAL_ERROR "after the third run ${WORK}/stale holds\n  ${left}\nexpected\n  ${want}")
endif()

# (d) Restarts from step 20 keep the snapshots up to it and remove only the later ones they do
# not write again; the index lists what is kept.
run(part1 ${WORK} ${small} --steps 20 --out restart)
file(COPY_FILE ${WORK}/restart/checkpoint.h5 ${WORK}/restart/step20.h5)
run(part2 ${WORK} ${small} --steps 40 --out restart --restart restart/step20.h5)
require_snapshots(${WORK}/restart 000010 000020 000030 000040)
run(shorter ${WORK} ${small} --steps 30 --out restart --restart restart/step20.h5)
require_snapshots(${WORK}/restart 000010 000020 000030)
if(NOT shorter_err MATCHES "removed 1 file of an earlier run from restart: snapshots/particles_000040\\.h5\n")
  message(FATAL_ERROR "the shorter restart does not say what it removed:\n${shorter_err}")
endif()
run(unsnapped ${WORK} ${ANALYTIC} -n 200 --warmup 0.005 --snapshots 0 --steps 25 --out restart --restart restart/step20.h5)
require_snapshots(${WORK}/restart 000010 000020)
require_exists(${WORK}/restart/step20.h5 ${WORK}/restart/checkpoint.h5)
message(STATUS "scene paths, output folders and restarts: as the rule says")
