// summary.hpp: a run's results as summary.json (written atomically) and as the short table
// the CLI prints.
#pragma once
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "io_error.hpp"
#include "simulation.hpp"

namespace spoutflow {

std::string summary_json(const RunResult& r);
std::string impacts_csv(const RunResult& r);   // one row per wall, units in the column names
std::string zones_csv(const RunResult& r);     // one row per zone
// The tables of the run statistics (kernels/run_statistics.hpp): (file name, CSV text) pairs:
// vz_histogram.csv, profile_height.csv, profile_radius.csv, concentration.csv, cycle_time.csv,
// residence_time.csv, circulation.csv. Units are in the column names.
std::vector<std::pair<std::string, std::string>> statistics_tables(const RunResult& r);
void print_summary(const RunResult& r, std::ostream& os);

// `spoutflow compare`: one row per wall model.
std::string compare_table(const std::vector<std::string>& models, const std::vector<RunResult>& results);
std::string compare_csv(const std::vector<std::string>& models, const std::vector<RunResult>& results);

// Creates `dir` (and parents) and proves it writable; throws IoError naming the folder. Removes
// the temporary files killed runs left in it and in its snapshots/ (reported on stderr).
void prepare_output_dir(const std::string& dir);
// Writes `text` to `path` through a temporary file in the same folder and a rename, so an
// interrupted or failed write never leaves a truncated file or destroys the previous one; the
// file and the rename are synced to disk (atomic_file.hpp).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace spoutflow
