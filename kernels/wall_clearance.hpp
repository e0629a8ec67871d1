// wall_clearance.hpp: the no-leak invariant phi(x) >= r, counted over all active particles
// (docs/physics.md 8.1). Runs after every step in the tests and once at the end of every run.
#pragma once
#include <cstdint>
#include "particle_store.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

template <class Exec, class Real, class Mem, class Bed>
std::int64_t count_wall_violations(const Exec& exec, const ParticleStore<Real, Mem>& p, const Bed& bed) {
  const auto x = p.x, y = p.y, z = p.z, d = p.d;
  const auto status = p.status;
  std::int64_t bad = 0;
  Kokkos::parallel_reduce(
      "spoutflow::count_wall_violations", Kokkos::RangePolicy<Exec>(exec, 0, p.size()),
      KOKKOS_LAMBDA(const std::size_t i, std::int64_t& n) {
        if (status(i) != status_active) return;
        if (!(bed.phi(Vec3<Real>{x(i), y(i), z(i)}) >= Real(0.5) * d(i))) n += 1;
      },
      bad);
  return bad;
}

}  // namespace spoutflow
