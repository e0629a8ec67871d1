// test_output_folder.cpp: which files of an output folder are a run's, and the removal of those
// an earlier run left (src/io/output_folder.hpp): only spoutflow's names, only what the latest run
// did not write, only later snapshots after a restart. tests/cli_output_folder.cmake runs the
// same through the CLI.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "output_folder.hpp"
#include "snapshot.hpp"
#include "summary.hpp"

using namespace spoutflow;
namespace fs = std::filesystem;

namespace {

// A fresh folder holding `files` (names relative to it), each with its own name as contents.
fs::path folder_with(const std::string& name, const std::vector<std::string>& files) {
  const fs::path dir = fs::temp_directory_path() / ("spoutflow-test-output-" + name);
  fs::remove_all(dir);
  for (const std::string& f : files) {
    fs::create_directories((dir / f).parent_path());
    std::ofstream(dir / f) << f;
  }
  return dir;
}

// The regular files under `dir`, relative to it.
std::set<std::string> files_under(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

// What a user or another tool keeps in an output folder: never touched.
const std::vector<std::string> foreign = {"notes.txt", "compare.csv", "snapshots/mine.h5", "snapshots/particles_12.h5.bak",
                                          "plots/summary.json", "fixed/checkpoint.h5"};

}  // namespace

TEST_CASE("Output folder: spoutflow's output names, and only those", "[output]") {
  for (const char* name : {"summary.json", "zones.csv", "impacts.csv", "timeseries.csv", "passes_per_particle.csv",
                           "particles.xdmf", "gas.xdmf", "gas_field.h5", "gas_field.xdmf", "checkpoint.h5",
                           "snapshots/particles_000100.h5", "snapshots/gas_1234567.h5"}) {
    INFO(name);
    CHECK(is_run_output(name));
  }
  for (const std::string& name : foreign) {
    INFO(name);
    CHECK_FALSE(is_run_output(name));
  }
  for (const char* name : {"snapshots/particles_.h5", "snapshots/particles_01x.h5", "particles_000100.h5",
                           "snapshots/particles_000100.h5.tmp.42", "snapshots/gas_0000000000000000001.h5"}) {
    INFO(name);
    CHECK_FALSE(is_run_output(name));
  }
  CHECK(snapshot_step(snapshot_file("particles", 4000)) == 4000);
  CHECK(snapshot_step(snapshot_file("gas", 7)) == 7);

  // Every table a run can write is among the names: a run with every statistic present.
  RunResult r;
  r.profiles.sampled = true;
  r.circulation.tracked = true;
  r.steady.rows.resize(1);
  std::set<std::string> tables = {"summary.json", "impacts.csv", "zones.csv"};
  for (const auto& t : statistics_tables(r)) tables.insert(t.first);
  CHECK(tables.size() == 12);
  for (const std::string& t : tables) {
    INFO(t);
    CHECK(is_run_output(t));
  }
}

TEST_CASE("Output folder: a fresh run removes the earlier run's files it did not write, nothing else", "[output]") {
  std::vector<std::string> all = {"summary.json", "zones.csv", "cycle_time.csv", "checkpoint.h5", "gas_field.h5",
                                  "particles.xdmf", "snapshots/particles_000010.h5", "snapshots/particles_000020.h5",
                                  "snapshots/gas_000020.h5"};
  all.insert(all.end(), foreign.begin(), foreign.end());
  const fs::path dir = folder_with("fresh", all);
  const std::vector<std::string> written = {"summary.json", "zones.csv", "particles.xdmf", "snapshots/particles_000010.h5"};
  const std::vector<std::string> removed = remove_earlier_outputs(dir.string(), written, 0);
  CHECK(removed == std::vector<std::string>{"checkpoint.h5", "cycle_time.csv", "gas_field.h5", "snapshots/gas_000020.h5",
                                            "snapshots/particles_000020.h5"});
  std::set<std::string> left(written.begin(), written.end());
  left.insert(foreign.begin(), foreign.end());
  CHECK(files_under(dir) == left);
  CHECK(removed_note("out", removed) ==
        "removed 5 files of an earlier run from out: checkpoint.h5, cycle_time.csv, gas_field.h5 and 2 more");
  CHECK(removed_note("out", {"checkpoint.h5"}) == "removed 1 file of an earlier run from out: checkpoint.h5");
  CHECK(removed_note("out", {}).empty());
  // Nothing more to remove: the same run again removes nothing.
  CHECK(remove_earlier_outputs(dir.string(), written, 0).empty());
  fs::remove_all(dir);
}

TEST_CASE("Output folder: a restart keeps the checkpoint and the snapshots up to its step", "[output]") {
  const fs::path dir = folder_with("restart", {"summary.json", "timeseries.csv", "checkpoint.h5", "gas_field.h5",
                                               "snapshots/particles_000010.h5", "snapshots/particles_000020.h5",
                                               "snapshots/particles_000030.h5", "snapshots/gas_000040.h5", "notes.txt"});
  // Continued from step 20 up to 30, with snapshots every 10 steps and no checkpoint of its own.
  const std::vector<std::string> written = {"summary.json", "snapshots/particles_000030.h5"};
  CHECK(remove_earlier_outputs(dir.string(), written, 20) == std::vector<std::string>{"snapshots/gas_000040.h5"});
  CHECK(files_under(dir) == std::set<std::string>{"summary.json", "timeseries.csv", "checkpoint.h5", "gas_field.h5",
                                                  "snapshots/particles_000010.h5", "snapshots/particles_000020.h5",
                                                  "snapshots/particles_000030.h5", "notes.txt"});
  fs::remove_all(dir);
}

TEST_CASE("Output folder: snapshots/ goes when its last file does, and stays with a file of the user's", "[output]") {
  const fs::path dir = folder_with("snapshots", {"summary.json", "snapshots/particles_000010.h5"});
  CHECK(remove_earlier_outputs(dir.string(), {"summary.json"}, 0).size() == 1);
  CHECK_FALSE(fs::exists(dir / "snapshots"));

  const fs::path mine = folder_with("snapshots-mine", {"snapshots/particles_000010.h5", "snapshots/mine.txt"});
  CHECK(remove_earlier_outputs(mine.string(), {"summary.json"}, 0).size() == 1);
  CHECK(files_under(mine) == std::set<std::string>{"snapshots/mine.txt"});
  fs::remove_all(dir);
  fs::remove_all(mine);
}

TEST_CASE("Output folder: a restart continues the folder that holds its checkpoint", "[output]") {
  const fs::path dir = folder_with("holds", {"checkpoint.h5", "other/checkpoint.h5"});
  CHECK(holds_checkpoint(dir.string(), (dir / "checkpoint.h5").string()));
  CHECK(holds_checkpoint((dir / "other" / "..").string(), (dir / "checkpoint.h5").string()));
  CHECK_FALSE(holds_checkpoint(dir.string(), (dir / "other" / "checkpoint.h5").string()));
  CHECK_FALSE(holds_checkpoint((dir / "missing").string(), (dir / "checkpoint.h5").string()));
  fs::remove_all(dir);
}
