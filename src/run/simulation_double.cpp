// simulation_double.cpp: every physics combination of a double run (simulation_run.hpp).
#include "simulation_run.hpp"

namespace spoutflow {

RunResult run_double(const Scene& s, const RunOptions& o) { return run_precision<double>(s, o); }

}  // namespace spoutflow
