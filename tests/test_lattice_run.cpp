// test_lattice_run.cpp: the lattice gas in whole runs: the frozen field saved and reused gives
// the same particles, transient and two-way coupling run and differ, unstable or mismatched
// setups are refused before anything runs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "scene.hpp"
#include "simulation.hpp"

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
