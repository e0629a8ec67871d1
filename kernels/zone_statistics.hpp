// zone_statistics.hpp: one pass over the particles that counts them per zone (draft tube,
// annulus, gap, fountain), sums their vertical velocity and its square in fixed point, and
// bins it (for medians). Integer sums and bin counts are exact and order-free: identical on
// 1 or N threads and on any backend.
#pragma once
#include "int_sum_reducer.hpp"
#include "particle_store.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

namespace zstat {
constexpr int count = 0;                 // [num_zones] active particles per zone
constexpr int vz_sum = num_zones;        // [num_zones] sum v_z, units of vz_unit
constexpr int vz2_sum = 2 * num_zones;   // [num_zones] sum v_z^2, units of vz2_unit
constexpr int size = 3 * num_zones;
constexpr double vz_unit = 1e-6;         // m/s: 1e7 particles at 100 m/s stay below 2^63
constexpr double vz2_unit = 1e-6;        // m^2/s^2
// v_z histogram: bins of vz_bin over [-vz_range, vz_range), plus one open bin at each end
constexpr double vz_bin = 0.01;          // m/s: medians are resolved to half of this
constexpr double vz_range = 10.0;
constexpr int vz_bins = int(2 * vz_range / vz_bin) + 2;
}  // namespace zstat
using ZoneSample = IntArray<zstat::size>;

template <class Mem>
using ZoneHistogram = Kokkos::View<std::int64_t**, Mem>;   // (num_zones, vz_bins), accumulated

// An empty `hist` (the time series' warm-up samples) takes the moments only, no histogram.
template <class Exec, class Real, class Mem>
ZoneSample sample_zones(const Exec& exec, const ParticleStore<Real, Mem>& p, const SpoutBed<Real>& bed,
                        const ZoneHistogram<Mem>& hist) {
  const auto x = p.x, y = p.y, z = p.z, vz = p.vz;
  const auto status = p.status;
  compat::ScatterView<std::int64_t**, typename ZoneHistogram<Mem>::array_layout, Exec> scatter(hist);
  const bool binned = hist.extent(0) > 0;
  ZoneSample out;
  auto kernel = KOKKOS_LAMBDA(const std::size_t i, ZoneSample& s) {
    if (status(i) != status_active) return;
    const int zn = bed.zone(Vec3<Real>{x(i), y(i), z(i)});
    const Real w = vz(i);
    s.v[zstat::count + zn] += 1;
    s.v[zstat::vz_sum + zn] += to_fixed(w, zstat::vz_unit);
    s.v[zstat::vz2_sum + zn] += to_fixed(w * w, zstat::vz2_unit);
    if (!binned) return;
    const double b = (double(w) + zstat::vz_range) / zstat::vz_bin;
    const int bin = b < 0 ? 0 : (b >= zstat::vz_bins - 2 ? zstat::vz_bins - 1 : 1 + int(b));
    auto acc = scatter.access();
    acc(zn, bin) += 1;
  };
  Kokkos::parallel_reduce("spoutflow::sample_zones", Kokkos::RangePolicy<Exec>(exec, 0, p.size()), kernel,
                          IntArraySum<zstat::size, Kokkos::HostSpace>(out));
  if (binned) {
    ZoneHistogram<Mem> target = hist;   // contribute() takes a non-const View; this copy shares the data
    compat::contribute(target, scatter);
  }
  return out;
}

// The bin the median of a binned distribution falls in (-1: empty); host side. A caller whose
// end bins are open-ended checks it: a median there is only bounded by the bin's edge.
inline int histogram_median_bin(const std::int64_t* bins, int n) {
  std::int64_t total = 0;
  for (int k = 0; k < n; ++k) total += bins[k];
  if (total == 0) return -1;
  std::int64_t below = 0;
  for (int k = 0; k < n; ++k) {
    if (2.0 * double(below + bins[k]) >= double(total)) return k;
    below += bins[k];
  }
  return n - 1;
}

// Median of a binned distribution (bin centres, linear inside the median bin); host side.
inline double histogram_median(const std::int64_t* bins, int n, double lo, double width) {
  std::int64_t total = 0;
  for (int k = 0; k < n; ++k) total += bins[k];
  if (total == 0) return 0.0;
  const double half = 0.5 * double(total);
  std::int64_t below = 0;
  for (int k = 0; k < n; ++k) {
    if (double(below + bins[k]) >= half) {
      const double frac = bins[k] > 0 ? (half - double(below)) / double(bins[k]) : 0.5;
      return lo + (double(k) + frac) * width;
    }
    below += bins[k];
  }
  return lo + double(n) * width;
}

}  // namespace spoutflow
