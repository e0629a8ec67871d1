// particle_store.hpp: the particles as a Structure of Arrays in Kokkos Views, in the memory of
// the execution space that pushes them, with the per-particle counters statistics need.
#pragma once
#include <cstdint>
#include <string>
#include "kokkos_compat.hpp"

namespace spoutflow {

// Fate of a particle (docs/physics.md 8.2): every particle has one, and the summary counts them.
enum ParticleStatus : std::uint8_t { status_active = 0, status_escaped = 1, status_error = 2 };

template <class Real, class MemSpace = Kokkos::DefaultExecutionSpace::memory_space>
struct ParticleStore {
  using real_view = Kokkos::View<Real*, MemSpace>;
  real_view x, y, z, vx, vy, vz, d;
  real_view wx, wy, wz;                             // angular velocity, rad/s; empty unless a wall model spins particles
  Kokkos::View<std::uint32_t*, MemSpace> id;        // persistent id, kept through any reordering
  Kokkos::View<std::uint32_t*, MemSpace> impacts;   // wall impacts so far
  Kokkos::View<std::uint8_t*, MemSpace> status;     // ParticleStatus
  Kokkos::View<std::uint8_t*, MemSpace> last_wall;  // WallId of the last impact, 255 if none
  // A lower bound of the wall clearance phi - r at the particle's position (m, 0: unknown), so
  // that a step that cannot reach a wall needs no SDF evaluation at all (particle_push.hpp).
  Kokkos::View<float*, MemSpace> clearance;

  ParticleStore() = default;
  explicit ParticleStore(std::size_t n, bool rotation = false)
      : x("x", n), y("y", n), z("z", n), vx("vx", n), vy("vy", n), vz("vz", n), d("d", n),
        wx("wx", rotation ? n : 0), wy("wy", rotation ? n : 0), wz("wz", rotation ? n : 0),
        id("id", n), impacts("impacts", n), status("status", n), last_wall("last_wall", n), clearance("clearance", n) {}

  // Every per-particle View with its name, f(name, view): what a checkpoint saves and a
  // reordering (particle_sort.hpp) permutes. Add a new array here and both follow.
  template <class F>
  void for_each_view(F&& f) const {
    f("x", x); f("y", y); f("z", z); f("vx", vx); f("vy", vy); f("vz", vz); f("d", d);
    f("wx", wx); f("wy", wy); f("wz", wz);
    f("id", id); f("impacts", impacts); f("status", status); f("last_wall", last_wall); f("clearance", clearance);
  }

  std::size_t size() const { return x.extent(0); }
  bool has_rotation() const { return wx.extent(0) == x.extent(0) && x.extent(0) > 0; }
  static constexpr std::size_t bytes_per_particle(bool rotation = false) {
    return (rotation ? 10 : 7) * sizeof(Real) + 2 * sizeof(std::uint32_t) + sizeof(float) + 2 * sizeof(std::uint8_t);
  }
};

}  // namespace spoutflow
