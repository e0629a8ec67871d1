// test_scene.cpp: the scene loader: a full scene read back field by field, a catalogue of bad
// scenes each rejected with FILE:LINE, key and the allowed range, validate_scene after an
// override, and load_scene on files.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scene.hpp"

using namespace spoutflow;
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

std::string validation_error(const Scene& s) {
  try {
    validate_scene(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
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
  CHECK(s.output_dir == d.output_dir);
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
       {"bad.toml:2:1: run.integrator = \"rk9\": must be one of \"exponential\", \"euler\""}},
      {"unknown precision", "[run]\nprecision = \"half\"\n",
       {"bad.toml:2:1: run.precision = \"half\": must be one of \"float\", \"double\""}},
      {"number for a choice", "[particles]\ndrag = 1\n",
       {"bad.toml:2:1: particles.drag = 1: must be one of \"schiller-naumann\", \"stokes\", \"none\""}},
      {"zero viscosity", "[gas]\nviscosity = 0\n", {"bad.toml:2:1: gas.viscosity = 0: must be > 0 and <= 1 (Pa s)"}},
      {"annulus velocity too high", "[gas]\nannulus_velocity = 60\n",
       {"bad.toml:2:1: gas.annulus_velocity = 60: must be >= -50 and <= 50 (m/s)"}},
      {"negative gap inflow", "[gas]\ngap_inflow = -1\n", {"bad.toml:2:1: gas.gap_inflow = -1: must be >= 0 (m/s)"}},
      {"empty output dir", "[output]\ndir = \"\"\n", {"bad.toml:2:1: output.dir = \"\": must be a non-empty string"}},
      {"warmup >= duration", "[run]\nduration = 0.5\nwarmup = 0.5\n",
       {"bad.toml:3:1: run.warmup = 0.5, run.duration = 0.5: warmup must be < duration"}},
      {"warmup >= steps * dt", "[run]\nsteps = 100\ndt = 1e-4\nwarmup = 0.02\n",
       {"bad.toml:4:1: run.warmup = 0.02, run.steps = 100, run.dt = 0.0001",
        "must be < the simulated time steps * dt = 0.01 s"}},
      {"sample interval below dt", "[run]\ndt = 1e-3\nsample_interval = 1e-4\n",
       {"bad.toml:3:1: run.sample_interval = 0.0001, run.dt = 0.001: sample_interval must be >= dt"}},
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
             Contains("run.integrator = \"<invalid>\": must be one of \"exponential\", \"euler\""));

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
