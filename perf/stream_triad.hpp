// stream_triad.hpp: the machine's sustainable memory bandwidth, measured the way STREAM does
// (McCalpin): the triad a(i) = b(i) + s c(i) over arrays much larger than the caches, on the
// same execution space and thread count as the kernel it is compared with, median of repeats.
// Bytes counted per element: 3 x 8 (two reads, one write; write-allocate traffic not counted,
// as in STREAM — the lattice's byte counts follow the same convention).
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "kokkos_compat.hpp"

namespace spoutflow {

// Median triad bandwidth in bytes/s; n elements per array (default 2^25 doubles = 256 MiB each).
template <class Exec = Kokkos::DefaultExecutionSpace>
double stream_triad_bandwidth(std::size_t n = std::size_t(1) << 25, int reps = 10, const Exec& exec = Exec()) {
  using V = Kokkos::View<double*, typename Exec::memory_space>;
  V a("spoutflow::stream::a", n), b("spoutflow::stream::b", n), c("spoutflow::stream::c", n);
  const double s = 3.0;
  const Kokkos::RangePolicy<Exec> policy(exec, 0, n);
  auto init = KOKKOS_LAMBDA(const std::size_t i) {   // first touch by the threads that use the data
    a(i) = 0.0;
    b(i) = 1.0;
    c(i) = 2.0;
  };
  Kokkos::parallel_for("spoutflow::stream::init", policy, init);
  auto triad = KOKKOS_LAMBDA(const std::size_t i) { a(i) = b(i) + s * c(i); };
  exec.fence();
  std::vector<double> bw;
  for (int r = 0; r < reps + 1; ++r) {
    Kokkos::Timer t;
    Kokkos::parallel_for("spoutflow::stream::triad", policy, triad);
    exec.fence();
    const double sec = t.seconds();
    if (r > 0) bw.push_back(3.0 * sizeof(double) * double(n) / sec);   // first run: warm-up
  }
  std::sort(bw.begin(), bw.end());
  return bw[bw.size() / 2];
}

}  // namespace spoutflow
