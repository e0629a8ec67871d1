// bench_lattice.cpp: MLUPS of the D3Q19 stream-collide (TRT + Smagorinsky, no forcing) on closed
// cubes, against the bandwidth roofline: STREAM triad bandwidth / bytes moved per cell update
// (19 population reads + 19 writes + rho and u writes of Real, 1 flag byte; the sparse wall pass
// over the face cells moves more, which the fraction absorbs). Table to stdout.
//   spoutflow_bench_lattice [--sizes 64,128,192,256] [--precision float|double|both] [--reps R]
//                           [--updates U (cell updates per measurement)] [--smagorinsky C (0.1; 0: TRT alone)]
//                           [--no-stream] [--kokkos-...]
// --no-stream skips the bandwidth measurement (no roofline columns): for perf/instructions.sh,
// where valgrind would spend minutes on the STREAM arrays.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "kokkos_session.hpp"
#include "lattice_solver.hpp"
#include "stream_triad.hpp"

namespace {

struct AllGas {
  KOKKOS_INLINE_FUNCTION spoutflow::SdfHit<double> query(const spoutflow::Vec3<double>&) const {
    return {1e30, {0, 0, 1}, spoutflow::wall_vessel};
  }
};

template <class Real>
void bench(int n, int reps, double updates, double bandwidth, double smagorinsky) {
  using namespace spoutflow;
  LatticeBox box;
  box.n[0] = box.n[1] = box.n[2] = n;
  auto geom = build_lattice_geometry<Real>(AllGas{}, box, LatticeInlet{}, 1.0);
  LatticeUnits units;
  units.dx = units.dt = units.rho = 1.0;
  units.tau = 0.6;
  units.smagorinsky = smagorinsky;   // 0: plain TRT (the collision without the strain-rate moments and sqrt)
  LatticeSolver<Real> s(geom, units);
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
  const double roof = bandwidth > 0 ? bandwidth / bytes / 1e6 : 0.0;
  std::printf("| %4d^3 | %9s | %10lld | %6.1f | %5lld | %9.0f | %8.1f | %9.1f | %8.0f %% |\n", n,
              sizeof(Real) == 4 ? "float" : "double", (long long)geom.n_fluid,
              100.0 * double(geom.n_fluid - geom.n_boundary) / double(geom.n_fluid), steps, bytes, med, roof,
              roof > 0 ? 100.0 * med / roof : 0.0);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {64, 128, 192, 256};
  std::string prec = "both";
  int reps = 3;
  double updates = 2e8;
  bool stream = true;
  double smag = 0.1;
  std::vector<std::string> kokkos_args;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) {
      sizes.clear();
      std::stringstream ss(argv[++i]);
      std::string t;
      while (std::getline(ss, t, ',')) sizes.push_back(std::atoi(t.c_str()));
    } else if (!std::strcmp(argv[i], "--precision") && i + 1 < argc) {
      prec = argv[++i];
    } else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--updates") && i + 1 < argc) {
      updates = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--smagorinsky") && i + 1 < argc) {
      smag = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--no-stream")) {
      stream = false;
    } else if (std::strncmp(argv[i], "--kokkos", 8) == 0) {
      kokkos_args.push_back(argv[i]);
    } else {
      std::fprintf(stderr, "usage: spoutflow_bench_lattice [--sizes 64,128,...] [--precision float|double|both] "
                           "[--reps R] [--updates U] [--smagorinsky C] [--no-stream] [--kokkos-...]\n");
      return 2;
    }
  }
  spoutflow::KokkosSession kokkos(0, kokkos_args);
  const double bw = stream ? spoutflow::stream_triad_bandwidth() : 0.0;
  std::printf("# spoutflow lattice benchmark: D3Q19 TRT + Smagorinsky (C_s %g), closed cubes, backend %s x %d, median of %d\n",
              smag, Kokkos::DefaultExecutionSpace::name(), spoutflow::compat::concurrency(), reps);
  std::printf("# STREAM triad bandwidth: %.1f GB/s (median of 10, 3 x 256 MiB arrays)\n", bw / 1e9);
  std::printf("| %6s | %9s | %10s | %6s | %5s | %9s | %8s | %9s | %10s |\n", "cube", "precision", "fluid cells",
              "bulk %", "steps", "B/update", "MLUPS", "roofline", "of roofline");
  std::printf("|-------:|----------:|-----------:|-------:|------:|----------:|---------:|----------:|-----------:|\n");
  for (int n : sizes) {
    if (prec == "float" || prec == "both") bench<float>(n, reps, updates, bw, smag);
    if (prec == "double" || prec == "both") bench<double>(n, reps, updates, bw, smag);
  }
  return 0;
}
