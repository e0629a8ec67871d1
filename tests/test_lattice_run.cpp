// test_lattice_run.cpp: the lattice gas in whole runs: the frozen field saved and reused gives
// the same particles, transient and two-way coupling run and differ, unstable or mismatched
// setups are refused before anything runs, the frozen field's averaging window and its error.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "scene.hpp"
#include "simulation.hpp"
#include "snapshot.hpp"
#include "summary.hpp"

using namespace spoutflow;
namespace fs = std::filesystem;

namespace {

Scene small(const std::string& out) {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/tests/scenes/wurster_small.toml");
  s.lattice.cells_across = 16;   // coarser than the CLI test's 24: these tests check mechanics, not the flow
  s.count = 2000;
  s.steps = 300;
  s.warmup = 0.05;
  s.output_dir = out;
  s.snapshot_interval = 0.0;
  validate_scene(s);
  return s;
}

RunResult run(const Scene& s) {
  RunOptions o;
  o.quiet = true;
  o.write_outputs = true;
  return run_scene(s, o);
}

std::string summary_text(const RunResult& r) {
  std::ostringstream os;
  print_summary(r, os);
  return os.str();
}

std::string refusal(const Scene& s) {
  try {
    run(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("A frozen lattice field, saved and reused, gives the particles the same gas", "[lattice][run]") {
  const fs::path root = fs::temp_directory_path() / "spoutflow-test-lattice-run";
  fs::remove_all(root);
  const Scene solved = small((root / "solved").string());
  const RunResult a = run(solved);
  CHECK(a.gas_report.lattice);
  CHECK(a.gas_report.spinup_steps > 0);
  CHECK(a.errors == 0);
  CHECK(a.wall_violations == 0);
  // the jet: gas rises in the draft tube far faster than in the annulus
  CHECK(a.gas_report.zone_uz[zone_tube] > 2.0);
  CHECK(std::abs(a.gas_report.zone_uz[zone_annulus]) < 1.0);
  REQUIRE(fs::exists(root / "solved" / "gas_field.h5"));

  Scene reused = small((root / "reused").string());
  reused.lattice.field_file = (root / "solved" / "gas_field.h5").string();
  const RunResult b = run(reused);
  CHECK(b.gas_report.spinup_steps == 0);
  CHECK(b.gas_report.field_from == reused.lattice.field_file);
  CHECK(b.gas_report.zone_uz == a.gas_report.zone_uz);
  CHECK(b.impacts == a.impacts);
  CHECK(a.impacts > 0);
  // The particles' statistics compared where there are some: in 300 steps the cores (injected
  // in the annulus) reach the gap but not yet the tube or the fountain, whose zones are empty
  // (and would compare 0 == 0).
  for (const int z : {int(zone_annulus), int(zone_gap)}) {
    INFO("zone " << zone_name(z));
    REQUIRE(a.zones[z].samples > 1000);
    CHECK(b.zones[z].samples == a.zones[z].samples);
    CHECK(b.zones[z].mean_vz == a.zones[z].mean_vz);
    CHECK(b.zones[z].median_vz == a.zones[z].median_vz);
    CHECK(b.zones[z].std_vz == a.zones[z].std_vz);
  }
  for (int z = 0; z < num_zones; ++z) CHECK(a.gas_report.zone_uz[z] != 0.0);   // the gas fills every zone

  SECTION("a field from another lattice is refused, naming the key") {
    Scene other = reused;
    other.lattice.cells_across = 18;
    const std::string m = refusal(other);
    CHECK(m.find("lattice.field_file") != std::string::npos);
    CHECK(m.find("a 18x18x66 field") != std::string::npos);             // the file's lattice (16 cells + layers)
    CHECK(m.find("this scene's lattice is 20x20") != std::string::npos);   // and this scene's (18 cells)
  }
}

TEST_CASE("Transient and two-way coupling advance the gas with the particles", "[lattice][run]") {
  const fs::path root = fs::temp_directory_path() / "spoutflow-test-lattice-coupling";
  fs::remove_all(root);
  Scene t = small((root / "transient").string());
  t.lattice.coupling = Coupling::transient;
  Scene w = small((root / "two-way").string());
  w.lattice.coupling = Coupling::two_way;
  w.count = 20000;   // enough particles to matter to the gas
  t.count = 20000;
  // and the same two-way run with the cores started in the tube (the transient gas does not
  // depend on the particles, so t is the reference of both)
  Scene wt = w;
  wt.output_dir = (root / "two-way-tube").string();
  wt.region = RegionKind::tube;
  const RunResult rt = run(t), rw = run(w), rwt = run(wt);
  for (const RunResult* r : {&rt, &rw, &rwt}) {
    CHECK(r->errors == 0);
    CHECK(r->wall_violations == 0);
    for (int z = 0; z < num_zones; ++z) CHECK(std::isfinite(r->gas_report.zone_uz[z]));
  }
  CHECK(rw.gas_report.coupling == "two-way");
  std::printf("[lattice] gas u_z, transient / two-way with cores from the annulus / from the tube: tube %.4f / %.4f / "
              "%.4f m/s, annulus %.4f / %.4f / %.4f m/s\n", rt.gas_report.zone_uz[zone_tube],
              rw.gas_report.zone_uz[zone_tube], rwt.gas_report.zone_uz[zone_tube], rt.gas_report.zone_uz[zone_annulus],
              rw.gas_report.zone_uz[zone_annulus], rwt.gas_report.zone_uz[zone_annulus]);
  // The particles' drag reaches the gas with the right sign (deposited with the wrong sign, it
  // pushes the gas the other way). Cores started in the annulus fall through it (in 300 steps
  // few reach the tube): their drag pulls the annulus gas down. Cores started in the tube rise
  // at a few m/s in ~8 m/s of gas: their drag takes momentum out of the jet. (With cores in
  // the tube the annulus gas rises instead: the loaded tube diverts gas into the annulus.)
  CHECK(rw.gas_report.zone_uz[zone_annulus] < rt.gas_report.zone_uz[zone_annulus]);
  CHECK(rwt.gas_report.zone_uz[zone_tube] < rt.gas_report.zone_uz[zone_tube]);
}

TEST_CASE("An unstable lattice is refused before the run, naming tau and the remedy", "[lattice][run]") {
  Scene s = small((fs::temp_directory_path() / "spoutflow-test-lattice-unstable").string());
  s.lattice.smagorinsky = 0.0;
  const std::string m = refusal(s);
  CHECK(m.find("[lattice]") != std::string::npos);
  CHECK(m.find("tau = 0.5") != std::string::npos);
  CHECK(m.find("Set smagorinsky > 0") != std::string::npos);
}

TEST_CASE("The frozen field's window reports each zone's gas u_z with its uncertainty", "[lattice][run][field_average]") {
  const fs::path root = fs::temp_directory_path() / "spoutflow-test-lattice-average";
  fs::remove_all(root);
  Scene s = small((root / "fixed").string());
  s.count = 200;   // the gas is the subject here
  s.steps = 20;
  s.warmup = 0.005;
  s.lattice.average_tolerance = 0.0;
  validate_scene(s);
  const RunResult a = run(s);
  const GasAverage& w = a.gas_report.average;
  REQUIRE(w.present);
  const double dt = a.gas_report.dt;
  const long long window = (std::llround(s.lattice.average_time / dt) + 4) / 5 * 5;   // whole samples
  CHECK(a.gas_report.average_steps == window);
  CHECK(w.samples == window / 5);   // a sample every 5 lattice steps
  CHECK(w.time == Approx(double(window) * dt));
  CHECK(w.restarts == 0);
  CHECK_FALSE(w.met);   // no tolerance asked
  REQUIRE(w.series.size() == std::size_t(w.samples) * gas_average_zones);
  for (int z = 0; z < num_zones; ++z) {
    INFO("zone " << zone_name(z));
    // the mean of the samples' zone means is the zone mean of the averaged field the particles read
    CHECK(w.zone_uz[z] == Approx(a.gas_report.zone_uz[z]).margin(1e-6));
    double sum = 0.0;
    for (std::int64_t k = 0; k < w.samples; ++k) sum += w.series[std::size_t(k) * gas_average_zones + z];
    CHECK(sum / double(w.samples) == Approx(w.zone_uz[z]).margin(1e-12));
    CHECK(w.valid[z] == 1);
    CHECK(w.half_width[z] > 0.0);
    CHECK(std::isfinite(w.half_width[z]));
  }

  // gas_field.h5 keeps the window; a run that reuses the field reports the file's
  const GasFrame f = read_gas_frame((root / "fixed" / "gas_field.h5").string());
  REQUIRE(f.average.present);
  CHECK(f.average.zone_uz == w.zone_uz);
  CHECK(f.average.half_width == w.half_width);
  CHECK(f.average.drift == w.drift);
  CHECK(f.average.correlated == w.correlated);
  CHECK(f.average.series == w.series);
  CHECK(f.average.samples == w.samples);
  Scene reused = s;
  reused.output_dir = (root / "reused").string();
  reused.lattice.field_file = (root / "fixed" / "gas_field.h5").string();
  const RunResult b = run(reused);
  CHECK(b.gas_report.average.zone_uz == w.zone_uz);
  CHECK(b.gas_report.average.half_width == w.half_width);

  {   // a run continued from the checkpoint reports the window it started from
    Scene longer = s;
    longer.steps = 40;
    RunOptions o;
    o.quiet = true;
    o.write_outputs = true;
    o.restart_from = (root / "fixed" / "checkpoint.h5").string();
    const RunResult c = run_scene(longer, o);
    CHECK(c.restart_step == 20);
    CHECK(c.gas_report.spinup_steps == a.gas_report.spinup_steps);
    CHECK(c.gas_report.average_steps == a.gas_report.average_steps);
    CHECK(c.gas_report.average.present);
    CHECK(c.gas_report.average.zone_uz == w.zone_uz);
    CHECK(c.gas_report.average.half_width == w.half_width);
    CHECK(c.gas_report.average.drift == w.drift);
    CHECK(c.gas_report.average.samples == w.samples);
  }
  {   // a tolerance no window meets: the window grows to average_time_max and says so
    Scene cap = s;
    cap.output_dir = (root / "cap").string();
    cap.lattice.average_tolerance = 1e-6;
    cap.lattice.average_time_max = 2.0 * s.lattice.average_time;
    const RunResult c = run(cap);
    const GasAverage& cw = c.gas_report.average;
    CHECK(c.gas_report.average_steps == std::llround(cap.lattice.average_time_max / dt) / 5 * 5);
    CHECK(cw.time + cw.restarted_time == Approx(double(c.gas_report.average_steps) * dt));
    CHECK_FALSE(cw.met);
    CHECK(summary_text(c).find("tolerance 1e-06 m/s: NOT met") != std::string::npos);
  }
  {   // a tolerance met: every zone's interval valid, uncorrelated and within it, and so its drift
    Scene met = s;
    met.output_dir = (root / "met").string();
    met.lattice.average_tolerance = 0.5;
    met.lattice.average_time_max = 30.0 * s.lattice.average_time;   // room to settle: 16 cells drift for ~0.1 s
    const RunResult m = run(met);
    const GasAverage& mw = m.gas_report.average;
    std::printf("[field_average] 16 cells, tolerance 0.5 m/s: window %.4f s after %d restarts (%.4f s), tube %.3f +- %.3f m/s\n",
                mw.time, mw.restarts, mw.restarted_time, mw.zone_uz[zone_tube], mw.half_width[zone_tube]);
    REQUIRE(mw.met);
    CHECK(mw.restarts > 0);   // the 0.02 s spin-up leaves the gas drifting
    for (int z = 0; z < num_zones; ++z) {
      // the field the particles read is the mean of the last window only
      CHECK(mw.zone_uz[z] == Approx(m.gas_report.zone_uz[z]).margin(1e-6));
      CHECK(mw.half_width[z] <= 0.5);
      CHECK(mw.drift[z] <= 0.5);
      CHECK(mw.correlated[z] == 0);
    }
    CHECK(m.gas_report.average_steps <= std::llround(met.lattice.average_time_max / dt));
    // it stopped at its second passing check, in a window of the first length and quarters more
    CHECK(m.gas_report.average_steps < std::llround(met.lattice.average_time_max / dt));
    CHECK(mw.time == Approx(double(mw.samples) * mw.sample_interval));
    CHECK(mw.restarted_time > 0.0);
  }
}
