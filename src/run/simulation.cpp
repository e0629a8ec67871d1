// simulation.cpp: run_scene and the one-pass sweep's entry, the checks every run passes before it
// starts, and the choice of precision (each precision's instantiations live in their own
// translation unit).
#include "simulation.hpp"

#include "collective_failure.hpp"
#include "communicator.hpp"
#include "scene_setup.hpp"
#include "summary.hpp"

namespace spoutflow {

RunResult run_float(const Scene& s, const RunOptions& o);    // simulation_float.cpp
RunResult run_double(const Scene& s, const RunOptions& o);   // simulation_double.cpp
std::vector<RunResult> run_pass_float(const std::vector<Scene>& m, const RunOptions& o);    // one_pass_float.cpp
std::vector<RunResult> run_pass_double(const std::vector<Scene>& m, const RunOptions& o);   // one_pass_double.cpp

namespace {
// check_runnable on several ranks: the memory of this node is judged for its ranks' blocks of
// particles and their copies of the gas (each rank holds the whole lattice and, stepping on z
// slabs, its slab: 1/R more), the rest for the whole scene.
double check_runnable_on_ranks(const Scene& s, const Communicator& ranks) {
  validate_scene(s);
  const double free = check_injection_region(s);
  Scene share = s;
  share.count = std::int64_t(IdBlock::of(std::uint64_t(s.count), 0, ranks.size()).count) * ranks.node_size();
  try {
    check_memory(share);
    check_lattice(share, double(ranks.node_size()) * (1.0 + 1.0 / double(ranks.size())));
  } catch (const ResourceError& e) {
    throw ResourceError("the " + std::to_string(ranks.node_size()) + " ranks on this node (" + std::to_string(share.count) +
                        " of the " + std::to_string(s.count) + " particles): " + e.what() + " (or run on more nodes)");
  }
  return free;
}
}  // namespace

double check_scene_run(const Scene& s) {
  const Communicator& ranks = Communicator::world();
  double free = 0.0;
  collectively(ranks, [&] {
    if (ranks.size() > 1) {
      free = check_runnable_on_ranks(s, ranks);
    } else {
      free = check_runnable(s);
    }
  });
  return free;
}

RunResult run_scene(const Scene& s, const RunOptions& opts) {
  check_scene_run(s);
  const Communicator& ranks = Communicator::world();
  collectively(ranks, [&] {
    if (opts.write_outputs && ranks.root()) prepare_output_dir(s.output_dir);
  });
  return s.precision == Precision::float32 ? run_float(s, opts) : run_double(s, opts);
}

std::string one_pass_wall_class(const Scene& s) {
  if (all_walls_fixed(s)) return "fixed";
  return wall_model_set<double>(s).any_rotation() ? "models with spin" : "models";
}

std::string one_pass_refusal(const std::vector<Scene>& members) {
  if (members.empty()) return "no members";
  const Scene& first = members.front();
  if (first.gas == GasKind::lattice && first.lattice.coupling != Coupling::frozen)
    return "lattice.coupling = \"" + std::string(to_string(first.lattice.coupling)) +
           "\": the particles change the gas, so each member needs its own";
  if (first.snapshot_interval > 0) return "snapshots are asked for (a one-pass sweep writes none)";
  const std::string state = scene_state_text(first), walls = one_pass_wall_class(first);
  for (const Scene& m : members) {
    Scene same_walls = m;
    same_walls.walls = first.walls;
    if (scene_state_text(same_walls) != state || m.total_steps() != first.total_steps() ||
        m.sort_interval != first.sort_interval || m.snapshot_interval != first.snapshot_interval)
      return m.output_dir + " differs from " + first.output_dir + " in a key outside [walls]";
    if (one_pass_wall_class(m) != walls)
      return m.output_dir + "'s walls take the " + one_pass_wall_class(m) + " push, " + first.output_dir + "'s the " + walls;
  }
  return "";
}

std::vector<RunResult> run_scenes_one_pass(const std::vector<Scene>& members, const RunOptions& opts) {
  if (const std::string why = one_pass_refusal(members); !why.empty()) throw SceneError("one pass: " + why);
  for (const Scene& m : members) {
    check_runnable(m);
    if (opts.write_outputs) prepare_output_dir(m.output_dir);
  }
  Scene together = members.front();   // the store holds every member's particles
  together.count *= std::int64_t(members.size());
  try {
    check_memory(together);
  } catch (const ResourceError& e) {
    throw ResourceError("one pass of " + std::to_string(members.size()) + " members: " + e.what() +
                        " (or sweep fewer members at once)");
  }
  return members.front().precision == Precision::float32 ? run_pass_float(members, opts) : run_pass_double(members, opts);
}

}  // namespace spoutflow
