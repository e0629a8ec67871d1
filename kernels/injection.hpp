// injection.hpp: places N particles in a region of the bed with the counter-based RNG keyed by
// (seed, particle id), uniformly in volume, never inside or touching a wall (phi >= r (1 + margin)).
// A rank injects its block of ids (first_id on): particle k is the same wherever it is placed.
#pragma once
#include <cstdint>
#include "counter_rng.hpp"
#include "particle_store.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

// An annular region r_min <= r <= r_max, z_min <= z <= z_max (r_min = 0: a solid cylinder).
struct InjectionRegion {
  double r_min, r_max, z_min, z_max;
  double diameter;                  // particle diameter, m
  double velocity[3];               // initial velocity, m/s
  double clearance = 0.01;          // extra gap to the walls, as a fraction of the radius
};

constexpr int injection_attempts = 64;   // rejection-sampling tries per particle

// Returns the number of particles that found no free spot in `injection_attempts` tries (they are
// left with status_error); a non-zero count means the region is (nearly) all wall.
template <class Exec, class Real, class Mem, class Bed>
std::int64_t inject_particles(const Exec& exec, const ParticleStore<Real, Mem>& p, const Bed& bed,
                              const InjectionRegion& reg, std::uint64_t seed, std::uint64_t first_id = 0) {
  const auto x = p.x, y = p.y, z = p.z, vx = p.vx, vy = p.vy, vz = p.vz, dia = p.d;
  const auto id = p.id, impacts = p.impacts;              // uint32 (one type per auto declaration)
  const auto status = p.status, last_wall = p.last_wall;  // uint8
  const InjectionRegion R = reg;
  std::int64_t failed = 0;
  auto kernel = KOKKOS_LAMBDA(const std::size_t i, std::int64_t& nfail) {
    const Real rp = Real(0.5 * R.diameter);
    const Real need = rp * Real(1.0 + R.clearance);
    const std::uint64_t k_id = first_id + i;
    const CounterRng rng(seed, k_id, 0, /*stream: injection*/ 1);
    bool placed = false;
    Vec3<Real> pos{Real(0), Real(0), Real(0)};
    for (int k = 0; k < injection_attempts && !placed; ++k) {
      // uniform in volume: r^2 uniform between r_min^2 and r_max^2
      const double r2 = R.r_min * R.r_min + rng.uniform(3 * k) * (R.r_max * R.r_max - R.r_min * R.r_min);
      const double th = 6.283185307179586 * rng.uniform(3 * k + 1);
      const double zz = R.z_min + rng.uniform(3 * k + 2) * (R.z_max - R.z_min);
      const double rr = kmath::sqrt(r2);
      pos = {Real(rr * kmath::cos(th)), Real(rr * kmath::sin(th)), Real(zz)};
      placed = bed.phi(pos) >= need;
    }
    x(i) = pos.x; y(i) = pos.y; z(i) = pos.z;
    vx(i) = Real(R.velocity[0]); vy(i) = Real(R.velocity[1]); vz(i) = Real(R.velocity[2]);
    dia(i) = Real(R.diameter);
    id(i) = std::uint32_t(k_id);
    impacts(i) = 0;
    last_wall(i) = 255;
    status(i) = placed ? std::uint8_t(status_active) : std::uint8_t(status_error);
    if (!placed) nfail += 1;
  };
  Kokkos::parallel_reduce("spoutflow::inject", Kokkos::RangePolicy<Exec>(exec, 0, p.size()), kernel, failed);
  return failed;
}

}  // namespace spoutflow
