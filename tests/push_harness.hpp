// push_harness.hpp: small helpers for the push tests: particles placed from the host, stepped
// with a chosen physics combination on a chosen execution space, and read back.
#pragma once
#include <random>
#include <vector>

#include "gas_analytic.hpp"
#include "particle_push.hpp"
#include "wall_clearance.hpp"
#include "wall_impact.hpp"

namespace spoutflow::test {

template <class Real>
struct HostParticle {
  Vec3<Real> x, v;
  Real d;
};

template <class Real, class Mem>
void load(const ParticleStore<Real, Mem>& p, const std::vector<HostParticle<Real>>& in) {
  auto x = Kokkos::create_mirror_view(p.x), y = Kokkos::create_mirror_view(p.y), z = Kokkos::create_mirror_view(p.z);
  auto vx = Kokkos::create_mirror_view(p.vx), vy = Kokkos::create_mirror_view(p.vy), vz = Kokkos::create_mirror_view(p.vz);
  auto d = Kokkos::create_mirror_view(p.d);
  auto st = Kokkos::create_mirror_view(p.status);
  auto lw = Kokkos::create_mirror_view(p.last_wall);
  for (std::size_t i = 0; i < in.size(); ++i) {
    x(i) = in[i].x.x; y(i) = in[i].x.y; z(i) = in[i].x.z;
    vx(i) = in[i].v.x; vy(i) = in[i].v.y; vz(i) = in[i].v.z;
    d(i) = in[i].d;
    st(i) = status_active;
    lw(i) = 255;
  }
  Kokkos::deep_copy(p.x, x); Kokkos::deep_copy(p.y, y); Kokkos::deep_copy(p.z, z);
  Kokkos::deep_copy(p.vx, vx); Kokkos::deep_copy(p.vy, vy); Kokkos::deep_copy(p.vz, vz);
  Kokkos::deep_copy(p.d, d); Kokkos::deep_copy(p.status, st); Kokkos::deep_copy(p.last_wall, lw);
  Kokkos::deep_copy(p.impacts, 0u);
  Kokkos::deep_copy(p.clearance, 0.0f);   // positions were set from outside: no clearance known
}

template <class Real>
struct HostState {
  std::vector<HostParticle<Real>> p;
  std::vector<std::uint32_t> impacts;
  std::vector<std::uint8_t> status;
};

template <class Real, class Mem>
HostState<Real> read(const ParticleStore<Real, Mem>& p) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
  auto y = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.y);
  auto z = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.z);
  auto vx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.vx);
  auto vy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.vy);
  auto vz = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.vz);
  auto d = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.d);
  auto im = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.impacts);
  auto st = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.status);
  HostState<Real> s;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.p.push_back({{x(i), y(i), z(i)}, {vx(i), vy(i), vz(i)}, d(i)});
    s.impacts.push_back(im(i));
    s.status.push_back(st(i));
  }
  return s;
}

template <class Real>
FixedRestitution<Real> uniform_walls(double en, double et) {
  FixedRestitution<Real> w{};
  for (int k = 0; k < num_walls; ++k) { w.e_n[k] = Real(en); w.e_t[k] = Real(et); }
  return w;
}

template <class Real>
PushParams<Real> params(double dt, Vec3<double> accel, double rho_p = 2500.0, double rho_g = 1.205, double mu = 1.81e-5) {
  PushParams<Real> p{};
  p.dt = Real(dt);
  p.accel = {Real(accel.x), Real(accel.y), Real(accel.z)};
  p.particle_density = Real(rho_p);
  p.fluid = {Real(rho_g), Real(mu)};
  p.contact_tol = default_contact_tol<Real>();
  return p;
}

// n particles of diameter d at random points of the flagship geometry's gas, moving at `speed`
// in random directions (fixed seed): the load for the leak, energy and determinism tests.
inline std::vector<HostParticle<double>> fast_cloud(std::size_t n, double speed, double d, std::uint64_t seed) {
  const SpoutBed<double> bed{SpoutBedParams{}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<HostParticle<double>> out;
  while (out.size() < n) {
    const Vec3<double> x{0.075 * U(rng), 0.075 * U(rng), 0.3 + 0.3 * U(rng)};
    if (bed.phi(x) < 0.5 * d * 1.01) continue;
    Vec3<double> dir{U(rng), U(rng), U(rng)};
    const double l = norm(dir);
    if (l < 0.1 || l > 1.0) continue;
    out.push_back({x, dir * (speed / l), d});
  }
  return out;
}

// Every wall with e_n = 0.7 and Coulomb friction mu (the hard-sphere law without Walton's beta0):
// the sustained-contact tests.
template <class Real = double>
WallModelSet<Real> friction_walls(double mu) {
  WallModel<Real> m{};
  m.normal = NormalLaw::fixed;
  m.tangential = TangentialLaw::friction;
  m.e_n = Real(0.7);
  m.friction = Real(mu);
  WallModelSet<Real> walls{};
  for (auto& w : walls.wall) w = m;
  return walls;
}

// A tall bed, so free-flight tests never meet a wall.
inline SpoutBedParams tall_bed(double height) {
  SpoutBedParams g;
  g.vessel_height = height;
  return g;
}

}  // namespace spoutflow::test
