// bench_push.cpp: particle-steps per second of the complete push of the flagship scene
// (gas sampling, drag, gravity, integration, wall impacts, statistics sampling), through the
// same run_scene() users call. Tables (--tables, default all):
//   scaling  10^4..--max-n particles in float and double, the same --steps steps of the bed for
//            every N (repeated until ~2e7 particle-steps), against the STREAM-triad roofline;
//   models   each wall-impact model at --models-n, its cost relative to fixed coefficients;
//   stats    the cost of the run statistics, all off vs tracking vs tracking and profiles;
//   sort     the lattice flagship (scenes/wurster.toml, its field solved once) with particle
//            sorting by gas cell off and every K steps, at 24 and 48 lattice cells across.
//   spoutflow_bench_push [SCENE] [--max-n N] [--steps S] [--reps R] [--models-n N] [--models-time T]
//                        [--tables scaling,models,stats,sort] [--sort-n N] [--lattice-scene FILE]
// The command line is the CLI's (CLI11): --help lists every option with its default, a value
// out of its range is refused with exit code 2 and a message before anything runs, and so is a
// scene that cannot be read (the defaults are relative to the repository root).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_cli.hpp"
#include "kokkos_session.hpp"
#include "stream_triad.hpp"
#include "scene.hpp"
#include "scene_setup.hpp"
#include "simulation.hpp"

namespace {

// Particle sorting on the lattice flagship. The gas is solved once per lattice and read back
// from its gas_field.h5 by every timed run; at 48 cells the spin-up is shortened (0.01 s): the
// gather cost does not depend on how converged the field is, and a sorted run follows exactly
// the same trajectories as an unsorted one (tests/test_particle_sort.cpp), so the runs of a
// lattice do the same work and differ only in memory order. Configurations are interleaved.
void sort_table(const std::string& scene_path, const spoutflow::Scene& base, long long n, int reps) {
  namespace fs = std::filesystem;
  std::printf("\n# particle sorting by gas cell (run.sort_interval): %s, %lld particles, 0.05 s warm-up then 0.05 s "
              "timed, median of %d\n",
              scene_path.c_str(), n, reps);
  if (base.gas != spoutflow::GasKind::lattice) {
    std::printf("# %s has no lattice gas: the sort has no gather to speed up; table not run\n", scene_path.c_str());
    return;
  }
  std::printf("| %12s | %12s | %11s | %10s | %16s | %12s | %10s |\n", "cells across", "lattice", "sampler MiB",
              "sort every", "particle-steps/s", "vs unsorted", "sort share");
  std::printf("|-------------:|-------------:|------------:|-----------:|-----------------:|-------------:|-----------:|\n");
  const long long intervals[] = {0, 10, 50};
  for (const int cells : {int(base.lattice.cells_across), 2 * int(base.lattice.cells_across)}) {
    spoutflow::Scene field = base;
    field.lattice.cells_across = cells;
    if (cells != int(base.lattice.cells_across)) {
      field.lattice.spinup_time = 0.01;
      field.lattice.average_time = 0.0025;
    }
    const fs::path dir = fs::temp_directory_path() / ("spoutflow_bench_sort_" + std::to_string(cells));
    field.output_dir = dir.string();
    field.count = 1000;
    field.steps = 1;
    field.warmup = 0.0;
    field.snapshot_interval = 0.0;
    field.checkpoint = spoutflow::CheckpointWhen::none;
    spoutflow::RunOptions fo;
    fo.quiet = true;
    fo.write_outputs = true;
    const spoutflow::GasReport g = spoutflow::run_scene(field, fo).gas_report;
    std::vector<double> rates[3], shares[3];
    for (int r = 0; r < reps; ++r) {
      for (int c = 0; c < 3; ++c) {
        spoutflow::Scene s = base;
        s.lattice.cells_across = cells;
        s.lattice.spinup_time = field.lattice.spinup_time;
        s.lattice.average_time = field.lattice.average_time;
        s.lattice.field_file = (dir / "gas_field.h5").string();
        s.count = n;
        s.steps = 0;
        s.duration = 0.1;
        s.warmup = 0.05;
        s.sort_interval = intervals[c];
        spoutflow::RunOptions o;
        o.quiet = true;
        const auto res = spoutflow::run_scene(s, o);
        rates[c].push_back(res.measured_rate);
        shares[c].push_back(res.sort_seconds / res.wall_seconds);
      }
    }
    double unsorted = 0.0;
    for (int c = 0; c < 3; ++c) {
      std::sort(rates[c].begin(), rates[c].end());
      std::sort(shares[c].begin(), shares[c].end());
      const double med = rates[c][rates[c].size() / 2];
      if (c == 0) unsorted = med;
      char every[32];
      std::snprintf(every, sizeof every, intervals[c] > 0 ? "%lld steps" : "never", intervals[c]);
      std::printf("| %12d | %4dx%3dx%3d | %11.1f | %10s | %16.4g | %11.3fx | %9.1f%% |\n", cells, g.nx, g.ny, g.nz,
                  double(g.nx) * g.ny * g.nz * 3 * sizeof(double) / 1048576.0, every, med, med / unsorted,
                  100.0 * shares[c][shares[c].size() / 2]);
      std::fflush(stdout);
    }
    fs::remove_all(dir);
  }
  std::printf("(vs unsorted: speed relative to the same runs without sorting, > 1 is faster; sort share: wall-clock share "
              "of the sorts; the sampler is the gas copy the particles gather from)\n");
}

// A scene of the benchmark, read before anything runs: a path that does not open (a default
// one, run outside the repository root) is named with what to do, exit code 2.
spoutflow::Scene load(const std::string& path, const char* what) {
  try {
    return spoutflow::load_scene(path);
  } catch (const spoutflow::SceneError& e) {
    const bool missing = !std::filesystem::exists(path);
    throw spoutflow::SceneError(std::string(e.what()) +
                                (missing ? std::string("\n  (") + what + " " + path + " is relative to the working folder " +
                                               std::filesystem::current_path().string() +
                                               ": run from the repository root, or give its path)"
                                         : ""));
  }
}

int bench(int argc, char** argv) {
  std::string scene_path = "scenes/wurster_analytic.toml";   // the push alone: no lattice spin-up per run
  long long max_n = 10000000;
  int reps = 3;
  long long models_n = 100000;
  double models_time = 0.3;   // s simulated: particles circulate, so the wall mix is the flagship's
  long long scaling_steps = 20;
  long long sort_n = 1000000;
  std::string lattice_scene = "scenes/wurster.toml";
  std::vector<std::string> tables = {"scaling", "models", "stats", "sort"};
  const long long first_n = 10000;   // the scaling table's first size: 10^4, 10^5, ... up to --max-n
  CLI::App app{"spoutflow_bench_push: particle-steps/s of the full push of a scene (tables to stdout: scaling with N "
               "against the STREAM-triad roofline, wall-impact models, statistics, particle sorting).\n"
               "Kokkos options (--kokkos-...) pass through to Kokkos. Exit codes: 0 done, 2 bad input, 4 failure, "
               "5 not enough memory."};
  app.option_defaults()->always_capture_default();
  app.allow_extras();
  app.add_option("scene", scene_path, "scene of the scaling, models and stats tables (relative to the working folder)");
  app.add_option("--max-n", max_n, "largest particle count of the scaling table (10^4, 10^5, ... up to it)")
      ->check(CLI::Range(first_n, 4294967295LL));
  app.add_option("--steps", scaling_steps, "time steps per run of the scaling table")->check(CLI::Range(1LL, 1000000LL));
  app.add_option("--reps", reps,
                 "runs per configuration, median printed (the scaling table runs more, until ~2e7 particle-steps, at "
                 "most 200: its reps column)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--models-n", models_n, "particles of the models and stats tables")->check(CLI::Range(1LL, 4294967295LL));
  app.add_option("--models-time", models_time, "s simulated per run of the models and stats tables")
      ->check(CLI::Range(1e-6, 1e3));
  app.add_option("--tables", tables, "tables to run, comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember({"scaling", "models", "stats", "sort"}));
  app.add_option("--sort-n", sort_n, "particles of the sort table")->check(CLI::Range(1LL, 2147483646LL));
  app.add_option("--lattice-scene", lattice_scene, "scene of the sort table (a lattice gas; relative to the working folder)");
  std::vector<std::string> kokkos_args;
  if (const auto stop = spoutflow::parse_bench_args(app, argc, argv, "spoutflow_bench_push", kokkos_args)) return *stop;
  auto want = [&tables](const char* t) { return std::find(tables.begin(), tables.end(), t) != tables.end(); };
  // Both scenes before the first run: a missing one must not end the benchmark an hour in.
  const spoutflow::Scene base = load(scene_path, "the scene");
  const spoutflow::Scene lattice_base = want("sort") ? load(lattice_scene, "--lattice-scene") : spoutflow::Scene();
  {
    spoutflow::KokkosSession kokkos(0, kokkos_args);
    // No repetition count here: each table's header says what its medians are of.
    std::printf("# spoutflow push benchmark: %s, backend %s x %d, dt = %g s\n", scene_path.c_str(),
                Kokkos::DefaultExecutionSpace::name(), spoutflow::compat::concurrency(), base.dt);
    if (want("scaling")) {
    std::printf("# scaling: particles start at rest in the annulus bed (the scene's injection, not timed); the same %lld steps\n"
                "# of the falling bed for every N, median of the reps column (--reps %d, or more, at most 200, until\n"
                "# ~2e7 particle-steps); statistics sampling included\n",
                scaling_steps, reps);
    // Roofline: the bytes one particle-step must move to and from memory, counted from the
    // layout (particle_store.hpp, run_statistics.hpp): read x, y, z, vx, vy, vz, d (7 reals),
    // status (1 B), the clearance bound (4 B) and the two tracking steps (8 B); write back the
    // 6 reals, the bound and the tracking steps. Gas and SDF lookups are not counted (analytic,
    // or a lattice of ~1-2 MB that stays in cache); impacts are rare.
    const double bw = spoutflow::stream_triad_bandwidth();
    std::printf("# STREAM triad (same threads): %.1f GB/s; roofline = bandwidth / bytes per particle-step\n", bw * 1e-9);
    std::printf("| %10s | %9s | %6s | %4s | %16s | %12s | %12s | %10s | %10s | %14s | %9s |\n", "particles", "precision",
                "steps", "reps", "particle-steps/s", "ns/p-step", "B/particle", "MiB", "B/p-step", "roofline p-s/s", "fraction");
    std::printf("|-----------:|----------:|-------:|-----:|-----------------:|-------------:|-------------:|-----------:|-----------:|---------------:|----------:|\n");
    for (long long n = first_n; n <= max_n; n *= 10) {
      for (const auto prec : {spoutflow::Precision::float32, spoutflow::Precision::float64}) {
        spoutflow::Scene s = base;
        s.count = n;
        s.precision = prec;
        s.steps = scaling_steps;
        s.warmup = 0.0;
        // at least --reps, more (up to 200) until ~2e7 particle-steps: the reps column
        const int nrep = int(std::max<long long>(reps, std::min<long long>(200, 20000000LL / (n * scaling_steps))));
        spoutflow::RunOptions o;
        o.quiet = true;
        std::vector<double> rates;
        std::uint64_t bpp = 0;
        for (int r = 0; r < nrep; ++r) {
          const auto res = spoutflow::run_scene(s, o);
          rates.push_back(res.measured_rate);
          bpp = res.bytes_per_particle;
        }
        std::sort(rates.begin(), rates.end());
        const double med = rates[rates.size() / 2];
        const double real = prec == spoutflow::Precision::float32 ? 4.0 : 8.0;
        const double bstep = 13.0 * real + 25.0;
        std::printf("| %10lld | %9s | %6lld | %4d | %16.4g | %12.2f | %12llu | %10.1f | %10.0f | %14.4g | %8.1f%% |\n", n,
                    spoutflow::to_string(prec), (long long)s.steps, nrep, med, 1e9 / med, (unsigned long long)bpp,
                    double(bpp) * double(n) / 1048576.0, bstep, bw / bstep, 100.0 * med / (bw / bstep));
        std::fflush(stdout);
      }
    }
    }

    if (want("models")) {
    std::printf("\n# wall-impact models: %lld particles, %.3g s simulated from the bed start, median of %d\n", models_n,
                models_time, reps);
    std::printf("| %-17s | %9s | %16s | %14s | %12s | %12s |\n", "wall model", "precision", "particle-steps/s",
                "cost vs fixed", "impacts/p/s", "B/particle");
    std::printf("|:------------------|----------:|-----------------:|---------------:|-------------:|-------------:|\n");
    for (const auto prec : {spoutflow::Precision::float32, spoutflow::Precision::float64}) {
      double fixed_rate = 0.0;
      for (const auto& model : spoutflow::wall_model_presets()) {
        if (model == "polynomial") continue;   // needs user coefficients; same cost as grant-tabakoff
        spoutflow::Scene s = base;
        spoutflow::set_wall_model(s, model);
        s.count = models_n;
        s.precision = prec;
        s.steps = 0;
        s.duration = models_time;
        s.warmup = 0.0;
        spoutflow::RunOptions o;
        o.quiet = true;
        std::vector<double> rates;
        spoutflow::RunResult last;
        for (int r = 0; r < reps; ++r) {
          last = spoutflow::run_scene(s, o);
          rates.push_back(last.particle_steps_per_second);
        }
        std::sort(rates.begin(), rates.end());
        const double med = rates[rates.size() / 2];
        if (model == "fixed") fixed_rate = med;
        std::printf("| %-17s | %9s | %16.4g | %13.2fx | %12.4g | %12llu |\n", model.c_str(), spoutflow::to_string(prec), med,
                    fixed_rate > 0 ? fixed_rate / med : 1.0,
                    double(last.impacts) / (double(models_n) * last.simulated_time),
                    (unsigned long long)last.bytes_per_particle);
        std::fflush(stdout);
      }
    }
    }

    // The statistics: the same runs with [statistics] switched off and on, interleaved so that
    // a noisy machine affects each configuration alike.
    if (want("stats")) {
    std::printf("\n# run statistics: %lld particles, %.3g s simulated, sample_interval %g s, median of %d (interleaved)\n",
                models_n, models_time, base.sample_interval, reps);
    std::printf("| %-22s | %16s | %14s | %16s | %12s |\n", "statistics", "particle-steps/s", "cost vs off",
                "stats share wall", "B/particle");
    std::printf("|:-----------------------|-----------------:|---------------:|-----------------:|-------------:|\n");
    const char* names[3] = {"off", "tracking", "tracking + profiles"};
    std::vector<double> rates[3], shares[3];
    std::uint64_t bpp[3] = {0, 0, 0};
    for (int r = 0; r < reps; ++r) {
      for (int c = 0; c < 3; ++c) {
        spoutflow::Scene s = base;
        s.count = models_n;
        s.steps = 0;
        s.duration = models_time;
        s.warmup = 0.0;
        s.statistics.tracking = c >= 1;
        s.statistics.profiles = c >= 2;
        spoutflow::RunOptions o;
        o.quiet = true;
        const auto res = spoutflow::run_scene(s, o);
        rates[c].push_back(res.particle_steps_per_second);
        shares[c].push_back(res.stats_seconds / res.wall_seconds);
        bpp[c] = res.bytes_per_particle;
      }
    }
    double off = 0.0;
    for (int c = 0; c < 3; ++c) {
      std::sort(rates[c].begin(), rates[c].end());
      std::sort(shares[c].begin(), shares[c].end());
      const double med = rates[c][rates[c].size() / 2];
      if (c == 0) off = med;
      std::printf("| %-22s | %16.4g | %13.3fx | %15.1f%% | %12llu |\n", names[c], med, off / med,
                  100.0 * shares[c][shares[c].size() / 2], (unsigned long long)bpp[c]);
    }
    std::printf("(stats share: wall-clock share of all statistics kernels, the existing per-zone sampling included)\n");
    }

    if (want("sort")) sort_table(lattice_scene, lattice_base, sort_n, reps);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Exit codes as the CLI's: 2 bad input (options, scenes), 5 not enough memory, 4 anything else.
  // A scene a run refuses (SceneError) propagates out of the Kokkos session, which finalizes on the way.
  try {
    return bench(argc, argv);
  } catch (const spoutflow::ResourceError& e) {
    std::fprintf(stderr, "spoutflow_bench_push: %s\n", e.what());
    return 5;
  } catch (const spoutflow::SceneError& e) {
    std::fprintf(stderr, "spoutflow_bench_push: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spoutflow_bench_push: %s\n", e.what());
    return 4;
  }
}
