// scene_setup.hpp: turns a validated Scene (SI, host) into the small trivially copyable
// parameter structs the kernels take, and checks what only the geometry can tell
// (an injection region that lies in a wall, a particle count beyond memory).
#pragma once
#include <cstdint>
#include <string>
#include <type_traits>

#include "gas_analytic.hpp"
#include "injection.hpp"
#include "particle_push.hpp"
#include "run_statistics.hpp"
#include "scene.hpp"
#include "wall_impact.hpp"

namespace spoutflow {

// A scene that is valid but does not fit this machine (exit code 5 in the CLI).
class ResourceError : public SceneError {
 public:
  using SceneError::SceneError;
};

SpoutGasParams gas_params(const Scene& s);
// The bins and switches of the run statistics ([statistics] with the geometry and dt).
StatisticsLayout statistics_layout(const Scene& s);
InjectionRegion injection_region(const Scene& s);

template <class Real>
FixedRestitution<Real> fixed_walls(const Scene& s) {
  FixedRestitution<Real> w{};
  for (int k = 0; k < num_walls; ++k) {
    w.e_n[k] = Real(s.walls[k].e_n);
    w.e_t[k] = Real(s.walls[k].e_t);
  }
  return w;
}

template <class Real>
PushParams<Real> push_params(const Scene& s) {
  PushParams<Real> p{};
  p.dt = Real(s.dt);
  const double buoyancy = 1.0 - s.gas_density / s.density;   // g (1 - rho_g / rho_p), docs/physics.md 3.4
  p.accel = {Real(0), Real(0), Real(-s.gravity * buoyancy)};
  p.particle_density = Real(s.density);
  p.fluid = {Real(s.gas_density), Real(s.gas_viscosity)};
  p.contact_tol = default_contact_tol<Real>();
  p.rest_speed = Real(s.rest_speed);
  p.seed = s.seed;
  return p;
}

// The drag law of type Drag with the scene's parameters (Haider-Levenspiel: its sphericity; with
// Magnus lift, whether the shear lift is on too).
template <class Drag>
Drag drag_law(const Scene& s) {
  if constexpr (std::is_same_v<Drag, DragHaiderLevenspiel>) {
    return DragHaiderLevenspiel(s.sphericity);
  } else if constexpr (lift_of<Drag>::spins) {
    Drag d{};
    d.lift.saffman = s.lift == LiftKind::saffman_mei;
    return d;
  } else {
    return (void)s, Drag{};
  }
}

// True when every wall uses fixed e_n, e_t without roughness: the run takes the FixedRestitution path.
bool all_walls_fixed(const Scene& s);

// The impact model of each wall, with derived parameters (Thornton-Ning yield velocity from the
// materials, Sommerfeld-Huber tilt from the roughness) worked out here, once.
WallModel<double> wall_model(const Scene& s, int wall);

template <class Real>
WallModelSet<Real> wall_model_set(const Scene& s) {
  WallModelSet<Real> set{};
  for (int w = 0; w < num_walls; ++w) {
    const WallModel<double> m = wall_model(s, w);
    WallModel<Real>& o = set.wall[w];
    o.normal = m.normal;
    o.tangential = m.tangential;
    o.e_n = Real(m.e_n);
    o.e_t = Real(m.e_t);
    for (int k = 0; k < max_poly; ++k) { o.cn[k] = Real(m.cn[k]); o.ct[k] = Real(m.ct[k]); }
    o.yield_velocity = Real(m.yield_velocity);
    o.power_a = Real(m.power_a);
    o.power_b = Real(m.power_b);
    o.friction = Real(m.friction);
    o.beta0 = Real(m.beta0);
    o.roughness_sigma = Real(m.roughness_sigma);
  }
  return set;
}

// Fraction of a pilot sample of the injection region with room for a particle (host-side,
// same geometry and RNG as the kernel): the "free" fraction `spoutflow validate` prints.
// Throws SceneError when it is zero.
constexpr int injection_pilot_points = 4096;
double check_injection_region(const Scene& s);

// Bytes the particle arrays of a scene need (with the statistics' per-particle tracking arrays), and a ResourceError refusal when they exceed
// the memory this machine has available (docs/physics.md 8.4).
std::uint64_t particle_bytes(const Scene& s);
std::uint64_t available_memory_bytes();
void check_memory(const Scene& s);

// For gas.model = "lattice": throws SceneError naming the [lattice] keys for an unstable setup,
// ResourceError when the lattice does not fit in memory (scene_lattice_setup, lattice_gas.hpp),
// `copies` times over (the ranks of a node each hold the whole lattice, and their slabs of it).
void check_lattice(const Scene& s, double copies = 1.0);

// Every check a run makes before it starts: the scene's rules (validate_scene), an injection
// region with room, the particles' memory, the lattice's stability and memory. run_scene and
// `spoutflow validate` both call it, so "valid" means that `run` would start. Returns the free
// fraction of the injection region (check_injection_region).
double check_runnable(const Scene& s);

}  // namespace spoutflow
