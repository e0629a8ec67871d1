// zone_statistics.hpp: one pass over the particles that counts them per zone (draft tube,
// annulus, gap, fountain) and sums their vertical velocity and its square in fixed point, so
// means and spreads are exact integer sums: identical on 1 or N threads and on any backend.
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
}  // namespace zstat
using ZoneSample = IntArray<zstat::size>;

template <class Exec, class Real, class Mem>
ZoneSample sample_zones(const Exec& exec, const ParticleStore<Real, Mem>& p, const SpoutBed<Real>& bed) {
  const auto x = p.x, y = p.y, z = p.z, vz = p.vz;
  const auto status = p.status;
  ZoneSample out;
  auto kernel = KOKKOS_LAMBDA(const std::size_t i, ZoneSample& s) {
    if (status(i) != status_active) return;
    const int zn = bed.zone(Vec3<Real>{x(i), y(i), z(i)});
    const Real w = vz(i);
    s.v[zstat::count + zn] += 1;
    s.v[zstat::vz_sum + zn] += to_fixed(w, zstat::vz_unit);
    s.v[zstat::vz2_sum + zn] += to_fixed(w * w, zstat::vz2_unit);
  };
  Kokkos::parallel_reduce("spoutflow::sample_zones", Kokkos::RangePolicy<Exec>(exec, 0, p.size()), kernel,
                          IntArraySum<zstat::size, Kokkos::HostSpace>(out));
  return out;
}

}  // namespace spoutflow
