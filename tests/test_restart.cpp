// test_restart.cpp: a run split in two (N/2 steps, checkpoint, restart, N/2 more) ends in the
// same state, bit for bit, as the run in one piece; a restart at the end writes the outputs again,
// one past it is refused.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "checkpoint_compare.hpp"
#include "hdf5_file.hpp"
#include "scene.hpp"
#include "simulation.hpp"

using namespace spoutflow;
namespace fs = std::filesystem;

namespace {

// The flagship with the analytic gas, or (lattice) a coarse lattice gas advanced with the particles.
Scene small_flagship(const std::string& preset, const std::string& out, bool lattice = false) {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) +
                       (lattice ? "/tests/scenes/wurster_small.toml" : "/scenes/wurster_analytic.toml"));
  if (lattice) {
    s.lattice.coupling = Coupling::transient;
    s.lattice.cells_across = 12;   // the restart of the lattice state is tested, not the flow
    s.sort_interval = 7;           // and of a sorted order: the split at step 200 falls between two sorts
  }
  s.count = 1500;
  s.steps = 400;
  s.warmup = 0.05;
  s.sample_interval = 2e-3;
  s.output_dir = out;
  s.snapshot_interval = 0.05;
  s.snapshot_particles = 200;
  if (preset != "fixed") set_wall_model(s, preset);
  validate_scene(s);
  return s;
}

RunResult run(const Scene& s, const std::string& restart = "") {
  RunOptions o;
  o.quiet = true;
  o.write_outputs = true;
  o.restart_from = restart;
  return run_scene(s, o);
}

// The frames an XDMF index lists: its grids named `kind`<step>.
std::size_t frames_in(const std::string& path, const std::string& kind) {
  std::ifstream xdmf(path);
  const std::string xml((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  const std::string grid = "<Grid Name=\"" + kind;
  std::size_t frames = 0;
  for (std::size_t at = xml.find(grid); at != std::string::npos; at = xml.find(grid, at + 1)) ++frames;
  return frames;
}

}  // namespace

TEST_CASE("A run split at a checkpoint equals the run in one piece, bit for bit", "[restart]") {
  const std::string preset = GENERATE(std::string("fixed"), std::string("sommerfeld-huber"));
  const bool lattice = GENERATE(false, true);
  INFO("wall model " << preset << (lattice ? ", transient lattice gas" : ", analytic gas"));
  const fs::path root =
      fs::temp_directory_path() / ("spoutflow-test-restart-" + preset + (lattice ? "-lattice" : "-analytic"));
  fs::remove_all(root);
  const std::string whole = (root / "whole").string(), split = (root / "split").string();

  const RunResult one = run(small_flagship(preset, whole, lattice));
  Scene first = small_flagship(preset, split, lattice);
  first.steps = 200;
  const RunResult half = run(first);
  REQUIRE(half.steps == 200);
  const RunResult two = run(small_flagship(preset, split, lattice), split + "/checkpoint.h5");
  CHECK(two.restart_step == 200);

  require_same_state(whole + "/checkpoint.h5", split + "/checkpoint.h5");
  CHECK(one.impacts == two.impacts);
  CHECK(one.impacts > 100);
  CHECK(one.gas_report.zone_uz == two.gas_report.zone_uz);
  CHECK(one.samples == two.samples);
  std::int64_t sampled = 0, zone_impacts = 0;   // the comparisons below are of something
  for (int z = 0; z < 4; ++z) {
    CHECK(one.zones[z].samples == two.zones[z].samples);
    CHECK(one.zones[z].mean_vz == two.zones[z].mean_vz);
    CHECK(one.zones[z].median_vz == two.zones[z].median_vz);
    CHECK(one.zones[z].mean_e_n == two.zones[z].mean_e_n);
    CHECK(one.zones[z].angle_hist == two.zones[z].angle_hist);
    sampled += one.zones[z].samples;
    zone_impacts += one.zones[z].impacts;
  }
  CHECK(sampled > 0);
  CHECK(zone_impacts > 0);
  for (int w = 0; w < 6; ++w) CHECK(one.walls_by_id[w].angle_hist == two.walls_by_id[w].angle_hist);
  // the time series (warm-up included) continues where the first half left it
  REQUIRE(one.steady.rows.size() == two.steady.rows.size());
  for (std::size_t k = 0; k < one.steady.rows.size(); ++k) {
    CHECK(one.steady.rows[k].count == two.steady.rows[k].count);
    CHECK(one.steady.rows[k].entries == two.steady.rows[k].entries);
    CHECK(one.steady.rows[k].down == two.steady.rows[k].down);
  }
  CHECK(one.steady.transient_end == two.steady.transient_end);
  // the restarted run wrote two frames; its index holds the first half's two as well, of the
  // particles and (a transient lattice) of the gas
  CHECK(two.snapshots == 2);
  CHECK(frames_in(split + "/particles.xdmf", "particles_") == 4);
  if (lattice) CHECK(frames_in(split + "/gas.xdmf", "gas_") == 4);
  CHECK(fs::exists(split + "/snapshots/particles_000100.h5"));
  CHECK(fs::exists(split + "/snapshots/particles_000400.h5"));
}

TEST_CASE("A restart at the last step writes the run's outputs again, and past it is refused, naming the remedy",
          "[restart]") {
  const fs::path root = fs::temp_directory_path() / "spoutflow-test-restart-end";
  fs::remove_all(root);
  Scene s = small_flagship("fixed", root.string());
  s.steps = 50;
  s.warmup = 0.01;
  const RunResult whole = run(s);
  const fs::path last_frame = root / "snapshots/particles_000050.h5";
  REQUIRE(fs::exists(last_frame));
  const auto written = fs::last_write_time(last_frame);
  // the final checkpoint of a run killed before its tables: a restart runs no step and reports
  // the whole run's statistics from it
  const RunResult again = run(s, root.string() + "/checkpoint.h5");
  CHECK(again.restart_step == 50);
  CHECK(again.impacts == whole.impacts);
  CHECK(whole.impacts > 0);
  CHECK(again.samples == whole.samples);
  for (int z = 0; z < 4; ++z) {
    CHECK(again.zones[z].samples == whole.zones[z].samples);
    CHECK(again.zones[z].mean_vz == whole.zones[z].mean_vz);
  }
  CHECK(again.snapshots == 0);
  REQUIRE(fs::exists(last_frame));   // the first run's frame at the checkpoint's step, kept as it was
  CHECK(fs::last_write_time(last_frame) == written);
  s.steps = 40;
  try {
    run(s, root.string() + "/checkpoint.h5");
    FAIL("restart past the end was accepted");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()).find("is at step 50") != std::string::npos);
    CHECK(std::string(e.what()).find("give a longer --time or --steps") != std::string::npos);
  }
}
