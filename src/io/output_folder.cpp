// output_folder.cpp: which files of an output folder are a run's, and the removal of those an
// earlier run left that the latest one did not write.
#include "output_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "io_error.hpp"
#include "snapshot.hpp"

namespace spoutflow {

namespace fs = std::filesystem;

namespace {

// The fixed names: summary.json and the tables (main.cpp, summary.cpp's statistics_tables), the
// XDMF indexes (SnapshotSeries), the gas field a lattice run starts from and the checkpoint
// (simulation_run.hpp). Snapshots are named by step (snapshot_file).
constexpr const char* fixed_names[] = {
    "summary.json",       "impacts.csv",        "zones.csv",      "vz_histogram.csv",        "profile_height.csv",
    "profile_radius.csv", "concentration.csv",  "cycle_time.csv", "passes_per_particle.csv", "residence_time.csv",
    "circulation.csv",    "timeseries.csv",     "particles.xdmf", "gas.xdmf",                "gas_field.h5",
    "gas_field.xdmf",     "checkpoint.h5"};

// The regular files of `folder` (not links, not folders), as `prefix` + their name.
std::vector<std::string> files_in(const fs::path& folder, const std::string& prefix) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (it->symlink_status(type_ec).type() == fs::file_type::regular)
      out.push_back(prefix + it->path().filename().string());
  }
  return out;
}

// Whether the rule removes `name`: a run output this run did not write, and for a continued run
// only a snapshot after the step it continued from.
bool is_earlier(const std::string& name, const std::set<std::string>& written, std::int64_t kept_through_step) {
  if (!is_run_output(name) || written.count(name)) return false;
  if (kept_through_step <= 0) return true;
  const std::optional<std::int64_t> step = snapshot_step(name);
  return step && *step > kept_through_step;
}

}  // namespace

bool is_run_output(const std::string& name) {
  for (const char* f : fixed_names)
    if (name == f) return true;
  return snapshot_step(name).has_value();
}

std::vector<std::string> run_output_names() {
  std::vector<std::string> out(std::begin(fixed_names), std::end(fixed_names));
  for (const char* kind : {"particles", "gas"}) out.push_back(std::string("snapshots/") + kind + "_<step>.h5");
  return out;
}

bool holds_checkpoint(const std::string& dir, const std::string& checkpoint) {
  const fs::path parent = fs::path(checkpoint).parent_path();
  std::error_code ec;
  return fs::equivalent(dir, parent.empty() ? fs::path(".") : parent, ec) && !ec;
}

std::vector<std::string> remove_earlier_outputs(const std::string& dir, const std::vector<std::string>& written,
                                                std::int64_t kept_through_step) {
  const std::set<std::string> ours(written.begin(), written.end());
  std::vector<std::string> names = files_in(dir, "");
  for (std::string& s : files_in(fs::path(dir) / "snapshots", "snapshots/")) names.push_back(std::move(s));
  std::vector<std::string> removed;
  for (const std::string& name : names) {
    if (!is_earlier(name, ours, kept_through_step)) continue;
    std::error_code ec;
    fs::remove(fs::path(dir) / name, ec);
    if (ec) throw IoError((fs::path(dir) / name).string() + ": cannot remove this file of an earlier run: " + ec.message());
    removed.push_back(name);
  }
  const bool from_snapshots = std::any_of(removed.begin(), removed.end(), [](const std::string& n) {
    return n.rfind("snapshots/", 0) == 0;
  });
  std::error_code ec;
  if (from_snapshots && fs::is_empty(fs::path(dir) / "snapshots", ec)) fs::remove(fs::path(dir) / "snapshots", ec);
  std::sort(removed.begin(), removed.end());
  return removed;
}

std::string removed_note(const std::string& dir, const std::vector<std::string>& removed) {
  if (removed.empty()) return "";
  constexpr std::size_t shown = 3;   // enough to see which kind of files went
  std::string out = "removed " + std::to_string(removed.size()) + (removed.size() == 1 ? " file" : " files") +
                    " of an earlier run from " + dir + ": ";
  for (std::size_t i = 0; i < removed.size() && i < shown; ++i) out += (i ? ", " : "") + removed[i];
  if (removed.size() > shown) out += " and " + std::to_string(removed.size() - shown) + " more";
  return out;
}

}  // namespace spoutflow
