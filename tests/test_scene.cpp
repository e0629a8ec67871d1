// test_scene.cpp: the scene loader: a full scene read back field by field, a catalogue of bad
// scenes each rejected with FILE:LINE, key and the allowed range, validate_scene after an
// override, and load_scene on files; wall-model presets and their override rules,
// set_wall_model, `extends` across files, and every scene file of the repository.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "scene.hpp"
#include "scene_harness.hpp"

#ifndef SPOUTFLOW_SOURCE_DIR
#define SPOUTFLOW_SOURCE_DIR "."
#endif

using namespace spoutflow;
using spoutflow::test::validation_error;
using Catch::Matchers::Contains;

namespace {

// The message of the SceneError that parsing `text` throws; "" (and a failed check) if none.
std::string rejection(const std::string& text, const std::string& source = "bad.toml") {
  try {
    (void)parse_scene(text, source);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::string load_error(const std::string& path) {
  try {
    (void)load_scene(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// A fresh directory under the system's temporary one, removed with everything in it at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("spoutflow-test-" + name)) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // Writes `text` to NAME (which may contain directories) and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  std::string path(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct Laws {
  NormalLaw normal;
  TangentialLaw tangential;
  bool rough;
};

// What each preset stands for (the brief of scene.hpp's WallSpec).
const std::map<std::string, Laws>& preset_laws() {
  static const std::map<std::string, Laws> laws = {
      {"fixed", {NormalLaw::fixed, TangentialLaw::fixed, false}},
      {"grant-tabakoff", {NormalLaw::grant_tabakoff, TangentialLaw::grant_tabakoff, false}},
      {"forder", {NormalLaw::forder, TangentialLaw::forder, false}},
      {"polynomial", {NormalLaw::polynomial, TangentialLaw::polynomial, false}},
      {"thornton-ning", {NormalLaw::thornton_ning, TangentialLaw::fixed, false}},
      {"power-law", {NormalLaw::power_law, TangentialLaw::fixed, false}},
      {"hard-sphere", {NormalLaw::fixed, TangentialLaw::friction, false}},
      {"sommerfeld-huber", {NormalLaw::fixed, TangentialLaw::friction, true}},
  };
  return laws;
}

void check_laws(const WallSpec& w, const Laws& l) {
  CHECK(w.normal == l.normal);
  CHECK(w.tangential == l.tangential);
  CHECK(w.rough == l.rough);
}

}  // namespace

TEST_CASE("a full scene sets every field", "[scene]") {
  // [walls.tube_inner] comes before [walls.default] on purpose: the default still goes first.
  const char* text = R"(
[run]
seed = 42
dt = 2e-5
duration = 0.5
steps = 1000
precision = "float"
integrator = "euler"
warmup = 0.01
sample_interval = 5e-4
rest_speed = 0.02

[gas]
model = "quiescent"
density = 1.1
viscosity = 1.9e-5
spout_velocity = 12.5
annulus_velocity = -0.25
nozzle_velocity = 40
gap_inflow = 0.75
fountain_decay = 0.08

[geometry]
vessel_diameter = 0.2
vessel_height = 0.8
cone_bottom_diameter = 0.1
cone_height = 0.05
tube_inner_diameter = 0.06
tube_wall_thickness = 0.004
tube_length = 0.3
tube_gap = 0.02
nozzle_diameter = 0.025

[particles]
count = 250000
diameter = 2e-3
density = 1500
drag = "stokes"
gravity = 10

[injection]
region = "cylinder"
z_min = 0.05
z_max = 0.15
r_min = 0.04
r_max = 0.09
velocity = [0.1, -0.2, 3]

[walls.tube_inner]
e_n = 0.5

[walls.default]
model = "fixed"
e_n = 0.7
e_t = 0.95

[walls.top]
e_t = 0.25

[output]
dir = "out/run 1"
)";
  const Scene s = parse_scene(text, "full.toml");
  CHECK(s.source == "full.toml");

  CHECK(s.seed == 42u);
  CHECK(s.dt == Approx(2e-5));
  CHECK(s.duration == Approx(0.5));
  CHECK(s.steps == 1000);
  CHECK(s.precision == Precision::float32);
  CHECK(s.integrator == IntegratorKind::euler);
  CHECK(s.warmup == Approx(0.01));
  CHECK(s.sample_interval == Approx(5e-4));
  CHECK(s.rest_speed == Approx(0.02));
  CHECK(s.total_steps() == 1000);

  CHECK(s.gas == GasKind::quiescent);
  CHECK(s.gas_density == Approx(1.1));
  CHECK(s.gas_viscosity == Approx(1.9e-5));
  CHECK(s.spout_velocity == Approx(12.5));
  CHECK(s.annulus_velocity == Approx(-0.25));
  CHECK(s.nozzle_velocity == Approx(40.0));
  CHECK(s.gap_inflow == Approx(0.75));
  CHECK(s.fountain_decay == Approx(0.08));

  CHECK(s.geometry.vessel_diameter == Approx(0.2));
  CHECK(s.geometry.vessel_height == Approx(0.8));
  CHECK(s.geometry.cone_bottom_diameter == Approx(0.1));
  CHECK(s.geometry.cone_height == Approx(0.05));
  CHECK(s.geometry.tube_inner_diameter == Approx(0.06));
  CHECK(s.geometry.tube_wall_thickness == Approx(0.004));
  CHECK(s.geometry.tube_length == Approx(0.3));
  CHECK(s.geometry.tube_gap == Approx(0.02));
  CHECK(s.geometry.nozzle_diameter == Approx(0.025));

  CHECK(s.count == 250000);
  CHECK(s.diameter == Approx(2e-3));
  CHECK(s.density == Approx(1500.0));
  CHECK(s.drag == DragKind::stokes);
  CHECK(s.gravity == Approx(10.0));  // an integer where a number is expected

  CHECK(s.region == RegionKind::cylinder);
  CHECK(s.region_z_min == Approx(0.05));
  CHECK(s.region_z_max == Approx(0.15));
  CHECK(s.region_r_min == Approx(0.04));
  CHECK(s.region_r_max == Approx(0.09));
  CHECK(s.initial_velocity[0] == Approx(0.1));
  CHECK(s.initial_velocity[1] == Approx(-0.2));
  CHECK(s.initial_velocity[2] == Approx(3.0));

  for (int w = 0; w < num_walls; ++w) {
    INFO("wall " << wall_name(w));
    const double e_n = w == wall_tube_inner ? 0.5 : 0.7;
    const double e_t = w == wall_top ? 0.25 : 0.95;
    CHECK(s.walls[w].e_n == Approx(e_n));
    CHECK(s.walls[w].e_t == Approx(e_t));
  }

  CHECK(s.output_dir == "out/run 1");
  CHECK_NOTHROW(validate_scene(s));
}

TEST_CASE("an empty scene keeps the defaults of scene.hpp", "[scene]") {
  const Scene s = parse_scene("# nothing here\n", "empty.toml");
  const Scene d;
  CHECK(s.seed == d.seed);
  CHECK(s.dt == d.dt);
  CHECK(s.count == d.count);
  CHECK(s.gap_inflow == -1.0);  // "derive from continuity"
  CHECK(s.fountain_decay == -1.0);
  CHECK(s.region_z_min == 0.0);
  CHECK(s.region_z_max == 0.0);
  CHECK(s.walls[wall_vessel].e_n == d.walls[wall_vessel].e_n);
  CHECK(s.output_dir == "spoutflow-out/empty");   // named after the scene, in the working folder
  CHECK(s.rest_speed == 0.01);   // m/s, README "Sustained contact"
  CHECK(s.total_steps() == 10000);
  CHECK_NOTHROW(validate_scene(d));
}

TEST_CASE("total_steps rounds duration / dt up, without rounding exact multiples up", "[scene]") {
  Scene s;
  s.dt = 0.1;
  s.duration = 0.3;  // 2.9999999999999996 in binary
  CHECK(s.total_steps() == 3);
  s.duration = 0.31;
  CHECK(s.total_steps() == 4);
  s.duration = 0.01;
  CHECK(s.total_steps() == 1);
  s.steps = 7;
  CHECK(s.total_steps() == 7);
}

TEST_CASE("to_string gives the TOML spellings", "[scene]") {
  CHECK(std::string(to_string(Precision::float32)) == "float");
  CHECK(std::string(to_string(Precision::float64)) == "double");
  CHECK(std::string(to_string(IntegratorKind::exponential)) == "exponential");
  CHECK(std::string(to_string(IntegratorKind::euler)) == "euler");
  CHECK(std::string(to_string(DragKind::schiller_naumann)) == "schiller-naumann");
  CHECK(std::string(to_string(DragKind::stokes)) == "stokes");
  CHECK(std::string(to_string(DragKind::none)) == "none");
  CHECK(std::string(to_string(DragKind::morsi_alexander)) == "morsi-alexander");
  CHECK(std::string(to_string(DragKind::sphere)) == "sphere");
  CHECK(std::string(to_string(DragKind::haider_levenspiel)) == "haider-levenspiel");
  CHECK(std::string(to_string(GasKind::analytic)) == "analytic");
  CHECK(std::string(to_string(GasKind::quiescent)) == "quiescent");
  CHECK(std::string(to_string(RegionKind::annulus)) == "annulus");
  CHECK(std::string(to_string(RegionKind::tube)) == "tube");
  CHECK(std::string(to_string(RegionKind::cylinder)) == "cylinder");

  // ... and the loader accepts exactly those spellings.
  const Scene s = parse_scene("[particles]\ndrag = \"schiller-naumann\"\n[run]\nprecision = \"double\"\n", "x.toml");
  CHECK(s.drag == DragKind::schiller_naumann);
  CHECK(s.precision == Precision::float64);
}

struct BadScene {
  const char* what;
  const char* toml;
  std::vector<std::string> expected;  // fragments the message must contain
};

TEST_CASE("bad scenes are rejected with file:line, key and what is allowed", "[scene]") {
  const std::vector<BadScene> catalogue = {
      {"TOML syntax error", "[run]\ndt = \n", {"bad.toml:2:", "TOML syntax error: "}},
      {"duplicate key", "[run]\ndt = 1e-4\ndt = 2e-4\n", {"bad.toml:3:", "TOML syntax error: "}},
      {"unknown key, with a suggestion", "[particles]\ndiamter = 0.001\n",
       {"bad.toml:2:1: unknown key particles.diamter (did you mean \"diameter\"?)"}},
      {"unknown table, with a suggestion", "[partikles]\ncount = 5\n",
       {"bad.toml:1:", "unknown table partikles (did you mean \"particles\"?)"}},
      {"key in the wrong table", "[run]\ngravity = 9.81\n",
       {"bad.toml:2:1: unknown key run.gravity (did you mean \"particles.gravity\"?)"}},
      {"unknown key far from any", "zebra = 1\n", {"bad.toml:1:1: unknown key zebra (allowed: \"run\"", "\"walls\""}},
      {"wall key without a wall", "[walls]\ne_n = 0.5\n",
       {"bad.toml:2:1: unknown key walls.e_n (did you mean \"walls.default.e_n\"?)"}},
      {"wall name typo", "[walls.vesel]\ne_n = 0.5\n",
       {"bad.toml:1:", "unknown table walls.vesel (did you mean \"vessel\"?)"}},
      {"a table given a value", "run = 5\n", {"bad.toml:1:1: run = 5: must be a table"}},
      {"string for a number", "[run]\ndt = \"fast\"\n", {"bad.toml:2:1: run.dt = \"fast\": must be a number (s)"}},
      {"boolean for a number", "[particles]\ngravity = true\n",
       {"bad.toml:2:1: particles.gravity = true: must be a number (m/s^2)"}},
      {"negative diameter", "[particles]\ndiameter = -0.001\n",
       {"bad.toml:2:1: particles.diameter = -0.001: must be >= 1e-07 and <= 0.05 (m)"}},
      {"e_n above 1", "[walls.vessel]\ne_n = 1.5\n", {"bad.toml:2:1: walls.vessel.e_n = 1.5: must be >= 0 and <= 1"}},
      {"e_t below 0 in the default wall", "[walls.default]\ne_t = -0.1\n",
       {"bad.toml:2:1: walls.default.e_t = -0.1: must be >= 0 and <= 1"}},
      {"unknown wall model", "[walls.top]\nmodel = \"elastic\"\n",
       {"bad.toml:2:1: walls.top.model = \"elastic\": must be one of \"fixed\""}},
      {"float for count", "[particles]\ncount = 1e5\n",
       {"bad.toml:2:1: particles.count = 100000: must be an integer >= 1 and <= 4294967295"}},
      {"count too large", "[particles]\ncount = 4294967296\n",
       {"bad.toml:2:1: particles.count = 4294967296: must be >= 1 and <= 4294967295"}},
      {"float for steps", "[run]\nsteps = 10.0\n", {"bad.toml:2:1: run.steps = 10: must be an integer >= 0"}},
      {"negative seed", "[run]\nseed = -1\n", {"bad.toml:2:1: run.seed = -1: must be >= 0"}},
      {"dt = 0", "[run]\ndt = 0\n", {"bad.toml:2:1: run.dt = 0: must be >= 1e-09 and <= 1 (s)"}},
      {"dt = inf", "[run]\ndt = inf\n", {"bad.toml:2:1: run.dt = inf: must be a finite number (s)"}},
      {"unknown integrator", "[run]\nintegrator = \"rk9\"\n",
       {"bad.toml:2:1: run.integrator = \"rk9\": must be one of \"exponential\", \"exponential-midpoint\", \"euler\""}},
      {"unknown precision", "[run]\nprecision = \"half\"\n",
       {"bad.toml:2:1: run.precision = \"half\": must be one of \"float\", \"double\""}},
      {"number for a choice", "[particles]\ndrag = 1\n",
       {"bad.toml:2:1: particles.drag = 1: must be one of \"schiller-naumann\", \"morsi-alexander\", \"sphere\", "
        "\"haider-levenspiel\", \"stokes\", \"none\""}},
      {"sphericity above 1", "[particles]\ndrag = \"haider-levenspiel\"\nsphericity = 1.2\n",
       {"bad.toml:3:1: particles.sphericity = 1.2: must be >= 0.026 and <= 1"}},
      {"sphericity with a law for spheres", "[particles]\nsphericity = 0.8\n",
       {"bad.toml:2:1: particles.sphericity = 0.8, particles.drag = \"schiller-naumann\"",
        "a sphericity below 1 needs drag = \"haider-levenspiel\""}},
      {"a comparison drag law with another integrator", "[particles]\ndrag = \"sphere\"\n[run]\nintegrator = \"euler\"\n",
       {"particles.drag = \"sphere\", run.integrator = \"euler\"", "drag = \"sphere\" runs with integrator = \"exponential\""}},
      {"stokes drag on the lattice gas", "[particles]\ndrag = \"stokes\"\n[gas]\nmodel = \"lattice\"\n",
       {"gas.model = \"lattice\", particles.drag = \"stokes\"", "\"morsi-alexander\", \"sphere\" or \"haider-levenspiel\""}},
      {"a comparison drag law on the baked SDF", "[particles]\ndrag = \"morsi-alexander\"\n[geometry]\nsdf = \"baked\"\n",
       {"geometry.sdf = \"baked\", particles.drag = \"morsi-alexander\"", "the baked SDF runs with drag = \"schiller-naumann\""}},
      {"a comparison drag law with the midpoint integrator",
       "[particles]\ndrag = \"haider-levenspiel\"\n[run]\nintegrator = \"exponential-midpoint\"\n",
       {"drag = \"haider-levenspiel\" runs with integrator = \"exponential\""}},
      {"an averaging cap with no room for a second check",
       "[lattice]\naverage_time = 0.1\naverage_tolerance = 0.02\naverage_time_max = 0.12\n",
       {"bad.toml:", "lattice.average_time_max = 0.12, lattice.average_time = 0.1",
        "must be >= 1.25 x average_time", "here >= 0.125 s"}},
      {"zero viscosity", "[gas]\nviscosity = 0\n", {"bad.toml:2:1: gas.viscosity = 0: must be > 0 and <= 1 (Pa s)"}},
      {"annulus velocity too high", "[gas]\nannulus_velocity = 60\n",
       {"bad.toml:2:1: gas.annulus_velocity = 60: must be >= -50 and <= 50 (m/s)"}},
      {"negative gap inflow", "[gas]\ngap_inflow = -1\n", {"bad.toml:2:1: gas.gap_inflow = -1: must be >= 0 (m/s)"}},
      // 30 m/s through a 30 mm nozzle and 0.5 m/s around it bring 11.12 m/s over the 50 mm tube
      {"analytic tube flow below what enters under it", "[gas]\nspout_velocity = 10\n[geometry]\nnozzle_diameter = 0.03\n",
       {"bad.toml:2:1: gas.spout_velocity = 10, gas.nozzle_velocity = 30, gas.annulus_velocity = 0.5, "
        "geometry.nozzle_diameter = 0.03, geometry.tube_inner_diameter = 0.05",
        "the gap flow would run outward", "need spout_velocity > 11.12 m/s (or a prescribed gas.gap_inflow)"}},
      {"series interval below the sample interval", "[run]\nsample_interval = 0.01\n[statistics]\nseries_interval = 0.005\n",
       {"bad.toml:4:1: statistics.series_interval = 0.005, run.sample_interval = 0.01",
        "series_interval must be >= sample_interval"}},
      {"precision 0", "[statistics]\nprecision = 0\n", {"bad.toml:2:1: statistics.precision = 0: must be > 0 and <= 1"}},
      {"a time series too long", "[run]\nduration = 1e6\n[statistics]\nseries_interval = 0.01\ntracking = \"off\"\n",
       {"statistics.series_interval = 0.01", "the time series would hold 1e+08 rows (88 B each), at most 1e7"}},
      {"empty output dir", "[output]\ndir = \"\"\n", {"bad.toml:2:1: output.dir = \"\": must be a non-empty string"}},
      {"warmup >= duration", "[run]\nduration = 0.5\nwarmup = 0.5\n",
       {"bad.toml:3:1: run.warmup = 0.5, run.duration = 0.5: warmup must be < duration"}},
      {"warmup >= steps * dt", "[run]\nsteps = 100\ndt = 1e-4\nwarmup = 0.02\n",
       {"bad.toml:4:1: run.warmup = 0.02, run.steps = 100, run.dt = 0.0001",
        "must be < the simulated time steps * dt = 0.01 s"}},
      {"sample interval below dt", "[run]\ndt = 1e-3\nsample_interval = 1e-4\n",
       {"bad.toml:3:1: run.sample_interval = 0.0001, run.dt = 0.001: sample_interval must be >= dt"}},
      {"zero rest speed", "[run]\nrest_speed = 0\n",
       {"bad.toml:2:1: run.rest_speed = 0: must be > 0 and <= 1 (m/s)"}},
      {"rest speed too high", "[run]\nrest_speed = 2.5\n",
       {"bad.toml:2:1: run.rest_speed = 2.5: must be > 0 and <= 1 (m/s)"}},
      {"negative sort interval", "[run]\nsort_interval = -5\n",
       {"bad.toml:2:1: run.sort_interval = -5: must be >= 0 and <= 1000000000"}},
      {"sorting more particles than BinSort counts", "[run]\nsort_interval = 10\n[particles]\ncount = 3000000000\n",
       {"run.sort_interval = 10, particles.count = 3000000000",
        "sorting handles at most 2147483646 particles: set sort_interval = 0 for more"}},
      {"tube wider than vessel", "[geometry]\nvessel_diameter = 0.15\ntube_inner_diameter = 0.15\n",
       {"bad.toml:3:1: geometry.tube_inner_diameter = 0.15, geometry.tube_wall_thickness = 0.003, "
        "geometry.vessel_diameter = 0.15",
        "outer diameter (inner + 2 * wall thickness = 0.156 m) must be < vessel_diameter"}},
      {"tube taller than vessel", "[geometry]\ntube_length = 0.6\n",
       {"bad.toml:2:1: geometry.tube_gap = 0.015, geometry.tube_length = 0.6, geometry.vessel_height = 0.6",
        "(tube_gap + tube_length = 0.615 m) must be < vessel_height"}},
      {"nozzle wider than tube", "[geometry]\nnozzle_diameter = 0.06\n",
       {"bad.toml:2:1: geometry.nozzle_diameter = 0.06, geometry.tube_inner_diameter = 0.05",
        "nozzle_diameter must be <= tube_inner_diameter"}},
      {"one cone key only", "[geometry]\ncone_height = 0.05\n",
       {"bad.toml:2:1: geometry.cone_bottom_diameter = 0, geometry.cone_height = 0.05",
        "a conical bottom needs both > 0"}},
      {"cone wider than vessel", "[geometry]\ncone_bottom_diameter = 0.2\ncone_height = 0.05\n",
       {"bad.toml:2:1: geometry.cone_bottom_diameter = 0.2, geometry.vessel_diameter = 0.15",
        "cone_bottom_diameter must be < vessel_diameter"}},
      {"cone taller than vessel", "[geometry]\ncone_bottom_diameter = 0.1\ncone_height = 0.7\n",
       {"bad.toml:3:1: geometry.cone_height = 0.7, geometry.vessel_height = 0.6",
        "cone_height must be < vessel_height"}},
      {"tube rim touches the cone", "[geometry]\ncone_bottom_diameter = 0.05\ncone_height = 0.3\n",
       {"bad.toml:2:1: geometry.tube_inner_diameter = 0.05", "geometry.cone_height = 0.3",
        "the tube's outer radius (0.028 m) must be < the cone's radius at its bottom rim, z = tube_gap (0.0275 m)"}},
      {"particle bigger than the gap", "[particles]\ndiameter = 0.02\n",
       {"bad.toml:2:1: particles.diameter = 0.02, geometry.tube_gap = 0.015: diameter must be < tube_gap"}},
      {"particle wider than the annulus", "[geometry]\nvessel_diameter = 0.07\n[particles]\ndiameter = 0.008\n",
       {"bad.toml:4:1: particles.diameter = 0.008, geometry.vessel_diameter = 0.07",
        "diameter must be < the annulus width (vessel radius - tube outer radius = 0.007 m)"}},
      {"particle wider than the tube",
       "[geometry]\ntube_inner_diameter = 0.02\ntube_gap = 0.05\nnozzle_diameter = 0.01\n"
       "[particles]\ndiameter = 0.025\n",
       {"bad.toml:6:1: particles.diameter = 0.025, geometry.tube_inner_diameter = 0.02",
        "diameter must be < tube_inner_diameter"}},
      {"particle density below gas density", "[particles]\ndensity = 1.0\n",
       {"bad.toml:2:1: particles.density = 1, gas.density = 1.205: the particle density must be > the gas density"}},
      {"annulus pinched by the cone at the top of the band",
       "[geometry]\ncone_bottom_diameter = 0.05\ncone_height = 0.5\ntube_gap = 0.1\n"
       "[particles]\ndiameter = 0.009\n[injection]\nz_min = 0.1\nz_max = 0.11\n",
       {"bad.toml:6:1: injection.region = \"annulus\", particles.diameter = 0.009",
        "no room for a particle in the annulus: centres would lie between 0.0325 m and 0.0315 m"}},
      {"cylinder region without r_max", "[injection]\nregion = \"cylinder\"\n",
       {"bad.toml:2:1: injection.region = \"cylinder\", injection.r_min = 0, injection.r_max = 0",
        "needs injection.r_max (required) > injection.r_min"}},
      {"cylinder wider than the vessel", "[injection]\nregion = \"cylinder\"\nr_max = 0.1\n",
       {"bad.toml:3:1: injection.r_max = 0.1, geometry.vessel_diameter = 0.15",
        "r_max must be <= the vessel radius (0.075 m)"}},
      {"cylinder thinner than a particle", "[injection]\nregion = \"cylinder\"\nr_min = 0.04\nr_max = 0.0405\n",
       {"bad.toml:3:1: injection.r_min = 0.04, injection.r_max = 0.0405, particles.diameter = 0.001",
        "r_max - r_min (0.0005 m) must be > particles.diameter"}},
      {"z_min above z_max", "[injection]\nz_min = 0.2\nz_max = 0.1\n",
       {"bad.toml:2:1: injection.z_min = 0.2, injection.z_max = 0.1: z_min must be < z_max"}},
      {"z_max above the lid", "[injection]\nz_max = 0.7\n",
       {"bad.toml:2:1: injection.z_max = 0.7, geometry.vessel_height = 0.6: z_max must be <= vessel_height"}},
      {"band thinner than a particle", "[injection]\nz_min = 0.1\nz_max = 0.1005\n",
       {"bad.toml:2:1: injection.z_min = 0.1, injection.z_max = 0.1005, particles.diameter = 0.001",
        "z_max - z_min (0.0005 m) must be > particles.diameter"}},
      {"velocity array of 2", "[injection]\nvelocity = [1, 2]\n",
       {"bad.toml:2:1: injection.velocity = [1, 2]: must be an array of 3 numbers (m/s)"}},
      {"velocity with a string in it", "[injection]\nvelocity = [0, \"up\", 0]\n",
       {"bad.toml:2:1: injection.velocity = [0, \"up\", 0]: must be an array of 3 numbers (m/s)"}},
      {"velocity component too fast", "[injection]\nvelocity = [0, 0, 2000]\n",
       {"bad.toml:2:1: injection.velocity = [0, 0, 2000]: each component must be >= -1000 and <= 1000 (m/s)"}},
  };
  REQUIRE(catalogue.size() >= 25);
  for (const BadScene& c : catalogue) {
    INFO("case: " << c.what << "\n" << c.toml);
    const std::string message = rejection(c.toml);
    INFO("message: " << message);
    CHECK_FALSE(message.empty());
    for (const std::string& fragment : c.expected) CHECK_THAT(message, Contains(fragment));
  }
}

TEST_CASE("the analytic field's tube flow must exceed what continuity brings in under the tube", "[scene][gas]") {
  const char* inconsistent = "[gas]\nspout_velocity = 10\n[geometry]\nnozzle_diameter = 0.03\n";
  CHECK_FALSE(rejection(inconsistent).empty());
  // Just above the 11.12 m/s, with a prescribed gap inflow, or for the lattice (it computes the
  // tube's gas itself), the same keys are accepted.
  CHECK(rejection("[gas]\nspout_velocity = 11.2\n[geometry]\nnozzle_diameter = 0.03\n").empty());
  // The comparison drag laws on the lattice gas, and a sphericity with the law that reads it.
  CHECK(rejection("[particles]\ndrag = \"morsi-alexander\"\n[gas]\nmodel = \"lattice\"\n").empty());
  CHECK(rejection("[particles]\ndrag = \"haider-levenspiel\"\nsphericity = 0.7\n").empty());
  CHECK(rejection("[gas]\nspout_velocity = 10\ngap_inflow = 1\n[geometry]\nnozzle_diameter = 0.03\n").empty());
  CHECK(rejection("[gas]\nmodel = \"lattice\"\nspout_velocity = 10\n[geometry]\nnozzle_diameter = 0.03\n").empty());
  // The rule holds after overrides too.
  Scene s = parse_scene("[gas]\nspout_velocity = 12\n[geometry]\nnozzle_diameter = 0.03\n", "x.toml");
  s.spout_velocity = 11.0;
  CHECK_THROWS_AS(validate_scene(s), SceneError);
  // The repository's analytic scene is consistent.
  const Scene a = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml");
  CHECK(a.gas == GasKind::analytic);
  CHECK(a.spout_velocity > 11.12);
}

TEST_CASE("the time-series keys: defaults, and precision leaves the checkpoint's scene alone", "[scene][statistics]") {
  const Scene d = parse_scene("", "x.toml");
  CHECK(d.statistics.series_interval == 0.01);
  CHECK(d.statistics.precision == 0.05);
  const Scene s = parse_scene("[statistics]\nseries_interval = 0.05\nprecision = 0.02\n", "x.toml");
  CHECK(s.statistics.series_interval == 0.05);
  CHECK(s.statistics.precision == 0.02);
  // the series' rows are state (a restart must keep them), the precision only sets the warnings
  CHECK(scene_state_text(s).find("statistics.series_interval = 0.05") != std::string::npos);
  CHECK(scene_state_text(s).find("statistics.precision") == std::string::npos);
  CHECK(scene_state_text(s) != scene_state_text(d));
  Scene p = d;
  p.statistics.precision = 0.5;
  CHECK(scene_state_text(p) == scene_state_text(d));
}

TEST_CASE("a cross-key message points at the first key the file set", "[scene]") {
  // vessel_diameter is the only key involved that the file sets.
  CHECK_THAT(rejection("\n\n[geometry]\nvessel_diameter = 0.05\n"),
             Contains("bad.toml:4:1: geometry.tube_inner_diameter = 0.05"));
}

TEST_CASE("inline tables and dotted keys are read like [tables]", "[scene]") {
  const Scene s = parse_scene("particles.diameter = 2e-3\nwalls = { top = { e_n = 0.3 } }\n", "x.toml");
  CHECK(s.diameter == Approx(2e-3));
  CHECK(s.walls[wall_top].e_n == Approx(0.3));
  CHECK_THAT(rejection("particles = { count = 2.5 }\n"),
             Contains("bad.toml:1:15: particles.count = 2.5: must be an integer"));
}

TEST_CASE("validate_scene re-checks a scene after overrides", "[scene]") {
  Scene s = parse_scene("[particles]\ncount = 10\n", "scenes/x.toml");
  REQUIRE_NOTHROW(validate_scene(s));

  s.count = 0;
  REQUIRE_THROWS_AS(validate_scene(s), SceneError);
  CHECK(validation_error(s) == "scenes/x.toml: particles.count = 0: must be >= 1 and <= 4294967295");

  s.count = 10;
  s.diameter = 0.02;  // bigger than the gap under the tube
  CHECK_THAT(validation_error(s),
             Contains("scenes/x.toml: particles.diameter = 0.02, geometry.tube_gap = 0.015: "
                      "diameter must be < tube_gap"));

  s.diameter = 1e-3;
  s.walls[wall_distributor].e_n = 2.0;
  CHECK(validation_error(s) == "scenes/x.toml: walls.distributor.e_n = 2: must be >= 0 and <= 1");

  s.walls[wall_distributor].e_n = 0.9;
  s.integrator = static_cast<IntegratorKind>(7);
  CHECK_THAT(validation_error(s),
             Contains("run.integrator = \"<invalid>\": must be one of \"exponential\", \"exponential-midpoint\", \"euler\""));

  s.integrator = IntegratorKind::euler;
  s.gap_inflow = -1.0;  // the "derive it" default stays valid ...
  CHECK_NOTHROW(validate_scene(s));
  s.gap_inflow = -0.5;  // ... any other negative value does not
  CHECK(validation_error(s) == "scenes/x.toml: gas.gap_inflow = -0.5: must be >= 0 (m/s)");

  s.gap_inflow = -1.0;
  s.seed = 0xffffffffffffffffull;  // every unsigned seed is allowed
  CHECK_NOTHROW(validate_scene(s));
}

TEST_CASE("load_scene reads a file and names it in messages", "[scene]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string missing = (dir / "spoutflow-no-such-scene.toml").string();
  std::remove(missing.c_str());
  REQUIRE_THROWS_AS(load_scene(missing), SceneError);
  REQUIRE_THROWS_WITH(load_scene(missing), missing + ": cannot open scene file");

  REQUIRE_THROWS_WITH(load_scene(dir.string()), Contains(dir.string() + ": cannot open scene file"));

  const std::string good = (dir / "spoutflow-test-good.toml").string();
  {
    std::ofstream(good) << "[particles]\ncount = 77\n";
  }
  const Scene s = load_scene(good);
  CHECK(s.count == 77);
  CHECK(s.source == good);

  const std::string bad = (dir / "spoutflow-test-bad.toml").string();
  {
    std::ofstream(bad) << "# a comment\n[run]\nseed = 3\ndt = -1\n";
  }
  REQUIRE_THROWS_WITH(load_scene(bad), bad + ":4:1: run.dt = -1: must be >= 1e-09 and <= 1 (s)");
  std::remove(good.c_str());
  std::remove(bad.c_str());
}

// ---------------------------------------------------------------------------------------------
// Wall impact models

TEST_CASE("every wall key is read back, from [walls.default] and from a named wall", "[scene][walls]") {
  const char* text = R"(
[walls.default]
model = "thornton-ning"
e_n = 0.8
e_t = 0.85
en_coeffs = [0.99, -0.5, 0.1]
et_coeffs = [1, -0.7, 0.2, -0.01, 0.001, 1e-4]
yield_velocity = 0.4
youngs_modulus = 6.5e10
poisson_ratio = 0.22
wall_youngs_modulus = 1.9e11
wall_poisson_ratio = 0.29
yield_pressure = 8e8
power_a = 0.75
power_b = 0.3
friction = 0.4
tangential_restitution = -0.2
roughness_angle = 3.5
roughness_ra = 2.5e-5
roughness_rq = 1e-6
roughness_rsm = 1e-5

[walls.top]
normal = "polynomial"
tangential = "polynomial"
roughness = "sommerfeld-huber"
e_n = 0.6
e_t = 0.65
en_coeffs = [0.9]
et_coeffs = [0.95, -0.1]
yield_velocity = 2
youngs_modulus = 1e9
poisson_ratio = 0.4
wall_youngs_modulus = 1e10
wall_poisson_ratio = 0.45
yield_pressure = 2e9
power_a = 1.5
power_b = 0
friction = 0
tangential_restitution = 1
roughness_angle = 45
roughness_ra = 0
roughness_rq = 0
roughness_rsm = 0.01
)";
  const Scene s = parse_scene(text, "walls.toml");
  for (int w = 0; w < num_walls; ++w) {
    if (w == wall_top) continue;
    INFO("wall " << wall_name(w));
    const WallSpec& m = s.walls[w];
    CHECK(m.model == "thornton-ning");
    check_laws(m, {NormalLaw::thornton_ning, TangentialLaw::fixed, false});
    CHECK(m.e_n == Approx(0.8));
    CHECK(m.e_t == Approx(0.85));
    CHECK(m.en_coeffs == std::vector<double>{0.99, -0.5, 0.1});
    CHECK(m.et_coeffs == std::vector<double>{1, -0.7, 0.2, -0.01, 0.001, 1e-4});
    CHECK(m.yield_velocity == Approx(0.4));
    CHECK(m.youngs_modulus == Approx(6.5e10));
    CHECK(m.poisson_ratio == Approx(0.22));
    CHECK(m.wall_youngs_modulus == Approx(1.9e11));
    CHECK(m.wall_poisson_ratio == Approx(0.29));
    CHECK(m.yield_pressure == Approx(8e8));
    CHECK(m.power_a == Approx(0.75));
    CHECK(m.power_b == Approx(0.3));
    CHECK(m.friction == Approx(0.4));
    CHECK(m.tangential_restitution == Approx(-0.2));
    CHECK(m.roughness_angle == Approx(3.5));
    CHECK(m.roughness_ra == Approx(2.5e-5));
    CHECK(m.roughness_rq == Approx(1e-6));
    CHECK(m.roughness_rsm == Approx(1e-5));
  }
  const WallSpec& t = s.walls[wall_top];
  CHECK(t.model == "thornton-ning");  // the preset named for it (by default), its laws its own
  check_laws(t, {NormalLaw::polynomial, TangentialLaw::polynomial, true});
  CHECK(t.e_n == Approx(0.6));
  CHECK(t.e_t == Approx(0.65));
  CHECK(t.en_coeffs == std::vector<double>{0.9});
  CHECK(t.et_coeffs == std::vector<double>{0.95, -0.1});
  CHECK(t.yield_velocity == Approx(2.0));
  CHECK(t.youngs_modulus == Approx(1e9));
  CHECK(t.poisson_ratio == Approx(0.4));
  CHECK(t.wall_youngs_modulus == Approx(1e10));
  CHECK(t.wall_poisson_ratio == Approx(0.45));
  CHECK(t.yield_pressure == Approx(2e9));
  CHECK(t.power_a == Approx(1.5));
  CHECK(t.power_b == 0.0);
  CHECK(t.friction == 0.0);
  CHECK(t.tangential_restitution == Approx(1.0));
  CHECK(t.roughness_angle == Approx(45.0));
  CHECK(t.roughness_ra == 0.0);
  CHECK(t.roughness_rq == 0.0);
  CHECK(t.roughness_rsm == Approx(0.01));
  CHECK_NOTHROW(validate_scene(s));
}

TEST_CASE("an empty scene keeps the wall defaults of scene.hpp", "[scene][walls]") {
  const Scene s = parse_scene("", "empty.toml");
  const WallSpec d;
  for (const WallSpec& w : s.walls) {
    CHECK(w.model == "fixed");
    check_laws(w, {NormalLaw::fixed, TangentialLaw::fixed, false});
    CHECK(w.en_coeffs.empty());
    CHECK(w.et_coeffs.empty());
    CHECK(w.yield_velocity == -1.0);  // "derive from the materials"
    CHECK(w.power_a == -1.0);         // "a = e_n"
    CHECK(w.yield_pressure == d.yield_pressure);
    CHECK(w.friction == d.friction);
  }
}

TEST_CASE("wall laws and presets have their TOML spellings", "[scene][walls]") {
  CHECK(std::string(to_string(NormalLaw::fixed)) == "fixed");
  CHECK(std::string(to_string(NormalLaw::grant_tabakoff)) == "grant-tabakoff");
  CHECK(std::string(to_string(NormalLaw::forder)) == "forder");
  CHECK(std::string(to_string(NormalLaw::polynomial)) == "polynomial");
  CHECK(std::string(to_string(NormalLaw::thornton_ning)) == "thornton-ning");
  CHECK(std::string(to_string(NormalLaw::power_law)) == "power-law");
  CHECK(std::string(to_string(TangentialLaw::fixed)) == "fixed");
  CHECK(std::string(to_string(TangentialLaw::grant_tabakoff)) == "grant-tabakoff");
  CHECK(std::string(to_string(TangentialLaw::forder)) == "forder");
  CHECK(std::string(to_string(TangentialLaw::polynomial)) == "polynomial");
  CHECK(std::string(to_string(TangentialLaw::friction)) == "friction");
  CHECK(wall_model_presets() == std::vector<std::string>{"fixed", "grant-tabakoff", "forder", "polynomial",
                                                         "thornton-ning", "power-law", "hard-sphere",
                                                         "sommerfeld-huber"});

  // The loader accepts those spellings for the laws.
  const Scene s = parse_scene("[walls.vessel]\nnormal = \"power-law\"\ntangential = \"friction\"\n", "x.toml");
  CHECK(s.walls[wall_vessel].normal == NormalLaw::power_law);
  CHECK(s.walls[wall_vessel].tangential == TangentialLaw::friction);
}

TEST_CASE("each preset sets the laws and the roughness", "[scene][walls]") {
  REQUIRE(preset_laws().size() == wall_model_presets().size());
  for (const std::string& preset : wall_model_presets()) {
    INFO("preset " << preset);
    // What the presets that need them require; harmless for the others.
    const std::string text = "[walls.default]\nmodel = \"" + preset +
                             "\"\nen_coeffs = [0.9]\net_coeffs = [1.0]\nroughness_angle = 5\n";
    const Scene s = parse_scene(text, "preset.toml");
    for (const WallSpec& w : s.walls) {
      CHECK(w.model == preset);
      check_laws(w, preset_laws().at(preset));
    }
  }
}

TEST_CASE("presets and explicit laws override each other by table, never by file order", "[scene][walls]") {
  SECTION("a named wall's model replaces the default's model, laws and roughness") {
    const Scene s = parse_scene(
        "[walls.default]\nmodel = \"sommerfeld-huber\"\nnormal = \"forder\"\nroughness_angle = 5\n"
        "[walls.tube_inner]\nmodel = \"power-law\"\n",
        "x.toml");
    check_laws(s.walls[wall_tube_inner], {NormalLaw::power_law, TangentialLaw::fixed, false});
    CHECK(s.walls[wall_tube_inner].model == "power-law");
    check_laws(s.walls[wall_vessel], {NormalLaw::forder, TangentialLaw::friction, true});
    CHECK(s.walls[wall_vessel].model == "sommerfeld-huber");
  }
  SECTION("an explicit law of the default's table reaches a named wall without a model of its own") {
    const Scene s = parse_scene("[walls.top]\ne_n = 0.5\n[walls.default]\nmodel = \"hard-sphere\"\nnormal = "
                                "\"thornton-ning\"\n",
                                "x.toml");
    check_laws(s.walls[wall_top], {NormalLaw::thornton_ning, TangentialLaw::friction, false});
    CHECK(s.walls[wall_top].e_n == Approx(0.5));
  }
  SECTION("a named wall's explicit law overrides its own preset and the default's") {
    const Scene s = parse_scene(
        "[walls.default]\nmodel = \"forder\"\n"
        "[walls.distributor]\ntangential = \"fixed\"\nmodel = \"grant-tabakoff\"\nroughness = \"sommerfeld-huber\"\n"
        "roughness_angle = 2\n"
        "[walls.top]\nnormal = \"fixed\"\n",
        "x.toml");
    check_laws(s.walls[wall_distributor], {NormalLaw::grant_tabakoff, TangentialLaw::fixed, true});
    check_laws(s.walls[wall_top], {NormalLaw::fixed, TangentialLaw::forder, false});
    check_laws(s.walls[wall_vessel], {NormalLaw::forder, TangentialLaw::forder, false});
  }
  SECTION("roughness = \"none\" takes the tilt off a sommerfeld-huber preset") {
    const Scene s = parse_scene("[walls.default]\nroughness = \"none\"\nmodel = \"sommerfeld-huber\"\n", "x.toml");
    for (const WallSpec& w : s.walls) check_laws(w, {NormalLaw::fixed, TangentialLaw::friction, false});
  }
  SECTION("the order of keys and tables does not matter") {
    const std::vector<std::string> orders = {
        "[walls.default]\nmodel = \"forder\"\nnormal = \"power-law\"\n[walls.top]\nmodel = \"hard-sphere\"\n"
        "tangential = \"grant-tabakoff\"\n",
        "[walls.top]\ntangential = \"grant-tabakoff\"\nmodel = \"hard-sphere\"\n[walls.default]\nnormal = "
        "\"power-law\"\nmodel = \"forder\"\n",
        "walls.top.tangential = \"grant-tabakoff\"\nwalls.default.normal = \"power-law\"\n"
        "walls.top.model = \"hard-sphere\"\nwalls.default.model = \"forder\"\n",
    };
    for (const std::string& text : orders) {
      INFO(text);
      const Scene s = parse_scene(text, "x.toml");
      check_laws(s.walls[wall_top], {NormalLaw::fixed, TangentialLaw::grant_tabakoff, false});
      CHECK(s.walls[wall_top].model == "hard-sphere");
      check_laws(s.walls[wall_vessel], {NormalLaw::power_law, TangentialLaw::forder, false});
      CHECK(s.walls[wall_vessel].model == "forder");
    }
  }
}

TEST_CASE("bad wall models are rejected with file:line, key and what is allowed", "[scene][walls]") {
  const std::vector<BadScene> catalogue = {
      {"unknown preset, with a suggestion", "[walls.default]\nmodel = \"hardsphere\"\n",
       {"bad.toml:2:1: walls.default.model = \"hardsphere\": must be one of \"fixed\", \"grant-tabakoff\", "
        "\"forder\", \"polynomial\", \"thornton-ning\", \"power-law\", \"hard-sphere\", \"sommerfeld-huber\" "
        "(did you mean \"hard-sphere\"?)"}},
      {"unknown preset on a named wall", "[walls.vessel]\nmodel = \"thornton_ning\"\n",
       {"bad.toml:2:1: walls.vessel.model = \"thornton_ning\": must be one of", "(did you mean \"thornton-ning\"?)"}},
      {"unknown normal law", "[walls.top]\nnormal = \"friction\"\n",
       {"bad.toml:2:1: walls.top.normal = \"friction\": must be one of \"fixed\", \"grant-tabakoff\", \"forder\", "
        "\"polynomial\", \"thornton-ning\", \"power-law\""}},
      {"unknown tangential law", "[walls.top]\ntangential = \"frictoin\"\n",
       {"bad.toml:2:1: walls.top.tangential = \"frictoin\": must be one of", "(did you mean \"friction\"?)"}},
      {"unknown roughness", "[walls.top]\nroughness = \"rough\"\n",
       {"bad.toml:2:1: walls.top.roughness = \"rough\": must be one of \"none\", \"sommerfeld-huber\""}},
      {"roughness as a boolean", "[walls.top]\nroughness = true\n",
       {"bad.toml:2:1: walls.top.roughness = true: must be one of \"none\", \"sommerfeld-huber\""}},
      {"polynomial preset without coefficients", "[walls.default]\nmodel = \"polynomial\"\n",
       {"bad.toml:2:1: walls.default.model = \"polynomial\", walls.default.en_coeffs = []: "
        "the polynomial normal law needs en_coeffs, 1 to 6 numbers"}},
      {"polynomial tangential law without coefficients", "[walls.default]\nen_coeffs = [0.9]\n"
       "[walls.top]\n\ntangential = \"polynomial\"\n",
       {"bad.toml:5:1: walls.top.tangential = \"polynomial\", walls.top.et_coeffs = []: "
        "the polynomial tangential law needs et_coeffs"}},
      {"polynomial with the coefficients on another wall only",
       "[walls.default]\nmodel = \"polynomial\"\net_coeffs = [1]\n[walls.vessel]\nen_coeffs = [0.9]\n",
       {"bad.toml:2:1: walls.default.model = \"polynomial\", walls.default.en_coeffs = []: "
        "the polynomial normal law needs en_coeffs"}},
      {"coefficient array of 7", "[walls.default]\nen_coeffs = [1, 2, 3, 4, 5, 6, 7]\n",
       {"bad.toml:2:1: walls.default.en_coeffs = [1, 2, 3, 4, 5, 6, 7]: must be an array of 1 to 6 numbers"}},
      {"empty coefficient array", "[walls.top]\net_coeffs = []\n",
       {"bad.toml:2:1: walls.top.et_coeffs = []: must be an array of 1 to 6 numbers"}},
      {"coefficient array with a string", "[walls.top]\nen_coeffs = [1, \"x\"]\n",
       {"bad.toml:2:1: walls.top.en_coeffs = [1, \"x\"]: must be an array of 1 to 6 numbers"}},
      {"coefficients not an array", "[walls.top]\nen_coeffs = 0.9\n",
       {"bad.toml:2:1: walls.top.en_coeffs = 0.9: must be an array of 1 to 6 numbers"}},
      {"coefficient nan", "[walls.top]\nen_coeffs = [nan]\n",
       {"bad.toml:2:1: walls.top.en_coeffs = [nan]: each element must be a finite number"}},
      {"rough without roughness", "[walls.default]\nmodel = \"sommerfeld-huber\"\n",
       {"bad.toml:2:1: walls.default.model = \"sommerfeld-huber\", walls.default.roughness_angle = 0, "
        "walls.default.roughness_ra = 0, walls.default.roughness_rq = 0, walls.default.roughness_rsm = 0: "
        "a rough wall needs roughness_angle > 0, or roughness_ra, roughness_rq and roughness_rsm all > 0"}},
      {"rough profile without its spacing", "[walls.top]\nroughness = \"sommerfeld-huber\"\nroughness_angle = 5\n"
       "roughness_ra = 1e-5\nroughness_rq = 1e-6\n",
       {"bad.toml:2:1: walls.top.roughness = \"sommerfeld-huber\", walls.top.roughness_angle = 5, "
        "walls.top.roughness_ra = 1e-05, walls.top.roughness_rq = 1e-06, walls.top.roughness_rsm = 0",
        "a rough wall needs"}},
      {"beta0 = 2", "[walls.default]\ntangential_restitution = 2\n",
       {"bad.toml:2:1: walls.default.tangential_restitution = 2: must be >= -1 and <= 1"}},
      {"friction = -1", "[walls.vessel]\nfriction = -1\n",
       {"bad.toml:2:1: walls.vessel.friction = -1: must be >= 0 and <= 2"}},
      {"yield velocity -1 in a file", "[walls.top]\nyield_velocity = -1\n",
       {"bad.toml:2:1: walls.top.yield_velocity = -1: must be > 0 and <= 100 (m/s)"}},
      {"yield velocity too high", "[walls.top]\nyield_velocity = 150\n",
       {"bad.toml:2:1: walls.top.yield_velocity = 150: must be > 0 and <= 100 (m/s)"}},
      {"Young's modulus too low", "[walls.default]\nyoungs_modulus = 1e5\n",
       {"bad.toml:2:1: walls.default.youngs_modulus = 100000: must be >= 1e+06 and <= 1e+13 (Pa)"}},
      {"wall Young's modulus too high", "[walls.default]\nwall_youngs_modulus = 1e14\n",
       {"bad.toml:2:1: walls.default.wall_youngs_modulus = 1e+14: must be >= 1e+06 and <= 1e+13 (Pa)"}},
      {"Poisson ratio above 0.5", "[walls.default]\npoisson_ratio = 0.6\n",
       {"bad.toml:2:1: walls.default.poisson_ratio = 0.6: must be >= 0 and <= 0.5"}},
      {"wall Poisson ratio negative", "[walls.top]\nwall_poisson_ratio = -0.1\n",
       {"bad.toml:2:1: walls.top.wall_poisson_ratio = -0.1: must be >= 0 and <= 0.5"}},
      {"yield pressure too low", "[walls.top]\nyield_pressure = 1e4\n",
       {"bad.toml:2:1: walls.top.yield_pressure = 10000: must be >= 100000 and <= 1e+11 (Pa)"}},
      {"power_a = 0", "[walls.top]\npower_a = 0\n", {"bad.toml:2:1: walls.top.power_a = 0: must be > 0 and <= 10"}},
      {"power_b too high", "[walls.top]\npower_b = 3\n", {"bad.toml:2:1: walls.top.power_b = 3: must be >= 0 and <= 2"}},
      {"roughness angle too steep", "[walls.top]\nroughness_angle = 50\n",
       {"bad.toml:2:1: walls.top.roughness_angle = 50: must be >= 0 and <= 45 (deg)"}},
      {"roughness in micrometres by mistake", "[walls.top]\nroughness_ra = 25\n",
       {"bad.toml:2:1: walls.top.roughness_ra = 25: must be >= 0 and <= 0.01 (m)"}},
      {"negative roughness spacing", "[walls.top]\nroughness_rsm = -1e-5\n",
       {"bad.toml:2:1: walls.top.roughness_rsm = -1e-05: must be >= 0 and <= 0.01 (m)"}},
      {"wall key typo", "[walls.default]\nfriciton = 0.3\n",
       {"bad.toml:2:1: unknown key walls.default.friciton (did you mean \"friction\"?)"}},
  };
  for (const BadScene& c : catalogue) {
    INFO("case: " << c.what << "\n" << c.toml);
    const std::string message = rejection(c.toml);
    INFO("message: " << message);
    CHECK_FALSE(message.empty());
    for (const std::string& fragment : c.expected) CHECK_THAT(message, Contains(fragment));
  }
}

TEST_CASE("validate_scene re-checks the wall models", "[scene][walls]") {
  Scene s = parse_scene("", "scenes/w.toml");
  REQUIRE_NOTHROW(validate_scene(s));

  s.walls[wall_top].yield_velocity = -1.0;  // "derive it" stays valid ...
  CHECK_NOTHROW(validate_scene(s));
  s.walls[wall_top].yield_velocity = -0.5;  // ... no other negative value does
  CHECK(validation_error(s) == "scenes/w.toml: walls.top.yield_velocity = -0.5: must be > 0 and <= 100 (m/s)");
  s.walls[wall_top].yield_velocity = 1.0;

  s.walls[wall_vessel].power_a = -2.0;
  CHECK(validation_error(s) == "scenes/w.toml: walls.vessel.power_a = -2: must be > 0 and <= 10");
  s.walls[wall_vessel].power_a = -1.0;

  s.walls[wall_vessel].en_coeffs.assign(7, 0.1);
  CHECK(validation_error(s) ==
        "scenes/w.toml: walls.vessel.en_coeffs = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]: must be an array of 1 to 6 numbers");
  s.walls[wall_vessel].en_coeffs.clear();

  s.walls[wall_tube_rims].model = "elastic";
  CHECK_THAT(validation_error(s), Contains("scenes/w.toml: walls.tube_rims.model = \"elastic\": must be one of"));
  s.walls[wall_tube_rims].model = "fixed";

  s.walls[wall_tube_outer].normal = NormalLaw::polynomial;
  CHECK(validation_error(s) == "scenes/w.toml: walls.tube_outer.normal = \"polynomial\", walls.tube_outer.en_coeffs "
                               "= []: the polynomial normal law needs en_coeffs, 1 to 6 numbers c0.. of e_n(theta) = "
                               "sum c_k theta^k (theta in rad from the wall)");
  s.walls[wall_tube_outer].en_coeffs = {0.9, -0.1};
  CHECK_NOTHROW(validate_scene(s));

  s.walls[wall_top].rough = true;
  CHECK_THAT(validation_error(s), Contains("scenes/w.toml: walls.top.roughness = \"sommerfeld-huber\", "
                                           "walls.top.roughness_angle = 0"));
  s.walls[wall_top].roughness_angle = 4.0;
  CHECK_NOTHROW(validate_scene(s));
}

TEST_CASE("set_wall_model applies a preset to every wall and keeps the parameters", "[scene][walls]") {
  Scene s = parse_scene("[walls.default]\ne_n = 0.8\nfriction = 0.25\n[walls.distributor]\nmodel = \"forder\"\n"
                        "e_n = 0.7\n",
                        "scenes/m.toml");
  set_wall_model(s, "hard-sphere");
  for (int w = 0; w < num_walls; ++w) {
    INFO("wall " << wall_name(w));
    CHECK(s.walls[w].model == "hard-sphere");
    check_laws(s.walls[w], {NormalLaw::fixed, TangentialLaw::friction, false});
    CHECK(s.walls[w].friction == Approx(0.25));
    CHECK(s.walls[w].e_n == Approx(w == wall_distributor ? 0.7 : 0.8));
  }
  CHECK_NOTHROW(validate_scene(s));

  SECTION("an unknown preset names the allowed ones, and leaves the scene alone") {
    REQUIRE_THROWS_AS(set_wall_model(s, "hard_sphere"), SceneError);
    REQUIRE_THROWS_WITH(set_wall_model(s, "hard_sphere"),
                        "scenes/m.toml: wall model \"hard_sphere\": must be one of \"fixed\", \"grant-tabakoff\", "
                        "\"forder\", \"polynomial\", \"thornton-ning\", \"power-law\", \"hard-sphere\", "
                        "\"sommerfeld-huber\" (did you mean \"hard-sphere\"?)");
    CHECK(s.walls[wall_vessel].model == "hard-sphere");
  }
  SECTION("a preset whose parameters are missing names them, and leaves the scene alone") {
    REQUIRE_THROWS_WITH(set_wall_model(s, "polynomial"),
                        Contains("scenes/m.toml: wall model \"polynomial\": walls.vessel.normal = \"polynomial\", "
                                 "walls.vessel.en_coeffs = []: the polynomial normal law needs en_coeffs"));
    REQUIRE_THROWS_WITH(set_wall_model(s, "sommerfeld-huber"),
                        Contains("scenes/m.toml: wall model \"sommerfeld-huber\": walls.vessel.roughness = "
                                 "\"sommerfeld-huber\", walls.vessel.roughness_angle = 0"));
    for (const WallSpec& w : s.walls) {
      CHECK(w.model == "hard-sphere");
      check_laws(w, {NormalLaw::fixed, TangentialLaw::friction, false});
    }
  }
  SECTION("with the parameters there, every preset applies") {
    for (WallSpec& w : s.walls) {
      w.en_coeffs = {0.9};
      w.et_coeffs = {1.0};
      w.roughness_angle = 5.0;
    }
    for (const std::string& preset : wall_model_presets()) {
      INFO("preset " << preset);
      REQUIRE_NOTHROW(set_wall_model(s, preset));
      for (const WallSpec& w : s.walls) {
        CHECK(w.model == preset);
        check_laws(w, preset_laws().at(preset));
      }
      CHECK_NOTHROW(validate_scene(s));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// extends

TEST_CASE("extends: a variant overrides keys of its base and keeps the rest", "[scene][extends]") {
  const TempDir dir("extends-merge");
  dir.write("base.toml",
            "[run]\nseed = 5\ndt = 2e-4\n[particles]\ncount = 50\n[walls.default]\ne_n = 0.8\ne_t = 0.7\n"
            "[walls.top]\ne_n = 0.3\n[output]\ndir = \"base-out\"\n");
  const std::string variant = dir.write(
      "variant.toml", "# a variant\nextends = \"base.toml\"\n[run]\nseed = 6\n[walls.default]\nmodel = "
                      "\"hard-sphere\"\ne_t = 0.6\n[output]\ndir = \"variant-out\"\n");
  const Scene s = load_scene(variant);
  CHECK(s.source == variant);
  CHECK(s.seed == 6u);              // replaced
  CHECK(s.dt == Approx(2e-4));      // kept, same table
  CHECK(s.count == 50);             // kept, other table
  CHECK(s.output_dir == dir.path("variant-out"));   // beside the variant, which set it
  CHECK(s.walls[wall_vessel].e_n == Approx(0.8));  // deep merge of [walls.default]
  CHECK(s.walls[wall_vessel].e_t == Approx(0.6));
  CHECK(s.walls[wall_top].e_n == Approx(0.3));     // the base's named wall still overrides
  check_laws(s.walls[wall_top], {NormalLaw::fixed, TangentialLaw::friction, false});

  // parse_scene resolves extends against the directory of its source name.
  const Scene p = parse_scene("extends = \"base.toml\"\n[particles]\ncount = 9\n", dir.path("text.toml"));
  CHECK(p.count == 9);
  CHECK(p.seed == 5u);
}

TEST_CASE("extends: nested bases, paths relative to the file that names them", "[scene][extends]") {
  const TempDir dir("extends-nested");
  dir.write("root.toml", "[run]\nseed = 1\nduration = 2\n[particles]\ncount = 10\n");
  dir.write("models/mid.toml", "extends = \"../root.toml\"\n[run]\nseed = 2\n[particles]\ndiameter = 2e-3\n");
  const std::string leaf = dir.write("models/deep/leaf.toml", "extends = \"../mid.toml\"\n[run]\nseed = 3\n");
  const Scene s = load_scene(leaf);
  CHECK(s.seed == 3u);
  CHECK(s.diameter == Approx(2e-3));
  CHECK(s.count == 10);
  CHECK(s.duration == Approx(2.0));
  CHECK(s.source == leaf);
}

TEST_CASE("paths in a scene are relative to the folder of the file that sets them", "[scene][paths]") {
  const TempDir dir("paths");
  const std::string scene = dir.write("runs/scene.toml",
                                      "[lattice]\nfield_file = \"fields/../fields/gas.h5\"\n[output]\ndir = \"out/\"\n");
  const Scene s = load_scene(scene);
  CHECK(s.output_dir == dir.path("runs/out"));   // lexically normal, no trailing '/'
  CHECK(s.lattice.field_file == dir.path("runs/fields/gas.h5"));
  // Given relative, the scene's paths stay relative, to the same folder the scene is in.
  const Scene r = parse_scene("[output]\ndir = \"../out\"\n[lattice]\nfield_file = \"gas.h5\"\n", "runs/a/scene.toml");
  CHECK(r.output_dir == "runs/out");
  CHECK(r.lattice.field_file == "runs/a/gas.h5");
  // An absolute path is itself.
  const Scene a = parse_scene("[output]\ndir = \"/data/run\"\n", "runs/scene.toml");
  CHECK(a.output_dir == "/data/run");
  // A key from a base resolves against the base's folder, where it was written.
  dir.write("bases/base.toml", "[lattice]\nfield_file = \"gas.h5\"\n");
  const std::string variant = dir.write("runs/variant.toml", "extends = \"../bases/base.toml\"\n");
  CHECK(load_scene(variant).lattice.field_file == dir.path("bases/gas.h5"));
  // The command line's paths are relative to the working folder.
  CHECK(scene_path("", "out/") == "out");
  CHECK(scene_path("", "./a/../b") == "b");
}

TEST_CASE("extends does not pass output.dir on: a variant writes into a folder of its own", "[scene][extends][paths]") {
  const TempDir dir("extends-output");
  dir.write("base.toml", "[output]\ndir = \"base-out\"\nsnapshot_interval = 0.5\n");
  const std::string variant = dir.write("variant.toml", "extends = \"base.toml\"\n[run]\nseed = 2\n");
  const Scene v = load_scene(variant);
  CHECK(v.output_dir == "spoutflow-out/variant");   // the default, not base-out
  CHECK(v.snapshot_interval == 0.5);                // the rest of [output] is passed on
  CHECK(load_scene(dir.path("base.toml")).output_dir == dir.path("base-out"));
  // Two levels down, the same: the middle scene's dir is its own.
  dir.write("middle.toml", "extends = \"base.toml\"\n[output]\ndir = \"middle-out\"\n");
  const std::string leaf = dir.write("leaf.toml", "extends = \"middle.toml\"\n");
  CHECK(load_scene(leaf).output_dir == "spoutflow-out/leaf");
  CHECK(default_output_dir("scenes/wurster_forder.toml") == "spoutflow-out/wurster_forder");
}

TEST_CASE("extends: errors name the file and line where the key is", "[scene][extends]") {
  const TempDir dir("extends-errors");
  const std::string base = dir.write("base.toml", "# base\n[run]\nseed = 3\ndt = -1\n");
  const std::string variant = dir.write("variant.toml", "extends = \"base.toml\"\n[run]\nseed = 4\n");
  CHECK(load_error(variant) == base + ":4:1: run.dt = -1: must be >= 1e-09 and <= 1 (s)");

  // The variant's value replaces the bad one, and then nothing is wrong.
  const std::string fixed = dir.write("fixed.toml", "extends = \"base.toml\"\n[run]\ndt = 1e-4\n");
  CHECK(load_error(fixed).empty());

  // A bad key of the variant is reported in the variant.
  const std::string bad_variant = dir.write("bad_variant.toml", "extends = \"fixed.toml\"\n\n[run]\ndt = 7\n");
  CHECK(load_error(bad_variant) == bad_variant + ":4:1: run.dt = 7: must be >= 1e-09 and <= 1 (s)");

  // A rule between keys of two files points at the first key, in its own file.
  dir.write("long.toml", "[run]\n\nduration = 0.5\n");
  const std::string warm = dir.write("warm.toml", "extends = \"long.toml\"\n[run]\nwarmup = 0.5\n");
  CHECK(load_error(warm) == warm + ":3:1: run.warmup = 0.5, run.duration = 0.5: warmup must be < duration");
  const std::string dur = dir.write("dur.toml", "extends = \"warm.toml\"\n[run]\nduration = 0.4\n");
  CHECK(load_error(dur) == warm + ":3:1: run.warmup = 0.5, run.duration = 0.4: warmup must be < duration");

  // Wall rules too: the preset in the base, the missing coefficients named there.
  const std::string poly = dir.write("poly.toml", "[walls.default]\n\nmodel = \"polynomial\"\n");
  const std::string uses = dir.write("uses_poly.toml", "extends = \"poly.toml\"\n[walls.top]\nen_coeffs = [1]\n");
  CHECK_THAT(load_error(uses), Contains(poly + ":3:1: walls.default.model = \"polynomial\", "
                                               "walls.default.en_coeffs = []: the polynomial normal law"));

  // Unknown keys and syntax errors of a base are reported in the base.
  const std::string typo = dir.write("typo.toml", "[particles]\ndiamter = 1e-3\n");
  CHECK(load_error(dir.write("on_typo.toml", "extends = \"typo.toml\"\n")) ==
        typo + ":2:1: unknown key particles.diamter (did you mean \"diameter\"?)");
  const std::string syntax = dir.write("syntax.toml", "[run]\ndt = \n");
  CHECK_THAT(load_error(dir.write("on_syntax.toml", "extends = \"syntax.toml\"\n")),
             Contains(syntax + ":2:") && Contains("TOML syntax error"));
}

TEST_CASE("extends: missing bases, cycles, depth and bad values", "[scene][extends]") {
  const TempDir dir("extends-bad");
  const std::string missing = dir.write("missing.toml", "# no base\n\nextends = \"x.toml\"\n");
  const std::string resolved = std::filesystem::absolute(dir.path("x.toml")).lexically_normal().string();
  CHECK(load_error(missing) ==
        missing + ":3:1: extends = \"x.toml\": cannot open scene file x.toml (resolved to " + resolved + ")");

  const std::string a = dir.write("a.toml", "extends = \"b.toml\"\n");
  const std::string b = dir.write("b.toml", "# b\n\nextends = \"a.toml\"\n[run]\nseed = 1\n");
  CHECK(load_error(a) == b + ":3:1: extends = \"a.toml\": extends cycle: " + a + " -> " + b + " -> " + a);
  const std::string self = dir.write("self.toml", "extends = \"./self.toml\"\n");
  CHECK(load_error(self) == self + ":1:1: extends = \"./self.toml\": extends cycle: " + self + " -> " + self);

  // A chain of 8 bases is fine, 9 is too deep.
  dir.write("level0.toml", "[particles]\ncount = 8\n");
  for (int i = 1; i <= 9; ++i)
    dir.write("level" + std::to_string(i) + ".toml", "extends = \"level" + std::to_string(i - 1) + ".toml\"\n");
  CHECK(load_scene(dir.path("level8.toml")).count == 8);
  CHECK_THAT(load_error(dir.path("level9.toml")),
             Contains(dir.path("level1.toml") + ":1:1: extends = \"level0.toml\": more than 8 levels of extends: " +
                      dir.path("level9.toml") + " -> "));

  CHECK_THAT(rejection("extends = 5\n"),
             Contains("bad.toml:1:1: extends = 5: must be a non-empty string, the base scene file"));
  CHECK_THAT(rejection("extends = \"\"\n"), Contains("bad.toml:1:1: extends = \"\": must be a non-empty string"));
  CHECK_THAT(rejection("[run]\nextends = \"wurster.toml\"\n"), Contains("bad.toml:2:1: unknown key run.extends"));
  CHECK_THAT(rejection("extend = \"wurster.toml\"\n"),
             Contains("bad.toml:1:1: unknown key extend (did you mean \"extends\"?)"));
  const std::string to_dir = dir.write("to_dir.toml", "extends = \".\"\n");
  CHECK(load_error(to_dir) == to_dir + ":1:1: extends = \".\": cannot open scene file . (resolved to " +
                                  std::filesystem::path(to_dir).parent_path().string() +   // the folder, no trailing '/'
                                  ", a directory)");
}

// ---------------------------------------------------------------------------------------------
// The repository's scenes

TEST_CASE("every scene of the repository loads, and the variants have their laws", "[scene][files]") {
  const std::filesystem::path scenes = std::filesystem::path(SPOUTFLOW_SOURCE_DIR) / "scenes";
  REQUIRE(std::filesystem::is_directory(scenes));
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(scenes))
    if (e.path().extension() == ".toml") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  REQUIRE(std::find(files.begin(), files.end(), "wurster.toml") != files.end());
  for (const std::string& f : files) {
    INFO("scene " << f);
    CHECK(load_error((scenes / f).string()) == "");
  }

  const Scene flagship = load_scene((scenes / "wurster.toml").string());
  for (const WallSpec& w : flagship.walls) check_laws(w, preset_laws().at("fixed"));
  CHECK(flagship.output_dir == "spoutflow-out/wurster");

  const std::vector<std::string> variants = {"grant-tabakoff", "forder",      "thornton-ning",
                                             "power-law",      "hard-sphere", "sommerfeld-huber"};
  for (const std::string& preset : variants) {
    INFO("variant " << preset);
    const std::string file = "wurster_" + preset + ".toml";
    REQUIRE(std::find(files.begin(), files.end(), file) != files.end());
    const Scene s = load_scene((scenes / file).string());
    CHECK(s.output_dir == "spoutflow-out/wurster_" + preset);   // its own, not the flagship's
    for (int w = 0; w < num_walls; ++w) {
      INFO("wall " << wall_name(w));
      CHECK(s.walls[w].model == preset);
      check_laws(s.walls[w], preset_laws().at(preset));
      CHECK(s.walls[w].e_n == flagship.walls[w].e_n);  // inherited, the distributor's 0.7 included
      CHECK(s.walls[w].e_t == flagship.walls[w].e_t);
    }
    // Everything but the walls and the output is the flagship's.
    CHECK(s.count == flagship.count);
    CHECK(s.dt == flagship.dt);
    CHECK(s.spout_velocity == flagship.spout_velocity);
    CHECK(s.geometry.tube_gap == flagship.geometry.tube_gap);
  }

  const Scene hs = load_scene((scenes / "wurster_hard-sphere.toml").string());
  CHECK(hs.walls[wall_vessel].friction == Approx(0.3));
  CHECK(hs.walls[wall_vessel].tangential_restitution == 0.0);
  const Scene sh = load_scene((scenes / "wurster_sommerfeld-huber.toml").string());
  CHECK(sh.walls[wall_tube_inner].friction == Approx(0.3));
  CHECK(sh.walls[wall_tube_inner].roughness_ra == Approx(25e-6));
  CHECK(sh.walls[wall_tube_inner].roughness_rq == Approx(1e-6));
  CHECK(sh.walls[wall_tube_inner].roughness_rsm == Approx(10e-6));
  const Scene pl = load_scene((scenes / "wurster_power-law.toml").string());
  for (int w = 0; w < num_walls; ++w) CHECK(pl.walls[w].power_a == Approx(flagship.walls[w].e_n));
  CHECK(pl.walls[wall_vessel].power_b == Approx(0.25));
  const Scene tn = load_scene((scenes / "wurster_thornton-ning.toml").string());
  CHECK(tn.walls[wall_top].yield_velocity == -1.0);  // derived from the materials
  CHECK(tn.walls[wall_top].yield_pressure == Approx(1e9));
  CHECK(tn.walls[wall_top].youngs_modulus == Approx(70e9));
  CHECK(tn.walls[wall_top].wall_youngs_modulus == Approx(200e9));
}
