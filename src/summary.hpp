// summary.hpp: a run's results as summary.json (written atomically) and as the short table
// the CLI prints.
#pragma once
#include <ostream>
#include <string>

#include "simulation.hpp"

namespace spoutflow {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string summary_json(const RunResult& r);
void print_summary(const RunResult& r, std::ostream& os);

// Creates `dir` (and parents) and proves it writable; throws IoError naming the folder.
void prepare_output_dir(const std::string& dir);
// Writes `text` to `path` through a temporary file in the same folder and a rename, so an
// interrupted or failed write never leaves a truncated file or destroys the previous one.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace spoutflow
