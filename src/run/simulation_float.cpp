// simulation_float.cpp: every physics combination of a float run (simulation_run.hpp).
#include "simulation_run.hpp"

namespace spoutflow {

RunResult run_float(const Scene& s, const RunOptions& o) { return run_precision<float>(s, o); }

}  // namespace spoutflow
