// two_way_coupling.hpp: the drag each particle exerts on the gas over a step, deposited on the
// lattice (two-way coupling, docs/physics.md 6), before the push moves the particles.
//
// With u, lambda and a frozen over the step (the exponential segment, integrators.hpp) the drag
// impulse per unit mass is  dv - a dt = dt [lambda (u - v0) phi1(lambda dt) + a (phi1 - 1)],
// exact in free flight; the gas receives minus that times the particle mass, at the particle's
// start position. Impacts within the step and the midpoint rule's resampled gas are not
// reflected (the start-of-step rate is used); buoyancy is not returned to the gas.
#pragma once
#include "drag_laws.hpp"
#include "integrators.hpp"
#include "particle_push.hpp"

namespace spoutflow {

template <class Exec, class Real, class Mem, class Gas, class Drag, class Deposit>
void deposit_drag(const Exec& exec, const ParticleStore<Real, Mem>& p, const Gas& gas, const Drag& drag,
                  const PushParams<Real>& prm, const Deposit& dep) {
  const auto x = p.x, y = p.y, z = p.z, vx = p.vx, vy = p.vy, vz = p.vz, dia = p.d;
  const auto status = p.status;
  const PushParams<Real> P = prm;
  const Real mu18 = Real(18) * prm.fluid.viscosity;
  auto kernel = KOKKOS_LAMBDA(const std::size_t i) {
    if (status(i) != status_active) return;
    const Real d = dia(i);
    const Vec3<Real> xs{x(i), y(i), z(i)}, v{vx(i), vy(i), vz(i)};
    const Vec3<Real> u = gas.velocity(xs);
    const Real inv_tau_p = mu18 / (P.particle_density * d * d);
    const Real lambda = drag.rate(norm(u - v), d, inv_tau_p, P.fluid);
    Real p1, p2;
    phi12(lambda * P.dt, p1, p2);
    const Real mass = P.particle_density * Real(M_PI / 6.0) * d * d * d;
    const Vec3<Real> f = ((u - v) * (lambda * p1) + P.accel * (p1 - Real(1))) * mass;
    dep.deposit(xs, f * Real(-1));
  };
  Kokkos::parallel_for("spoutflow::two_way::deposit_drag", Kokkos::RangePolicy<Exec>(exec, 0, p.size()), kernel);
}

}  // namespace spoutflow
