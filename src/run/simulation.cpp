// simulation.cpp: run_scene, the checks every run passes before it starts, and the choice of
// precision (each precision's instantiations live in their own translation unit).
#include "simulation.hpp"

#include "scene_setup.hpp"
#include "summary.hpp"

namespace spoutflow {

RunResult run_float(const Scene& s, const RunOptions& o);    // simulation_float.cpp
RunResult run_double(const Scene& s, const RunOptions& o);   // simulation_double.cpp

RunResult run_scene(const Scene& s, const RunOptions& opts) {
  check_runnable(s);   // what `spoutflow validate` checks: refused before anything runs
  if (opts.write_outputs) prepare_output_dir(s.output_dir);
  return s.precision == Precision::float32 ? run_float(s, opts) : run_double(s, opts);
}

}  // namespace spoutflow
