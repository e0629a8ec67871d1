// bench_push.cpp: particle-steps per second of the complete push of the flagship scene
// (gas sampling, drag, gravity, integration, wall impacts, statistics sampling), through the
// same run_scene() users call. Two tables: 1e5..1e7 particles in float and double; then each
// wall-impact model at a fixed N, its cost relative to fixed coefficients.
// A third table: the cost of the run statistics (kernels/run_statistics.hpp) at --models-n
// particles, all off vs tracking only vs tracking and profiles, the three interleaved per rep.
//   spoutflow_bench_push [SCENE] [--max-n N] [--reps R] [--models-n N] [--models-time T] [--stats-only]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "kokkos_session.hpp"
#include "stream_triad.hpp"
#include "scene.hpp"
#include "simulation.hpp"

int main(int argc, char** argv) {
  std::string scene_path = "scenes/wurster_analytic.toml";   // the push alone: no lattice spin-up per run
  long long max_n = 10000000;
  int reps = 3;
  long long models_n = 100000;
  double models_time = 0.3;   // s simulated: particles circulate, so the wall mix is the flagship's
  bool stats_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--max-n") && i + 1 < argc) max_n = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--models-n") && i + 1 < argc) models_n = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--models-time") && i + 1 < argc) models_time = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--stats-only")) stats_only = true;
    else if (argv[i][0] != '-') scene_path = argv[i];
    else if (std::strncmp(argv[i], "--kokkos", 8) != 0) {
      std::fprintf(stderr, "usage: spoutflow_bench_push [SCENE] [--max-n N] [--reps R] [--models-n N] [--models-time T] [--stats-only] [--kokkos-...]\n");
      return 2;
    }
  }
  std::vector<std::string> kokkos_args;
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--kokkos", 8) == 0) kokkos_args.push_back(argv[i]);
  {
    spoutflow::KokkosSession kokkos(0, kokkos_args);
    spoutflow::Scene base = spoutflow::load_scene(scene_path);
    std::printf("# spoutflow push benchmark: %s, backend %s x %d, dt = %g s, median of %d\n", scene_path.c_str(),
                Kokkos::DefaultExecutionSpace::name(), spoutflow::compat::concurrency(), base.dt, reps);
    std::printf("# particles start at rest in the annulus bed (the scene's injection, not timed); statistics sampling included\n");
    // Roofline: the bytes one particle-step must move to and from memory, counted from the
    // layout (particle_store.hpp, run_statistics.hpp): read x, y, z, vx, vy, vz, d (7 reals),
    // status (1 B), the clearance bound (4 B) and the two tracking steps (8 B); write back the
    // 6 reals, the bound and the tracking steps. Gas and SDF lookups are not counted (analytic,
    // or a lattice of ~1-2 MB that stays in cache); impacts are rare.
    const double bw = spoutflow::stream_triad_bandwidth();
    std::printf("# STREAM triad (same threads): %.1f GB/s; roofline = bandwidth / bytes per particle-step\n", bw * 1e-9);
    std::printf("| %10s | %9s | %6s | %16s | %12s | %12s | %10s | %10s | %14s | %9s |\n", "particles", "precision", "steps",
                "particle-steps/s", "ns/p-step", "B/particle", "MiB", "B/p-step", "roofline p-s/s", "fraction");
    std::printf("|-----------:|----------:|-------:|-----------------:|-------------:|-------------:|-----------:|-----------:|---------------:|----------:|\n");
    for (long long n = 10000; n <= max_n && !stats_only; n *= 10) {
      for (const auto prec : {spoutflow::Precision::float32, spoutflow::Precision::float64}) {
        spoutflow::Scene s = base;
        s.count = n;
        s.precision = prec;
        // about 2e7 particle-steps per measurement
        s.steps = std::max<long long>(5, 20000000LL / n);
        s.warmup = 0.0;
        spoutflow::RunOptions o;
        o.quiet = true;
        std::vector<double> rates;
        std::uint64_t bpp = 0;
        for (int r = 0; r < reps; ++r) {
          const auto res = spoutflow::run_scene(s, o);
          rates.push_back(res.particle_steps_per_second);
          bpp = res.bytes_per_particle;
        }
        std::sort(rates.begin(), rates.end());
        const double med = rates[rates.size() / 2];
        const double real = prec == spoutflow::Precision::float32 ? 4.0 : 8.0;
        const double bstep = 13.0 * real + 25.0;
        std::printf("| %10lld | %9s | %6lld | %16.4g | %12.2f | %12llu | %10.1f | %10.0f | %14.4g | %8.1f%% |\n", n,
                    spoutflow::to_string(prec), (long long)s.steps, med, 1e9 / med, (unsigned long long)bpp,
                    double(bpp) * double(n) / 1048576.0, bstep, bw / bstep, 100.0 * med / (bw / bstep));
        std::fflush(stdout);
      }
    }

    if (!stats_only) {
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
  return 0;
}
