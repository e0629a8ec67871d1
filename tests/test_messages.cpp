// test_messages.cpp: what a user reads: the scene keys as `spoutflow keys` documents them (from
// the loader's schema and a default Scene), on/off keys given as TOML booleans, the remedy of an
// unstable lattice without a subgrid model, and the run's zone table for an empty zone.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "lattice_units.hpp"
#include "scene.hpp"
#include "scene_keys.hpp"
#include "scene_setup.hpp"
#include "summary.hpp"

using namespace spoutflow;
using Catch::Matchers::Contains;

namespace {

const SceneKeyDoc* find_doc(const std::vector<SceneKeyDoc>& docs, const std::string& table, const std::string& key) {
  for (const SceneKeyDoc& d : docs)
    if (d.table == table && d.key == key) return &d;
  return nullptr;
}

std::string rejection(const std::string& text) {
  try {
    (void)parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("scene keys: every key of the schema is documented with a meaning and a type and a range", "[keys]") {
  const std::vector<SceneKeyDoc> docs = scene_key_docs();
  REQUIRE(docs.size() > 100);   // 8 tables of their own, [walls.default] and one per wall
  for (const SceneKeyDoc& d : docs) {
    INFO(d.table + "." + d.key);
    CHECK(!d.meaning.empty());
    CHECK(!d.type.empty());
    CHECK(!d.range.empty());
    CHECK(!d.default_value.empty());
  }
  // Each documented key is one the loader takes, and its documented default is the value a scene
  // without it has: a file that sets just that key to it parses to the default scene.
  const std::string defaults = scene_state_text(Scene{});
  for (const SceneKeyDoc& d : docs) {
    if (d.default_value == "unset") continue;
    const std::string text = "[" + d.table + "]\n" + d.key + " = " + d.default_value + "\n";
    INFO(text);
    Scene s;
    REQUIRE_NOTHROW(s = parse_scene(text, "one.toml"));
    CHECK(scene_state_text(s) == defaults);
    // the keys a checkpoint does not compare
    CHECK(s.duration == Scene{}.duration);
    CHECK(s.steps == Scene{}.steps);
    CHECK(s.sort_interval == Scene{}.sort_interval);
    CHECK(s.statistics.precision == Scene{}.statistics.precision);
    if (d.table == "output") {
      CHECK(s.output_dir == "spoutflow-out/one");   // the default: named after the scene
      CHECK(s.snapshot_interval == Scene{}.snapshot_interval);
      CHECK(s.checkpoint == Scene{}.checkpoint);
    }
  }
  CHECK(find_doc(docs, "statistics", "precision"));
  CHECK(find_doc(docs, "walls.top", "roughness_rsm"));
  CHECK_FALSE(find_doc(docs, "run", "no_such_key"));
}

TEST_CASE("scene keys: the defaults are those of a default Scene (the README's minimal scene)", "[keys]") {
  const std::vector<SceneKeyDoc> docs = scene_key_docs();
  auto default_of = [&docs](const char* table, const char* key) {
    const SceneKeyDoc* d = find_doc(docs, table, key);
    REQUIRE(d);
    return d->default_value;
  };
  // README "A minimal scene": 100 000 particles, dt 1e-4 s, the analytic gas, e_n 0.9, e_t 1.0
  CHECK(default_of("particles", "count") == "100000");
  CHECK(default_of("run", "dt") == "0.0001");
  CHECK(default_of("run", "duration") == "1");
  CHECK(default_of("gas", "model") == "\"analytic\"");
  CHECK(default_of("walls.default", "e_n") == "0.9");
  CHECK(default_of("walls.default", "e_t") == "1");
  CHECK(default_of("walls.vessel", "model") == "\"fixed\"");
  CHECK(default_of("output", "dir") == "unset");   // spoutflow-out/<scene name>: derived from the file
  // a derived value is "unset", not the -1 that stands for it in the Scene
  CHECK(default_of("gas", "gap_inflow") == "unset");
  CHECK(default_of("lattice", "field_file") == "unset");
  CHECK(default_of("walls.default", "en_coeffs") == "unset");
  const SceneKeyDoc* rest = find_doc(docs, "run", "rest_speed");
  REQUIRE(rest);
  CHECK(rest->unit == "m/s");
  CHECK(rest->range == "> 0 and <= 1");
  CHECK(find_doc(docs, "statistics", "tracking")->range == "\"off\", \"on\" (or false, true)");
}

TEST_CASE("scene keys: the Markdown page has the codes of the snapshots and the terms of the output", "[keys]") {
  const std::string md = scene_keys_text(true);
  CHECK_THAT(md, Contains("| 0 | `draft_tube` |"));
  CHECK_THAT(md, Contains("| 3 | `fountain` |"));
  CHECK_THAT(md, Contains("| -1 | none |"));
  CHECK_THAT(md, Contains("| 5 | `top` |"));
  CHECK_THAT(md, Contains("**truncated particle-steps**"));
  CHECK_THAT(md, Contains("budget of 32 wall impacts or 512 wall-distance evaluations"));
  CHECK_THAT(md, Contains("**resting contacts**"));
  CHECK_THAT(md, Contains("**free**"));
  CHECK_THAT(md, Contains("of 4096 pilot points"));
  CHECK_THAT(md, Contains("### [walls.default]"));
  CHECK_THAT(md, Contains("| `rest_speed` | number | m/s | > 0 and <= 1 | 0.01 |"));
  // the named walls share [walls.default]'s keys and defaults: listed by name, not repeated
  CHECK_THAT(md, Contains("`[walls.vessel]`, `[walls.tube_inner]`"));
  CHECK(md.find("### [walls.vessel]") == std::string::npos);
  const std::string text = scene_keys_text(false);
  CHECK_THAT(text, Contains("[lattice]"));
  CHECK_THAT(text, Contains("largest inlet velocity in lattice units"));
}

TEST_CASE("on/off keys take TOML booleans and other choices do not", "[keys][scene]") {
  CHECK_FALSE(parse_scene("[statistics]\ntracking = false\nprofiles = false\n", "b.toml").statistics.tracking);
  CHECK_FALSE(parse_scene("[statistics]\nprofiles = false\n", "b.toml").statistics.profiles);
  CHECK(parse_scene("[statistics]\ntracking = true\n", "b.toml").statistics.tracking);
  CHECK(parse_scene("[statistics]\ntracking = \"on\"\n", "b.toml").statistics.tracking);
  // the message of a wrong type says that booleans are allowed
  CHECK(rejection("[statistics]\ntracking = 1\n") ==
        "bad.toml:2:1: statistics.tracking = 1: must be one of \"off\", \"on\" (or false, true)");
  // roughness is a choice of models, not a switch: true would not say which
  CHECK(rejection("[walls.default]\nroughness = true\n") ==
        "bad.toml:2:1: walls.default.roughness = true: must be one of \"none\", \"sommerfeld-huber\"");
  CHECK(rejection("[output]\ncheckpoint = false\n") ==
        "bad.toml:2:1: output.checkpoint = false: must be one of \"end\", \"none\"");
}

TEST_CASE("an unstable lattice without a subgrid model is told to refine to a dx that then passes", "[lattice]") {
  LatticeUnitsInput in;
  in.cells_across = 32;
  in.length_across = 0.2;   // dx = 6.25e-3 m, the case
  in.u_max = 30.0;
  in.u_lb_max = 0.1;
  in.smagorinsky = 0.0;
  double dx_max = 0.0;
  try {
    make_lattice_units(in);
    FAIL("no LatticeSetupError");
  } catch (const LatticeSetupError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK_THAT(m, Contains("refine the lattice to dx <= "));
    CHECK_THAT(m, Contains("(it is 0.00625 m;"));
    CHECK(m.find("coarsen") == std::string::npos);
    dx_max = e.refine_to_dx;
  }
  CHECK(dx_max > 0.0);
  CHECK(dx_max < 0.2 / 32);   // finer than now
  // the dx it names passes, a slightly coarser one does not
  in.dx = 0.999 * dx_max;
  CHECK_NOTHROW(make_lattice_units(in));
  in.dx = 1.01 * dx_max;
  CHECK_THROWS_AS(make_lattice_units(in), LatticeSetupError);
}

TEST_CASE("the scene's refusal of smagorinsky = 0 names cells_across and its limit", "[lattice][scene]") {
  Scene s = parse_scene("[gas]\nmodel = \"lattice\"\n[lattice]\nsmagorinsky = 0\n", "nosgs.toml");
  try {
    check_runnable(s);
    FAIL("no SceneError");
  } catch (const SceneError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK_THAT(m, Contains("nosgs.toml: [lattice] (cells_across = 32, mach_limit = 0.1, smagorinsky = 0)"));
    CHECK_THAT(m, Contains("refine the lattice to dx <= "));
    CHECK_THAT(m, Contains("lattice.cells_across >= "));
    CHECK_THAT(m, Contains("beyond the key's limit of 1024: set lattice.smagorinsky > 0"));
  }
}

// The refusals drawn from the measured stability map (perf/RESULTS.md 11, 12): at the spout
// jet's tau0 - 1/2 ~ 2e-5 the region where every measured point blew up is refused, each with
// the key to change; its edges (the measured stable points) and the override are not.
TEST_CASE("a subgrid-held jet lattice in the measured unstable region is refused, its stable edges are not",
          "[lattice][scene]") {
  auto scene = [](const std::string& lattice, const std::string& mach = "0.08") {
    return parse_scene("[gas]\nmodel = \"lattice\"\nnozzle_velocity = 30.0\n[geometry]\nvessel_diameter = 0.15\n"
                       "nozzle_diameter = 0.03\n[lattice]\nmach_limit = " + mach + "\n" + lattice,
                       "map.toml");
  };
  auto refusal = [](const Scene& s) -> std::string {
    try {
      check_lattice(s);
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  const std::string trt = refusal(scene("cells_across = 24\nsmagorinsky = 0.1\n"));
  INFO(trt);
  CHECK_THAT(trt, Contains("map.toml: [lattice] (cells_across = 24"));
  CHECK_THAT(trt, Contains("with collision = \"trt\" a smagorinsky <= 0.1 was unstable"));
  CHECK_THAT(trt, Contains("allowed smagorinsky > 0.1 (0.18 was stable at 24-40 cells), or lattice.collision = "
                           "\"regularized\""));
  const std::string rr = refusal(scene("cells_across = 24\nsmagorinsky = 0.02\ncollision = \"regularized\"\n"));
  INFO(rr);
  CHECK_THAT(rr, Contains("allowed smagorinsky >= 0.05"));
  const std::string fine = refusal(scene("cells_across = 48\nsmagorinsky = 0.18\n"));
  INFO(fine);
  CHECK_THAT(fine, Contains("the jet through 9.6 cells across the nozzle was unstable"));
  CHECK_THAT(fine, Contains("or lattice.cells_across <= 40"));
  // the measured stable points, the regularised operator where TRT is refused, and the override
  CHECK(refusal(scene("cells_across = 24\nsmagorinsky = 0.18\n")).empty());
  CHECK(refusal(scene("cells_across = 40\nsmagorinsky = 0.18\n")).empty());
  CHECK(refusal(scene("cells_across = 48\nsmagorinsky = 0.18\ncollision = \"regularized\"\n")).empty());
  CHECK(refusal(scene("cells_across = 24\nsmagorinsky = 0.05\ncollision = \"regularized\"\n")).empty());
  CHECK(refusal(scene("cells_across = 24\nsmagorinsky = 0.1\nstability_refusals = \"off\"\n")).empty());
  // the default subgrid constant is on the stable side of the map
  CHECK(refusal(scene("cells_across = 32\n")).empty());
  // only the measured region: between it and the stable points, at Mach limits not mapped, and
  // where the gas's viscosity holds the lattice (a slow jet on a fine lattice, 19 cells across
  // the nozzle, dt 5e-4 s: tau - 1/2 = 3 nu dt / dx^2 = 0.0092)
  CHECK(refusal(scene("cells_across = 24\nsmagorinsky = 0.12\n")).empty());
  CHECK(refusal(scene("cells_across = 24\nsmagorinsky = 0.1\n", "0.05")).empty());
  CHECK(refusal(scene("cells_across = 48\nsmagorinsky = 0.25\n")).empty());
  CHECK(refusal(scene("cells_across = 48\nsmagorinsky = 0.18\n", "0.05")).empty());
  CHECK(refusal(parse_scene("[run]\ndt = 5e-4\n[gas]\nmodel = \"lattice\"\nnozzle_velocity = 0.2\n"
                            "annulus_velocity = 0.01\n[geometry]\nvessel_diameter = 0.15\nnozzle_diameter = 0.03\n"
                            "[lattice]\ncells_across = 96\nmach_limit = 0.08\nsmagorinsky = 0.02\n",
                            "slow.toml"))
            .empty());
}

TEST_CASE("the run's zone table prints a dash for an empty zone and numbers for a sampled one", "[summary]") {
  RunResult r;
  r.zones[zone_tube].samples = 100;
  r.zones[zone_tube].fraction = 1.0;
  r.zones[zone_tube].mean_vz = 1.5;
  r.zones[zone_tube].std_vz = 0.25;
  r.zones[zone_tube].impacts = 3;
  r.zones[zone_tube].mean_e_n = 0.9;
  r.zones[zone_tube].mean_e_t = 1.0;
  std::ostringstream os;
  print_summary(r, os);
  const std::string out = os.str();
  auto row = [&out](const std::string& zone) {
    const std::size_t at = out.find("  " + zone + " ");
    REQUIRE(at != std::string::npos);
    return out.substr(at, out.find('\n', at) - at);
  };
  INFO(out);
  const std::string tube = row("draft_tube"), fountain = row("fountain");
  CHECK_THAT(tube, Contains("+1.5000"));
  CHECK_THAT(tube, Contains("0.900"));
  CHECK(tube.find("\u2014") == std::string::npos);
  // share 0.0 % is a measurement; the mean, median, std, e_n and e_t of no sample are not
  CHECK_THAT(fountain, Contains("0.0%"));
  CHECK(fountain.find("0.000 ") == std::string::npos);
  std::size_t dashes = 0;
  for (std::size_t at = fountain.find("\u2014"); at != std::string::npos; at = fountain.find("\u2014", at + 1)) ++dashes;
  CHECK(dashes == 5);
  // the columns stay aligned: a dash takes one column, as wide as the number it stands for
  auto columns = [](const std::string& s) {
    std::size_t n = 0;
    for (const char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
    return n;
  };
  CHECK(columns(fountain) == columns(tube));
}
