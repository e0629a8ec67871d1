// test_sweep.cpp: scene keys set on the command line (--set KEY=VALUE, src/scene/scene.cpp) and the
// sweep's grid (src/cli/sweep.hpp): values, ranges, combinations, which sweeps keep the gas, and the
// messages for bad input.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "scene.hpp"
#include "spout_bed.hpp"
#include "sweep.hpp"

using namespace spoutflow;

namespace {
const char* base_scene = "[walls.default]\nmodel = \"fixed\"\ne_n = 0.8\n[output]\ndir = \"out\"\n";

std::string refusal(const std::vector<std::string>& settings) {
  try {
    (void)parse_scene(base_scene, "dir/base.toml", settings);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("keys set with --set merge over the file's: a bare word as a string, a path from the working folder", "[scene][sweep]") {
  const Scene plain = parse_scene(base_scene, "dir/base.toml");
  CHECK(plain.walls[wall_vessel].e_n == 0.8);
  CHECK(plain.output_dir == "dir/out");
  const Scene s = parse_scene(base_scene, "dir/base.toml",
                              {"walls.vessel.e_n=0.55", "walls.top.model=forder", "output.dir=runs/a", "run.seed=7"});
  CHECK(s.walls[wall_vessel].e_n == 0.55);
  CHECK(s.walls[wall_tube_inner].e_n == 0.8);   // the default stays for the other walls
  CHECK(s.walls[wall_top].model == "forder");
  CHECK(s.output_dir == "runs/a");               // relative to the working folder, not dir/
  CHECK(s.seed == 7);
  // A later --set of the same key wins.
  CHECK(parse_scene(base_scene, "b.toml", {"walls.vessel.e_n=0.5", "walls.vessel.e_n=0.6"}).walls[wall_vessel].e_n == 0.6);
}

TEST_CASE("keys set with --set: what is no key, no value or out of range is refused, naming --set", "[scene][sweep]") {
  CHECK(refusal({"walls.vessel.e_n=1.5"}) == "--set: walls.vessel.e_n = 1.5: must be >= 0 and <= 1");
  CHECK(refusal({"walls.vesel.e_n=0.5"}).find("--set: unknown table walls.vesel (did you mean \"vessel\"?)") == 0);
  CHECK(refusal({"e_n"}).find("--set e_n: must be KEY=VALUE") == 0);
  CHECK(refusal({"walls.vessel.e_n="}).find("--set walls.vessel.e_n=: must be KEY=VALUE") == 0);
  CHECK(refusal({"walls..e_n=1"}).find("must be KEY=VALUE") != std::string::npos);
  CHECK(refusal({"walls.vessel.e_n=fast"}).find("walls.vessel.e_n") != std::string::npos);   // a string where a number goes
}

TEST_CASE("sweep axes: lists, LO:HI:N ranges, combinations with the last key fastest", "[sweep]") {
  const SweepAxis a = parse_sweep_axis("walls.vessel.e_n=0.5,0.7,0.9");
  CHECK(a.key == "walls.vessel.e_n");
  CHECK(a.values == std::vector<std::string>{"0.5", "0.7", "0.9"});
  // 0.5 + 0.1 k, written as the shortest decimals that read back exactly (0.7, not 0.70000000000000007)
  CHECK(parse_sweep_axis("walls.vessel.e_n=0.5:0.9:5").values == std::vector<std::string>{"0.5", "0.6", "0.7", "0.8", "0.9"});
  CHECK(parse_sweep_axis("x.y=[0, 0, 1],[1, 2, 3],\"a,b\"").values ==
        std::vector<std::string>{"[0, 0, 1]", "[1, 2, 3]", "\"a,b\""});
  const auto members = sweep_members({parse_sweep_axis("walls.vessel.e_n=0.5,0.9"), parse_sweep_axis("walls.top.e_t=0.1:0.3:3")});
  REQUIRE(members.size() == 6);
  CHECK(members[0] == std::vector<std::string>{"walls.vessel.e_n=0.5", "walls.top.e_t=0.1"});
  CHECK(members[1] == std::vector<std::string>{"walls.vessel.e_n=0.5", "walls.top.e_t=0.2"});
  CHECK(members[5] == std::vector<std::string>{"walls.vessel.e_n=0.9", "walls.top.e_t=0.3"});
  CHECK(member_value(members[4], "walls.top.e_t") == "0.2");
  CHECK(member_value(members[4], "walls.top") == "");
  // Every member parses as a scene with its keys set.
  const Scene s = parse_scene(base_scene, "b.toml", members[4]);
  CHECK(s.walls[wall_vessel].e_n == 0.9);
  CHECK(s.walls[wall_top].e_t == 0.2);
}

TEST_CASE("sweep axes: bad ranges and lists are refused, and which sweeps keep a frozen gas", "[sweep]") {
  const auto message = [](const std::string& arg) {
    try {
      (void)parse_sweep_axis(arg);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message("walls.vessel.e_n=0.5:0.9:1") == "--set walls.vessel.e_n=0.5:0.9:1: N = 1 must be a whole number in [2, 1000]");
  CHECK(message("walls.vessel.e_n=0.5:0.9:2.5").find("must be a whole number") != std::string::npos);
  CHECK(message("walls.vessel.e_n=a:0.9:3").find("LO:HI:N needs three numbers") != std::string::npos);
  CHECK(message("walls.vessel.e_n=0.5,,0.9") == "--set walls.vessel.e_n=0.5,,0.9: an empty value in the list");
  CHECK(message("walls.vessel.e_n").find("must be KEY=V1,V2,... or KEY=LO:HI:N") != std::string::npos);
  CHECK(sweep_keeps_gas({parse_sweep_axis("walls.vessel.e_n=0.5,0.9"), parse_sweep_axis("particles.diameter=1e-3,2e-3")}));
  CHECK_FALSE(sweep_keeps_gas({parse_sweep_axis("walls.vessel.e_n=0.5,0.9"), parse_sweep_axis("lattice.cells_across=16,24")}));
  CHECK_FALSE(sweep_keeps_gas({parse_sweep_axis("geometry.tube_gap=0.01,0.02")}));
  CHECK(sweep_keeps_gas({parse_sweep_axis("run.seed=1,2,3")}));
  CHECK_FALSE(sweep_keeps_gas({parse_sweep_axis("run.dt=1e-4,5e-4")}));          // the lattice's substeps follow it
  CHECK_FALSE(sweep_keeps_gas({parse_sweep_axis("run.precision=float,double")}));  // and its real type
}
