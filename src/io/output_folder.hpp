// output_folder.hpp: the rule that keeps two runs' files from mixing in one output folder. A
// run writes over the files of an earlier run of the same names; what the earlier run wrote and
// this one did not (later snapshots, a checkpoint, a table of statistics now off) would stay
// beside the new results and read as theirs. So once a run has written all its outputs, the
// files of the folder with spoutflow's output names that this run did not write are removed;
// a run that fails before that leaves the earlier results where they were. Files of other
// names, and folders other than snapshots/, are never touched.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace spoutflow {

// Whether `name` (relative to an output folder: "zones.csv", "snapshots/gas_000100.h5") is a
// file a run writes there. compare.csv is not: `spoutflow compare` owns it, rewrites it each
// time, and a run into the same folder leaves it alone.
bool is_run_output(const std::string& name);

// The names is_run_output() accepts, for the documentation ("snapshots/particles_<step>.h5").
std::vector<std::string> run_output_names();

// Whether `dir` is the folder that holds `checkpoint`: a restart there continues that run's
// files; a restart into another folder starts a series of its own there.
bool holds_checkpoint(const std::string& dir, const std::string& checkpoint);

// Removes from `dir` (and its snapshots/) the run outputs that are not in `written` (names
// relative to dir), and snapshots/ itself when that leaves it empty. A run that continued the
// folder's run from step kept_through_step > 0 removes only the snapshots after that step: the
// checkpoint and the snapshots up to it are the earlier part of the same run. Returns the names
// removed, sorted; throws IoError naming a file that cannot be removed.
std::vector<std::string> remove_earlier_outputs(const std::string& dir, const std::vector<std::string>& written,
                                                std::int64_t kept_through_step);

// One line for the user: "removed 12 files of an earlier run from DIR: a, b, c and 9 more"
// ("" when nothing was removed).
std::string removed_note(const std::string& dir, const std::vector<std::string>& removed);

}  // namespace spoutflow
