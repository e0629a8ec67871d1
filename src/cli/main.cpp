// main.cpp: the `spoutflow` command line: run a scene, compare wall models, sweep keys, fit keys to
// measurements, validate a scene, list the scene keys, print the version.
// Exit codes: 0 success, 2 bad input (scene or command line), 3 numerical failure (particles
// became non-finite or ended inside a wall), 4 I/O failure, 5 not enough memory.
// Under mpirun every rank runs `run` on its block of the particles; only the first rank prints
// and writes, and a failure on any rank ends every rank with its code and one message.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "collective_failure.hpp"
#include "communicator.hpp"
#include "json_text.hpp"
#include "kokkos_session.hpp"
#include "output_folder.hpp"
#include "scene.hpp"
#include "scene_keys.hpp"
#include "scene_setup.hpp"
#include "simulation.hpp"
#include "summary.hpp"
#include "sweep.hpp"
#include "fit_problem.hpp"

#ifndef SPOUTFLOW_VERSION
#define SPOUTFLOW_VERSION "unknown"
#endif

namespace {

enum Exit { exit_ok = 0, exit_input = 2, exit_numerics = 3, exit_io = 4, exit_memory = 5 };

// A command line that parses but cannot be honoured (exit code 2, as bad input).
struct CommandLineError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A number for a message: 6 digits (150 steps of 5e-4 s are 0.075000000000000011 s exactly).
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

struct RunArgs {
  std::string scene;
  std::optional<std::int64_t> particles, steps;
  std::optional<double> time, warmup, snapshots;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> out, precision;
  std::vector<std::string> settings;   // --set KEY=VALUE (run, compare, validate)
  std::string restart;
  int threads = 0;
  bool quiet = false;
};

// A shortened warm-up is put into `a` as if given with --warmup, so the restart hint repeats it:
// the restart's own --time would shorten the scene's warm-up to another value.
void apply_overrides(spoutflow::Scene& s, RunArgs& a) {
  if (a.particles) s.count = *a.particles;
  if (a.steps) { s.steps = *a.steps; }
  if (a.time) { s.duration = *a.time; s.steps = 0; }
  if (a.warmup) s.warmup = *a.warmup;
  if (a.seed) s.seed = *a.seed;
  if (a.out) {
    if (a.out->empty()) throw CommandLineError("--out \"\": must name a folder");
    s.output_dir = spoutflow::scene_path("", *a.out);   // the command line's paths: relative to the working folder
  }
  if (a.snapshots) s.snapshot_interval = *a.snapshots;
  if (a.precision) s.precision = *a.precision == "float" ? spoutflow::Precision::float32 : spoutflow::Precision::float64;
  // The warm-up must end before the run does. The scene's, under a shorter --steps or --time (a
  // quick try of a long scene), is shortened with a notice; a --warmup is refused naming the flag,
  // since the user asked for exactly that value. The scene's own lengths the loader has judged.
  const double simulated = s.steps > 0 ? double(s.steps) * s.dt : s.duration;
  if (s.warmup >= simulated && (a.warmup || a.steps || a.time)) {
    const std::string length = a.steps  ? "--steps " + std::to_string(*a.steps) + " x run.dt " + number(s.dt) + " s"
                               : a.time ? "--time " + number(*a.time)
                               : s.steps > 0 ? "the scene's run.steps x run.dt"
                                             : "the scene's run.duration";
    if (a.warmup)
      throw CommandLineError("--warmup " + number(*a.warmup) + ": must be < the simulated time, " + number(simulated) +
                             " s (" + length + ")");
    const double shorter = std::strtod(number(0.5 * simulated).c_str(), nullptr);  // as printed: 0.0375, not 0.037500000000000006
    std::cerr << "spoutflow: note: " << s.source << ": run.warmup = " << number(s.warmup) << " s is not shorter than the "
              << number(simulated) << " s of " << length << ": the warm-up is shortened to " << number(shorter)
              << " s, half the run (--warmup T sets it)\n";
    s.warmup = shorter;
    a.warmup = shorter;
  }
  spoutflow::validate_scene(s);
}

// A word as a POSIX shell reads it back: as it is when it is made of plain characters, else in
// single quotes (a ' inside becomes '\'').
std::string shell_word(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](unsigned char c) {
    return std::isalnum(c) || (c != 0 && std::strchr("_./:=,+-@%", c) != nullptr);
  });
  if (plain) return w;
  std::string out = "'";
  for (const char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The command that continues a run from its checkpoint, to be run from the same folder as it
// is printed: the program as it was invoked, the scene, every option that overrode a key of the
// scene's state (a restart with another value is refused), the output options (so the restart
// writes beside the checkpoint and continues its snapshot series), and a concrete longer time.
// --threads, --quiet and --kokkos-* change nothing a restart checks and are left to the user.
std::string restart_command(const std::string& program, const RunArgs& a, const std::string& checkpoint, double t_end) {
  std::string c = shell_word(program) + " run " + shell_word(a.scene);
  if (a.particles) c += " -n " + std::to_string(*a.particles);
  if (a.warmup) c += " --warmup " + spoutflow::json::shortest(*a.warmup);
  if (a.seed) c += " --seed " + std::to_string(*a.seed);
  if (a.precision) c += " --precision " + *a.precision;
  if (a.out) c += " --out " + shell_word(*a.out);
  if (a.snapshots) c += " --snapshots " + spoutflow::json::shortest(*a.snapshots);
  for (const std::string& setting : a.settings) c += " --set " + shell_word(setting);
  return c + " --restart " + shell_word(checkpoint) + " --time " + number(2.0 * t_end);
}

// Seconds for an option, refused with a readable range (CLI::PositiveNumber would print the
// range DBL_MIN to DBL_MAX in full, 300 digits).
CLI::Validator seconds_option(bool zero_allowed) {
  return CLI::Validator(
      [zero_allowed](std::string& text) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == text.size() && std::isfinite(v) && (zero_allowed ? v >= 0.0 : v > 0.0)) return std::string();
        return text + ": must be a number of seconds " + (zero_allowed ? ">= 0" : "> 0");
      },
      zero_allowed ? "SECONDS >= 0" : "SECONDS > 0");
}

// Kokkos takes out of its argv the flags it knows; the rest it would ignore (3.4 silently).
void refuse_ignored(const spoutflow::KokkosSession& kokkos) {
  if (kokkos.ignored().empty()) return;
  std::string list;
  for (const auto& f : kokkos.ignored()) list += (list.empty() ? "'" : ", '") + f + "'";
  const int v = KOKKOS_VERSION;   // 30401: 3.4.1
  const std::string version = std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." + std::to_string(v % 100);
  throw CommandLineError("Kokkos " + version + " does not know " + list +
                         " and would ignore it (its flags: spoutflow run SCENE --kokkos-help; "
                         "the thread count: --threads N)");
}

// summary.json, impacts.csv, zones.csv and the statistics tables of one run, each written
// atomically. Returns every file the run wrote into `dir`, these and the run's own.
std::vector<std::string> write_run_outputs(const std::string& dir, const spoutflow::RunResult& r) {
  std::vector<std::string> written = r.output_files;
  auto write = [&](const std::string& name, const std::string& text) {
    spoutflow::write_file_atomic(dir + "/" + name, text);
    written.push_back(name);
  };
  write("summary.json", spoutflow::summary_json(r));
  write("impacts.csv", spoutflow::impacts_csv(r));
  write("zones.csv", spoutflow::zones_csv(r));
  for (const auto& [name, text] : spoutflow::statistics_tables(r)) write(name, text);
  return written;
}

// Once every output of a run is written: the files of an earlier run in the folder that it did
// not overwrite go (output_folder.hpp), and the user is told which.
void remove_earlier_run(const std::string& dir, const std::vector<std::string>& written, std::int64_t kept_through_step) {
  const std::vector<std::string> removed = spoutflow::remove_earlier_outputs(dir, written, kept_through_step);
  if (!removed.empty()) std::cerr << "spoutflow: " << spoutflow::removed_note(dir, removed) << "\n";
}

int do_run(const std::string& program, RunArgs a, const std::vector<std::string>& kokkos_args) {
  spoutflow::Scene s = spoutflow::load_scene(a.scene, a.settings);
  apply_overrides(s, a);
  const spoutflow::Communicator& ranks = spoutflow::Communicator::world();
  spoutflow::KokkosSession kokkos(a.threads, kokkos_args, ranks.size() > 1 ? ranks.node_rank() : -1);
  refuse_ignored(kokkos);   // before the output folder is touched
  spoutflow::RunOptions opts;
  opts.quiet = a.quiet || !ranks.root();
  opts.write_outputs = true;
  opts.restart_from = a.restart;
  const spoutflow::RunResult r = spoutflow::run_scene(s, opts);   // makes the output folder (the first rank)
  if (!ranks.root()) return r.errors > 0 || r.wall_violations > 0 ? exit_numerics : exit_ok;
  remove_earlier_run(s.output_dir, write_run_outputs(s.output_dir, r), r.kept_through_step);
  const std::string path = s.output_dir + "/summary.json";
  if (!a.quiet) std::cerr << "\n";
  if (r.restart_step > 0 && r.restart_step == r.steps)
    std::cout << "the checkpoint " << a.restart << " is the run's last step (" << r.steps
              << "): no step run, its outputs written from it (a longer --time or --steps continues it)\n";
  else if (r.restart_step > 0)
    std::cout << "continued from step " << r.restart_step << " (t = " << number(double(r.restart_step) * s.dt)
              << " s) of " << a.restart << "; this run: steps " << r.restart_step + 1 << " to " << r.steps << "\n";
  spoutflow::print_summary(r, std::cout);
  std::cout << "summary written to " << path << " (tables: impacts.csv, zones.csv";
  for (const auto& t : spoutflow::statistics_tables(r)) std::cout << ", " << t.first;
  std::cout << ")\n";
  if (r.snapshots > 0)
    std::cout << r.snapshots << (r.snapshots == 1 ? " particle snapshot in " : " particle snapshots in ") << s.output_dir
              << "/snapshots (ParaView: open " << s.output_dir << "/particles.xdmf)\n";
  if (!r.checkpoint.empty())
    // The command on a line of its own, to be copied whole.
    std::cout << "checkpoint: " << r.checkpoint << " (continue with any --time above " << number(r.simulated_time)
              << " s:)\n  " << restart_command(program, a, r.checkpoint, r.simulated_time) << "\n";
  if (r.errors > 0 || r.wall_violations > 0) {
    std::cerr << "spoutflow: numerical failure: " << r.errors << " particles became non-finite, " << r.wall_violations
              << " ended inside a wall\n";
    return exit_numerics;
  }
  return exit_ok;
}

// The same scene and seed with each wall model in turn (every wall gets the preset; the
// parameters stay those of the scene), and a table of what each does to the velocities.
int do_compare(RunArgs a, const std::vector<std::string>& models, const std::vector<std::string>& kokkos_args) {
  spoutflow::Scene base = spoutflow::load_scene(a.scene, a.settings);
  apply_overrides(base, a);
  spoutflow::KokkosSession kokkos(a.threads, kokkos_args);
  refuse_ignored(kokkos);
  std::vector<spoutflow::Scene> scenes;
  for (const auto& m : models) {
    spoutflow::Scene s = base;
    spoutflow::set_wall_model(s, m);   // throws for an unknown preset or a missing parameter
    s.output_dir = base.output_dir + "/" + m;
    spoutflow::validate_scene(s);
    spoutflow::prepare_output_dir(s.output_dir);
    scenes.push_back(s);
  }
  spoutflow::RunOptions opts;
  opts.quiet = a.quiet;
  std::vector<spoutflow::RunResult> results;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    if (!a.quiet) std::cerr << "[spoutflow] compare: " << models[k] << " (" << k + 1 << "/" << scenes.size() << ")\n";
    results.push_back(spoutflow::run_scene(scenes[k], opts));
    remove_earlier_run(scenes[k].output_dir, write_run_outputs(scenes[k].output_dir, results.back()), 0);
  }
  const std::string table = spoutflow::compare_table(models, results);
  std::cout << table;
  spoutflow::write_file_atomic(base.output_dir + "/compare.csv", spoutflow::compare_csv(models, results));
  std::cout << "written: " << base.output_dir << "/compare.csv and one folder per model\n";
  for (const auto& r : results)
    if (r.errors > 0 || r.wall_violations > 0) return exit_numerics;
  return exit_ok;
}

// One member of a sweep: the scene with the command line's keys, then the member's, then the
// run options; into its own folder below the sweep's. Snapshots only when --snapshots asks.
spoutflow::Scene sweep_member_scene(const RunArgs& a, const std::vector<std::string>& member, const std::string& dir) {
  std::vector<std::string> settings = a.settings;
  settings.insert(settings.end(), member.begin(), member.end());
  spoutflow::Scene s = spoutflow::load_scene(a.scene, settings);
  RunArgs quiet_overrides = a;
  apply_overrides(s, quiet_overrides);
  s.output_dir = dir;
  if (!a.snapshots) s.snapshot_interval = 0.0;
  spoutflow::validate_scene(s);
  return s;
}

// A sweep member's or a fit run's options: outputs written, progress unless --quiet.
spoutflow::RunOptions member_run_options(const RunArgs& a) {
  spoutflow::RunOptions opts;
  opts.quiet = a.quiet;
  opts.write_outputs = true;
  return opts;
}

// One sweep member or fit run in its own folder: a progress line naming it and the keys it
// sets (and `note`), the run, its outputs written atomically over an earlier run's.
spoutflow::RunResult run_member(const spoutflow::Scene& s, const spoutflow::RunOptions& opts, const std::string& label,
                                const std::vector<std::string>& set, const std::string& note) {
  if (!opts.quiet) {
    std::cerr << "[spoutflow] " << label << ":";
    for (const std::string& m : set) std::cerr << " " << m;
    std::cerr << note << "\n";
  }
  spoutflow::prepare_output_dir(s.output_dir);
  spoutflow::RunResult r = spoutflow::run_scene(s, opts);
  remove_earlier_run(s.output_dir, write_run_outputs(s.output_dir, r), 0);
  return r;
}

// Sweep members in one pass (run_scenes_one_pass), each member's outputs then written as its
// run's would be.
std::vector<spoutflow::RunResult> run_one_pass(const std::vector<spoutflow::Scene>& scenes,
                                               const spoutflow::RunOptions& opts, const std::string& label) {
  if (!opts.quiet) std::cerr << "[spoutflow] " << label << "\n";
  std::vector<spoutflow::RunResult> results = spoutflow::run_scenes_one_pass(scenes, opts);
  for (std::size_t k = 0; k < scenes.size(); ++k)
    remove_earlier_run(scenes[k].output_dir, write_run_outputs(scenes[k].output_dir, results[k]), 0);
  return results;
}

// "member_3", "member_0..member_7" (a pass of consecutive members) or "member_0,member_2".
std::string pass_label(const std::vector<std::size_t>& pass, const std::vector<std::string>& folders) {
  if (pass.back() - pass.front() + 1 == pass.size()) return folders[pass.front()] + ".." + folders[pass.back()];
  std::string names;
  for (const std::size_t k : pass) names += (names.empty() ? "" : ",") + folders[k];
  return names;
}

// Every combination of the swept keys, each in its folder; then sweep.csv, sweep.json and a short
// table. Members that change only [walls] keys run in one pass (the gas solved once, one push over
// all of their particles: src/run/one_pass.hpp), the others member after member. Every member is
// loaded and checked before the first one runs, so a bad value fails in seconds, not after hours.
// Members that change only keys a frozen lattice gas does not depend on share the field the first
// member solved.
int do_sweep(RunArgs a, const std::vector<std::string>& sets, bool one_by_one, const std::vector<std::string>& kokkos_args) {
  std::vector<spoutflow::SweepAxis> axes;
  for (const std::string& set : sets) {
    axes.push_back(spoutflow::parse_sweep_axis(set));
    for (std::size_t k = 0; k + 1 < axes.size(); ++k)
      if (axes[k].key == axes.back().key) throw CommandLineError("--set " + set + ": " + axes[k].key + " is swept twice");
  }
  if (axes.empty()) throw CommandLineError("sweep: give at least one --set KEY=V1,V2,... (or KEY=LO:HI:N)");
  const std::vector<std::vector<std::string>> members = spoutflow::sweep_members(axes);
  if (members.size() > 10000)
    throw CommandLineError("sweep: " + std::to_string(members.size()) + " members (the product of the value counts); at most 10000");
  spoutflow::Scene base = spoutflow::load_scene(a.scene, a.settings);
  apply_overrides(base, a);
  const std::string dir = base.output_dir + "/sweep";   // beside a run's files, as compare's model folders are
  std::vector<spoutflow::Scene> scenes;
  std::vector<std::string> folders;
  const int width = int(std::to_string(members.size() - 1).size());
  for (std::size_t k = 0; k < members.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "member_%0*zu", width, k);
    folders.push_back(name);
    scenes.push_back(sweep_member_scene(a, members[k], dir + "/" + name));
  }
  spoutflow::KokkosSession kokkos(a.threads, kokkos_args);
  refuse_ignored(kokkos);
  const spoutflow::SweepPlan plan = spoutflow::plan_sweep(scenes, axes, one_by_one);
  const bool share = spoutflow::sweep_shares_field(base, axes);
  if (share)   // the members after the first pass read the field its first member solved
    for (std::size_t p = 1; p < plan.passes.size(); ++p)
      for (const std::size_t k : plan.passes[p]) scenes[k].lattice.field_file = scenes[0].output_dir + "/gas_field.h5";
  const spoutflow::RunOptions opts = member_run_options(a);
  if (!a.quiet && !plan.why.empty()) std::cerr << "[spoutflow] sweep: member after member (" << plan.why << ")\n";
  std::vector<spoutflow::RunResult> results(scenes.size());
  for (std::size_t p = 0; p < plan.passes.size(); ++p) {
    const std::vector<std::size_t>& pass = plan.passes[p];
    const std::string note = share && p > 0 ? "  (the gas field of " + folders[0] + ")" : "";
    if (pass.size() == 1) {
      const std::size_t k = pass[0];
      const std::string label = "sweep: " + folders[k] + " (" + std::to_string(k + 1) + "/" + std::to_string(scenes.size()) + ")";
      results[k] = run_member(scenes[k], opts, label, members[k], note);
      continue;
    }
    std::vector<spoutflow::Scene> group;
    for (const std::size_t k : pass) group.push_back(scenes[k]);
    const std::vector<spoutflow::RunResult> out =
        run_one_pass(group, opts, "sweep: " + pass_label(pass, folders) + " in one pass (" + std::to_string(pass.size()) +
                                      " members x " + std::to_string(base.count) + " particles, " +
                                      spoutflow::one_pass_wall_class(group[0]) + " walls)" + note);
    for (std::size_t j = 0; j < pass.size(); ++j) results[pass[j]] = out[j];
  }
  std::cout << spoutflow::sweep_table(axes, members, results);
  spoutflow::write_file_atomic(dir + "/sweep.csv", spoutflow::sweep_csv(axes, members, folders, results));
  spoutflow::write_file_atomic(dir + "/sweep.json", spoutflow::sweep_json(axes, members, folders, results));
  std::cout << "written: " << dir << "/sweep.csv, sweep.json and one folder per member"
            << (share ? " (one gas field, solved by " + folders[0] + ")" : "");
  if (plan.passes.size() < scenes.size())
    std::cout << "; " << scenes.size() << " members in " << plan.passes.size() << (plan.passes.size() == 1 ? " pass" : " passes");
  std::cout << "\n";
  for (const auto& r : results)
    if (r.errors > 0 || r.wall_violations > 0) return exit_numerics;
  return exit_ok;
}

struct FitArgs {
  std::vector<std::string> targets, profiles, free;
  spoutflow::FitOptions options;
};

// The command line's options that shape a fit's runs, for the fitted scene's comment.
std::string run_options_text(const RunArgs& a) {
  std::string c;
  if (a.particles) c += " -n " + std::to_string(*a.particles);
  if (a.steps) c += " --steps " + std::to_string(*a.steps);
  if (a.time) c += " --time " + spoutflow::json::shortest(*a.time);
  if (a.warmup) c += " --warmup " + spoutflow::json::shortest(*a.warmup);
  if (a.seed) c += " --seed " + std::to_string(*a.seed);
  if (a.precision) c += " --precision " + *a.precision;
  return c.empty() ? "the scene's own particles, duration and seed" : "runs with" + c;
}

// The fit's targets (--target, --profile) and free values (--free), each key free once; `axes`
// lists the free keys for sweep_shares_field.
struct FitProblem {
  std::vector<spoutflow::FitQuantity> quantities;
  std::vector<spoutflow::FitTarget> targets;
  std::vector<spoutflow::FreeParameter> free;
  std::vector<spoutflow::SweepAxis> axes;
};

FitProblem parse_fit(const FitArgs& f) {
  FitProblem p;
  for (const std::string& t : f.targets) p.quantities.push_back(spoutflow::parse_fit_target(t));
  for (const std::string& file : f.profiles)
    for (const spoutflow::FitQuantity& q : spoutflow::read_fit_profile(file)) p.quantities.push_back(q);
  for (const auto& q : p.quantities) p.targets.push_back(q.target);
  for (const std::string& arg : f.free) {
    p.free.push_back(spoutflow::parse_free_parameter(arg));
    for (const std::string& k : p.free.back().keys) {
      for (const auto& ax : p.axes)
        if (ax.key == k) throw CommandLineError("--free " + arg + ": " + k + " is free twice");
      p.axes.push_back({k, {}});
    }
  }
  return p;
}

// Every free value at its lower bound, then at its upper one, loaded and checked as a run would
// be: a bound outside a key's range fails before the first run.
void check_fit_bounds(const RunArgs& a, const std::vector<spoutflow::FreeParameter>& free, const std::string& dir) {
  std::vector<double> lo, hi;
  for (const auto& p : free) {
    lo.push_back(p.lo);
    hi.push_back(p.hi);
  }
  for (const bool upper : {false, true}) {
    try {
      sweep_member_scene(a, spoutflow::fit_settings(free, upper ? hi : lo), dir + "/check");
    } catch (const spoutflow::SceneError& e) {
      throw spoutflow::SceneError(std::string("--free, at every free value's ") + (upper ? "upper" : "lower") +
                                  " bound: " + e.what());
    }
  }
}

// Free keys fitted to measured values (src/fit/calibration.hpp: a grid, then Gauss-Newton
// refinements on response surfaces): each evaluation a run with the free keys set, in
// <out>/fit/run_k, a stage's evaluations in one pass when the free keys are all [walls] keys (as a
// sweep's members); then fit.csv, fit.json and fitted.toml. Runs that change only keys a frozen
// lattice gas does not depend on share the field the first run solved.
int do_fit(RunArgs a, const FitArgs& f, const std::vector<std::string>& kokkos_args) {
  const FitProblem fp = parse_fit(f);
  const auto& quantities = fp.quantities;
  const auto& free = fp.free;
  spoutflow::Scene base = spoutflow::load_scene(a.scene, a.settings);
  apply_overrides(base, a);
  const std::string dir = base.output_dir + "/fit";
  check_fit_bounds(a, free, dir);
  spoutflow::KokkosSession kokkos(a.threads, kokkos_args);
  refuse_ignored(kokkos);
  const bool share = spoutflow::sweep_shares_field(base, fp.axes);
  const spoutflow::RunOptions opts = member_run_options(a);
  std::vector<std::string> folders;
  std::string field;
  bool failed = false;
  // A stage's points as a sweep's members: in one pass where their free keys are all [walls] keys.
  auto evaluate = [&](const std::vector<std::vector<double>>& points, const std::string& stage) {
    std::vector<spoutflow::Scene> scenes;
    std::vector<std::vector<std::string>> sets;
    for (const auto& p : points) {
      char name[32];
      std::snprintf(name, sizeof name, "run_%03zu", folders.size());
      folders.push_back(name);
      sets.push_back(spoutflow::fit_settings(free, p));
      scenes.push_back(sweep_member_scene(a, sets.back(), dir + "/" + name));
    }
    const spoutflow::SweepPlan plan = spoutflow::plan_sweep(scenes, fp.axes, false);
    const std::size_t first = folders.size() - points.size();
    std::vector<spoutflow::RunResult> results(points.size());
    for (const auto& pass : plan.passes) {
      if (!field.empty())
        for (const std::size_t k : pass) scenes[k].lattice.field_file = field;
      std::vector<spoutflow::Scene> group;
      for (const std::size_t k : pass) group.push_back(scenes[k]);
      const std::string name = folders[first + pass.front()];
      if (pass.size() == 1)
        results[pass[0]] = run_member(group[0], opts, std::string("fit: ") + name + " (" + stage + ")", sets[pass[0]], "");
      else {
        const std::vector<spoutflow::RunResult> out = run_one_pass(
            group, opts, "fit: " + name + ".." + folders[first + pass.back()] + " (" + stage + ") in one pass");
        for (std::size_t j = 0; j < pass.size(); ++j) results[pass[j]] = out[j];
      }
      if (share && field.empty()) field = group[0].output_dir + "/gas_field.h5";
    }
    std::vector<spoutflow::FitEvaluation> out;
    for (const spoutflow::RunResult& r : results) {
      failed = failed || r.errors > 0 || r.wall_violations > 0;
      out.push_back(spoutflow::observe_fit_targets(r, quantities));
    }
    return out;
  };
  spoutflow::FitResult r;
  try {
    r = spoutflow::fit(fp.targets, free, evaluate, f.options);
  } catch (const std::invalid_argument& e) {
    throw CommandLineError(e.what());
  }
  std::cout << spoutflow::fit_table(free, quantities, r);
  spoutflow::write_file_atomic(dir + "/fit.csv", spoutflow::fit_csv(free, quantities, r, folders));
  spoutflow::write_file_atomic(dir + "/fit.json", spoutflow::fit_json(free, quantities, r, folders));
  const std::string fitted = dir + "/fitted.toml";
  spoutflow::write_file_atomic(
      fitted, spoutflow::fitted_scene_text(a.scene, fitted, a.settings, free, r, run_options_text(a)));
  std::cout << "written: " << dir << "/fit.csv, fit.json and one folder per run; the fitted scene: " << fitted << "\n";
  return failed ? exit_numerics : exit_ok;
}

// The scene with the run options applied, through every check `run` makes before it starts.
// On several ranks, the checks of a run on as many (each node's share of the memory).
int do_validate(RunArgs a) {
  spoutflow::Scene s = spoutflow::load_scene(a.scene, a.settings);
  apply_overrides(s, a);
  const double room = spoutflow::check_scene_run(s);
  const double gib = double(spoutflow::particle_bytes(s)) / (1024.0 * 1024.0 * 1024.0);
  char line[1024];
  std::snprintf(line, sizeof line,
                "%s: valid. %lld particles (%s, %.3f GiB), %lld steps of %.3g s, %.1f %% of the injection region is free",
                a.scene.c_str(), (long long)s.count, spoutflow::to_string(s.precision), gib, (long long)s.total_steps(), s.dt,
                100.0 * room);
  std::cout << line;
  const spoutflow::Communicator& ranks = spoutflow::Communicator::world();
  if (ranks.size() > 1) std::cout << "; on " << ranks.size() << " ranks";
  std::cout << "\n";
  return exit_ok;
}

// On the ranks after the first, std::cout and std::cerr print nothing while it lives (their messages
// are the first rank's; a failure's message reaches the first rank through Communicator::agree).
class QuietRanks {
 public:
  explicit QuietRanks(const spoutflow::Communicator& ranks) {
    if (ranks.root()) return;
    out_ = std::cout.rdbuf(&null_);
    err_ = std::cerr.rdbuf(&null_);
  }
  ~QuietRanks() {
    if (out_) std::cout.rdbuf(out_);
    if (err_) std::cerr.rdbuf(err_);
  }
  QuietRanks(const QuietRanks&) = delete;
  QuietRanks& operator=(const QuietRanks&) = delete;

 private:
  struct NullBuffer : std::streambuf {
    int overflow(int c) override { return traits_type::not_eof(c); }
  } null_;
  std::streambuf* out_ = nullptr;
  std::streambuf* err_ = nullptr;
};

// The exit code and message of what a subcommand threw; `agreed`: already agreed on by every rank
// (a RankFailure of spoutflow::collectively).
struct Failure {
  int code = exit_ok;
  std::string message;
  bool agreed = false;
};

Failure failure_of(const std::exception& e) {
  if (dynamic_cast<const CommandLineError*>(&e)) return {exit_input, e.what(), false};
  return {spoutflow::exit_code_of(e), e.what(), dynamic_cast<const spoutflow::RankFailure*>(&e) != nullptr};
}

}  // namespace

int main(int argc, char** argv) {
  // Before Kokkos and after it: MPI when a launcher started this process (mpirun, srun), else none.
  spoutflow::MpiSession mpi(&argc, &argv);
  const spoutflow::Communicator& ranks = spoutflow::Communicator::world();
  QuietRanks quiet_ranks(ranks);
  CLI::App app{"spoutflow " SPOUTFLOW_VERSION
               ": Euler-Lagrange particles in a spout-fluid bed with a draft tube (Kokkos).\n"
               "Kokkos options (--kokkos-...) and KOKKOS_* / OMP_* variables pass through to Kokkos (run, compare, sweep, fit);\n"
               "a --kokkos-... flag this Kokkos does not know is refused."};
  app.set_version_flag("--version", std::string("spoutflow ") + SPOUTFLOW_VERSION + " (Kokkos " +
                                        std::to_string(KOKKOS_VERSION) + (spoutflow::Communicator::built_with_mpi() ? ", MPI" : ", no MPI") + ")");
  app.require_subcommand(1);
  app.allow_extras();

  RunArgs ra;
  // The options every subcommand that runs the scene takes (run, compare).
  auto add_run_options = [&ra](CLI::App* sub) {
    sub->allow_extras();
    sub->add_option("scene", ra.scene, "scene file (TOML), e.g. scenes/wurster.toml")->required();
    sub->add_option("--particles,-n", ra.particles, "number of particles (overrides particles.count)")->check(CLI::Range(1ll, 4294967295ll));
    auto* steps = sub->add_option("--steps", ra.steps, "number of time steps (overrides run.steps/duration)")->check(CLI::Range(1ll, (long long)1e12));
    sub->add_option("--time,-t", ra.time, "simulated time in s (overrides run.duration)")->check(seconds_option(false))->excludes(steps);
    sub->add_option("--warmup", ra.warmup,
                    "simulated seconds before statistics are sampled (overrides run.warmup; the scene's is halved to fit "
                    "a shorter --steps/--time)")
        ->check(seconds_option(true));
    sub->add_option("--threads", ra.threads, "host threads (OpenMP); default: OMP_NUM_THREADS or all cores")->check(CLI::Range(1, 4096));
    sub->add_option("--seed", ra.seed, "random seed (overrides run.seed)");
    sub->add_option("--out,-o", ra.out, "output folder, relative to the working folder (overrides output.dir)");
    sub->add_option("--precision", ra.precision, "float or double (overrides run.precision)")->check(CLI::IsMember({"float", "double"}));
    sub->add_option("--snapshots", ra.snapshots, "s between HDF5 particle snapshots, 0: none (overrides output.snapshot_interval)")
        ->check(seconds_option(true));
    sub->add_flag("--quiet,-q", ra.quiet, "no progress line");
  };
  auto add_settings = [&ra](CLI::App* sub) {
    sub->add_option("--set", ra.settings,
                    "KEY=VALUE: set a scene key (as `spoutflow keys` lists it, e.g. walls.vessel.e_n=0.7; VALUE in TOML, a "
                    "bare word is a string); repeatable, applied after the file's keys")
        ->expected(1)->take_all();
  };
  CLI::App* run = app.add_subcommand(
      "run", "run a scene; writes <out>/summary.json, CSV tables (zones, impacts, profiles, cycle times, ...), "
             "checkpoint.h5 and any snapshots");
  add_run_options(run);
  add_settings(run);
  // Not checked by the parser: a missing file is the checkpoint reader's error, agreed on by every
  // rank (a parse error on some ranks only, where a node does not see the file, would hang the others).
  run->add_option("--restart", ra.restart,
                  "continue from a checkpoint of the same scene and options (a restart may change only " +
                      spoutflow::restart_changeable_keys() + ")");
  CLI::App* cmp = app.add_subcommand("compare", "run a scene once per wall-impact model and tabulate the velocities");
  add_run_options(cmp);
  add_settings(cmp);
  std::vector<std::string> models = spoutflow::wall_model_presets();
  models.erase(std::remove(models.begin(), models.end(), std::string("polynomial")), models.end());
  cmp->add_option("--wall-models,-m", models, "comma-separated presets (default: all but polynomial)")
      ->delimiter(',')
      ->check(CLI::IsMember(spoutflow::wall_model_presets()));

  CLI::App* val = app.add_subcommand(
      "validate", "check a scene, with the run options applied, as `run` does before it starts (and report the memory "
                  "estimate), without running it");
  add_run_options(val);
  add_settings(val);

  std::vector<std::string> sweep_sets;
  CLI::App* swp = app.add_subcommand(
      "sweep", "run a scene once per combination of swept key values; writes <out>/sweep/sweep.csv, sweep.json and "
               "one folder per member");
  add_run_options(swp);
  swp->add_option("--set", sweep_sets,
                  "KEY=V1,V2,... or KEY=LO:HI:N (N evenly spaced values): a swept scene key (e.g. "
                  "walls.tube_inner.e_n=0.5:0.9:5); repeatable, every combination runs (the last key fastest)")
      ->required()
      ->expected(1)->take_all();
  bool one_by_one = false;
  swp->add_flag("--one-by-one", one_by_one,
                "run every member alone, one after the other (by default members that differ only in [walls] keys "
                "run in one pass: one gas, one push over all of their particles, each member's tables as its own run's)");
  swp->add_option("--fix", ra.settings, "KEY=VALUE: a scene key set for every member (as run --set); repeatable")
      ->expected(1)->take_all();

  FitArgs fit_args;
  CLI::App* fitc = app.add_subcommand(
      "fit", "find the values of free scene keys that best reproduce measured mean velocities (a grid, then "
             "Gauss-Newton refinements); writes <out>/fit/fit.csv, fit.json, fitted.toml and one folder per run");
  add_run_options(fitc);
  fitc->add_option("--target", fit_args.targets,
                   "ZONE.QUANTITY=VALUE+-SIGMA: a measured value (m/s), ZONE draft_tube, annulus, gap or fountain, "
                   "QUANTITY mean_vz, median_vz or std_vz, SIGMA its standard uncertainty (e.g. annulus.mean_vz=-0.26+-0.02); "
                   "repeatable")
      ->expected(1)->take_all();
  fitc->add_option("--profile", fit_args.profiles,
                   "ZONE=FILE.csv: a measured v_z profile over height (ZONE draft_tube or annulus; columns z_m, "
                   "mean_vz_m_per_s, sigma_m_per_s), one target per row; repeatable")
      ->expected(1)->take_all();
  fitc->add_option("--free", fit_args.free,
                   "KEY[,KEY...][=LO:HI]: a free parameter that sets every key given (e.g. walls.vessel.e_n=0.3:0.95, or "
                   "walls.tube_inner.e_n,walls.tube_outer.e_n for one value on both); LO:HI defaults to the key's range "
                   "where that is closed; repeatable")
      ->required()->expected(1)->take_all();
  fitc->add_option("--grid", fit_args.options.grid, "grid points per free parameter (default 5, 4, 3 for 1, 2, 3+ parameters)")
      ->check(CLI::Range(2, 50));
  fitc->add_option("--refine", fit_args.options.refinements,
                   "Gauss-Newton refinements after the grid, each 1 + 2 x (free parameters) runs (default 3)")
      ->check(CLI::Range(0, 20));
  fitc->add_option("--fix", ra.settings, "KEY=VALUE: a scene key set for every run (as run --set); repeatable")
      ->expected(1)->take_all();

  bool markdown = false;
  CLI::App* keys = app.add_subcommand(
      "keys", "list every scene table and key: type, unit, allowed values, default, meaning");
  keys->add_flag("--markdown", markdown, "as the Markdown page docs/scene-keys.md, with the terms and codes of the output");

  // CLI11 reports a mistyped subcommand as a missing one: say which exist. Top-level options
  // (--help, --version) take no values, so the first argument not starting with '-' is the subcommand.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "spoutflow: unknown subcommand '" << argv[1] << "': the subcommands are " << names
                << " (see spoutflow --help)\n";
      return exit_input;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? exit_ok : exit_input;
  }
  std::vector<std::string> kokkos_args;
  for (const auto* sub : {&app, static_cast<CLI::App*>(run), cmp, val, swp, fitc, keys}) {
    for (const auto& extra : sub->remaining()) {
      // validate and keys start no Kokkos: a --kokkos-* flag would do nothing there.
      if (extra.rfind("--kokkos", 0) != 0 || val->parsed() || keys->parsed()) {
        std::cerr << "spoutflow: unknown argument '" << extra << "'"
                  << (extra.rfind("--kokkos", 0) == 0 ? " (validate and keys do not start Kokkos)" : "")
                  << " (see spoutflow --help)\n";
        return exit_input;
      }
      kokkos_args.push_back(extra);
    }
  }

  int rc = exit_ok;
  Failure failed;
  try {
    if (ranks.size() > 1 && !run->parsed() && !val->parsed())
      throw CommandLineError(std::string(argv[1]) + " runs in one process: only `run` (and `validate`) take several ranks (mpirun -np " +
                             std::to_string(ranks.size()) + " spoutflow run SCENE)");
    if (run->parsed()) rc = do_run(argv[0], ra, kokkos_args);
    else if (cmp->parsed()) rc = do_compare(ra, models, kokkos_args);
    else if (swp->parsed()) rc = do_sweep(ra, sweep_sets, one_by_one, kokkos_args);
    else if (fitc->parsed()) rc = do_fit(ra, fit_args, kokkos_args);
    else if (keys->parsed()) std::cout << spoutflow::scene_keys_text(markdown);
    else rc = do_validate(ra);
  } catch (const std::exception& e) {
    failed = failure_of(e);
  }
  // Every rank ends with the same code: the first failing rank's, with its message printed once. A
  // failure met outside collectively() is agreed here: this agree pairs with the one of the
  // collectively() the other ranks reach next (both are Communicator::agree).
  if (failed.agreed) {
    if (ranks.root()) std::cerr << "spoutflow: " << failed.message << "\n";
    return failed.code;
  }
  const spoutflow::AgreedFailure f = ranks.agree(failed.code, failed.message);
  if (f.code == exit_ok) return rc;
  if (ranks.root()) std::cerr << "spoutflow: " << f.message << "\n";
  return f.code;
}
