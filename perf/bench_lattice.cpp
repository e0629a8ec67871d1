// bench_lattice.cpp: MLUPS of the D3Q19 stream-collide (TRT or regularised, + Smagorinsky, no forcing) on closed
// cubes, against the bandwidth roofline: STREAM triad bandwidth / bytes moved per cell update
// (19 population reads + 19 writes + rho and u writes of Real, 1 flag byte; the sparse wall pass
// over the face cells moves more, which the fraction absorbs). Table to stdout.
//   spoutflow_bench_lattice [--sizes 64,128,192,256] [--precision float|double|both] [--reps R]
//                           [--updates U (cell updates per measurement)] [--smagorinsky C (0.1; 0: TRT alone)]
//                           [--collision trt|regularized] [--no-stream] [--kokkos-...]
// --no-stream skips the bandwidth measurement (the roofline columns say "-"): for
// perf/instructions.sh, where valgrind would spend minutes on the STREAM arrays. The command
// line is the CLI's (CLI11): --help lists every option with its default, a value out of its
// range is refused with exit code 2 and a message before anything runs.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "bench_cli.hpp"
#include "kokkos_session.hpp"
#include "lattice_case.hpp"
#include "lattice_solver.hpp"
#include "stream_triad.hpp"

namespace {

template <class Real>
void bench(int n, int reps, double updates, double bandwidth, double smagorinsky, spoutflow::LatticeCollision op) {
  using namespace spoutflow;
  auto geom = build_lattice_geometry<Real>(lattice_case::AllGas{}, lattice_case::cube(n, n, n, false), LatticeInlet{}, 1.0);
  // smagorinsky 0: plain TRT (the collision without the strain-rate moments and sqrt)
  const LatticeUnits units = lattice_case::unit_lattice(0.6, smagorinsky);
  LatticeOptions opt;
  opt.collision = op;
  LatticeSolver<Real> s(geom, units, opt);
  s.set_uniform(1.0, 0.02, 0.01, -0.01);
  const long long steps = std::max<long long>(2, (long long)(updates / double(geom.n_fluid)));
  s.step(1);   // warm-up (page faults of f_next)
  std::vector<double> mlups;
  for (int r = 0; r < reps; ++r) {
    Kokkos::Timer t;
    s.step(steps);
    mlups.push_back(double(geom.n_fluid) * double(steps) / t.seconds() / 1e6);
  }
  if (s.check().nonfinite != 0) std::printf("# warning: non-finite field at %d^3\n", n);
  std::sort(mlups.begin(), mlups.end());
  const double med = mlups[mlups.size() / 2];
  const double bytes = LatticeSolver<Real>::bytes_per_update(false);
  // Without a measured bandwidth (--no-stream) there is no roofline: "-", not 0.
  char roof_text[32] = "-", share_text[32] = "-";
  if (bandwidth > 0) {
    const double roof = bandwidth / bytes / 1e6;
    std::snprintf(roof_text, sizeof roof_text, "%.1f", roof);
    std::snprintf(share_text, sizeof share_text, "%.0f %%", 100.0 * med / roof);
  }
  std::printf("| %4d^3 | %9s | %10lld | %6.1f | %5lld | %9.0f | %8.1f | %9s | %10s |\n", n,
              sizeof(Real) == 4 ? "float" : "double", (long long)geom.n_fluid,
              100.0 * double(geom.n_fluid - geom.n_boundary) / double(geom.n_fluid), steps, bytes, med, roof_text,
              share_text);
  std::fflush(stdout);
}

int run(int argc, char** argv) {
  std::vector<int> sizes = {64, 128, 192, 256};
  std::string prec = "both";
  int reps = 3;
  double updates = 2e8;
  bool no_stream = false;
  double smag = 0.1;
  std::string collision = "trt";
  CLI::App app{"spoutflow_bench_lattice: MLUPS of the D3Q19 stream-collide (TRT + Smagorinsky) on closed cubes, "
               "against the STREAM-triad bandwidth roofline (table to stdout).\n"
               "Kokkos options (--kokkos-...) pass through to Kokkos. Exit codes: 0 done, 2 bad input, 4 failure."};
  app.option_defaults()->always_capture_default();
  app.allow_extras();
  app.add_option("--sizes", sizes, "cube edges in cells, comma-separated")->delimiter(',')->check(CLI::Range(4, 1024));
  app.add_option("--precision", prec, "float, double or both")->check(CLI::IsMember({"float", "double", "both"}));
  app.add_option("--reps", reps, "measurements per cube and precision, median printed")->check(CLI::Range(1, 1000));
  app.add_option("--updates", updates, "cell updates per measurement (steps = updates / fluid cells, at least 2)")
      ->check(CLI::Range(1.0, 1e13));
  app.add_option("--smagorinsky", smag, "Smagorinsky constant C_s (0: TRT alone)")->check(CLI::Range(0.0, 1.0));
  app.add_option("--collision", collision, "collision operator: trt or regularized (recursive-regularised)")
      ->check(CLI::IsMember({"trt", "regularized"}));
  app.add_flag("--no-stream", no_stream, "skip the STREAM-triad bandwidth measurement: no roofline columns");
  std::vector<std::string> kokkos_args;
  if (const auto stop = spoutflow::parse_bench_args(app, argc, argv, "spoutflow_bench_lattice", kokkos_args)) return *stop;
  spoutflow::KokkosSession kokkos(0, kokkos_args);
  const double bw = no_stream ? 0.0 : spoutflow::stream_triad_bandwidth();
  const auto op = collision == "trt" ? spoutflow::LatticeCollision::trt : spoutflow::LatticeCollision::regularized;
  std::printf("# spoutflow lattice benchmark: D3Q19 %s + Smagorinsky (C_s %g), closed cubes, backend %s x %d, median of %d\n",
              collision == "trt" ? "TRT" : "recursive-regularised", smag, Kokkos::DefaultExecutionSpace::name(), spoutflow::compat::concurrency(), reps);
  if (no_stream) std::printf("# STREAM triad bandwidth: not measured (--no-stream), so no roofline\n");
  else std::printf("# STREAM triad bandwidth: %.1f GB/s (median of 10, 3 x 256 MiB arrays)\n", bw / 1e9);
  std::printf("| %6s | %9s | %10s | %6s | %5s | %9s | %8s | %9s | %10s |\n", "cube", "precision", "fluid cells",
              "bulk %", "steps", "B/update", "MLUPS", "roofline", "of roofline");
  std::printf("|-------:|----------:|-----------:|-------:|------:|----------:|---------:|----------:|-----------:|\n");
  for (int n : sizes) {
    if (prec == "float" || prec == "both") bench<float>(n, reps, updates, bw, smag, op);
    if (prec == "double" || prec == "both") bench<double>(n, reps, updates, bw, smag, op);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return spoutflow::run_or_report(run, argc, argv, "spoutflow_bench_lattice"); }
