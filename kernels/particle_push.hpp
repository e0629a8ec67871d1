// particle_push.hpp: one time step for every particle: gas sampling, drag, lift and body force,
// integration along the analytic segment, and wall impacts found on the path itself.
//
// Impact detection (docs/physics.md 4.6, 8.1): the step's path is sphere-traced against the
// SDF. From a point with clearance g = phi - r the particle cannot touch a wall for g / V_max
// seconds, V_max the largest speed on the segment; when g is below a small fraction of r the
// trace still advances by that fraction (far less than any wall thickness, so no wall can be
// crossed unseen). A step ending in a wall is bisected to the contact time, the wall model turns
// the velocity, and a new segment starts from the contact point for the rest of the step.
// A contact slower than the rest threshold (normal speed in or out, m/s, the same in float and
// double: rest_speed, or under a forcing above 1 g the speed of the same hop height) against a
// forcing into the wall is sustained: the particle rests, slides or rolls on the wall with the
// wall's Coulomb friction (contact_segment, integrators.hpp).
// A bounded number of impacts and trace steps per particle-step keeps the loop finite; a
// particle out of budget stays at its last safe point (counted as `truncated`). Every position
// stored satisfies phi(x) >= r, evaluated with the same Real the kernel uses.
// Each particle carries a lower bound of its clearance; while it exceeds the farthest the
// particle can move in a step, the step is taken without evaluating the SDF at all (free flight
// far from walls, most of the draft tube and fountain).
#pragma once
#include <cstdint>
#include <stdexcept>
#include "counter_rng.hpp"
#include "drag_laws.hpp"
#include "impact_models.hpp"
#include "impact_statistics.hpp"
#include "int_sum_reducer.hpp"
#include "integrators.hpp"
#include "lift_forces.hpp"
#include "particle_store.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

template <class Real>
struct PushParams {
  Real dt;                 // s
  Vec3<Real> accel;        // body acceleration g (1 - rho_g/rho_p), m/s^2
  Real particle_density;   // kg/m^3
  Fluid<Real> fluid;
  std::uint64_t seed = 0;  // with the particle id and step, keys the random numbers of rough walls
  std::uint64_t step = 0;
  Real contact_tol = Real(1e-6);   // contact located to this fraction of the radius
  Real rest_speed = Real(0.01);    // m/s: a contact slower than this (normal speed, in or out) rests or slides
  Real min_advance = Real(0.2);    // least trace advance, as a fraction of the radius
  int max_impacts = 32;            // impacts resolved per particle-step
  int max_trace = 512;             // trace advances per particle-step (each may add a bisection of <= 64)
  Real max_speed = Real(1e4);      // m/s; faster is a numerical failure (30 x the speed of sound)
};

template <class Real> constexpr Real default_contact_tol() { return sizeof(Real) == 4 ? Real(2e-4) : Real(1e-6); }

// Layout of the per-step tally (exact integer sums); impact statistics go to the recorder.
namespace tally {
constexpr int impacts = 0;     // wall impacts resolved
constexpr int truncated = 1;   // particle-steps that ran out of impact/trace budget
constexpr int errors = 2;      // particles that became non-finite or unphysically fast this step
constexpr int resting = 3;     // resting/sliding contacts (no rebound)
constexpr int size = 4;
}  // namespace tally
using PushTally = IntArray<tally::size>;

namespace push_detail {

// Sliding on a curved wall: the constrained path is tangent to the wall where the contact was
// found, so over an advance s it dips ~s^2/(2R) into a wall of radius R (or leaves a convex one).
// The wall's normal force is what keeps a sliding sphere on it; it does no work, so the particle
// is put back along the wall normal to clearance tol/2 and goes on with its speed unchanged. A
// point x with clearance g < 0, at most `depth` inside the held wall (normal within ~8 degrees
// of n1 or n2, the walls it is held on), is moved to xp with clearance gp >= 0, h the wall first
// met; two passes because a crease has two walls. Anything else (a new wall, a deep dip) is
// located by bisection instead. A shallow dip into a wall not held (`other_wall`, h that wall)
// tells the bisection which wall the path enters: sliding into a corner, the held wall can be
// the nearest at every point the bisection tries, and the corner's second wall is then never met.
// The second move is divided by the slope the first one measured (clamped to [0.25, 1]): on a
// baked SDF the trilinear phi's gradient is other than 1 near a corner (0.7-1.1 at 1 mm
// cells, 0.2-1.0 at 0.5 mm, where a core resting in the corner has its centre near the ridge of
// the exact phi), and moves that assumed 1 left dips deeper than ~34 tol in the wall, so corner
// particles stalled (perf/RESULTS.md 19). The bound 0.25 caps the second move at 4x: in a
// crease, where the first move lifted the core off one wall only, the measured slope is not a
// gradient and can be near 0.
enum class Rejoin { on_wall, too_deep, other_wall };
template <class Bed, class Real>
KOKKOS_INLINE_FUNCTION Rejoin back_onto_held_wall(const Bed& bed, Vec3<Real> x, Real g, Real r, Real tol, Real depth,
                                                  const Vec3<Real>& n1, const Vec3<Real>& n2, SdfHit<Real>& h,
                                                  Vec3<Real>& xp, Real& gp) {
  Real slope = Real(1);
  for (int pass = 0; pass < 2; ++pass) {
    if (-g > depth) return Rejoin::too_deep;
    const SdfHit<Real> hk = bed.query(x);
    if (dot(hk.n, n1) < Real(0.99) && dot(hk.n, n2) < Real(0.99)) {
      h = hk;
      return Rejoin::other_wall;
    }
    if (pass == 0) h = hk;
    const Real move = (Real(0.5) * tol - g) / slope;
    x = x + hk.n * move;
    const Real g_new = bed.phi(x) - r;
    if (pass == 0) slope = kmath::min(Real(1), kmath::max(Real(0.25), (g_new - g) / move));
    g = g_new;
    if (g >= Real(0)) {
      xp = x;
      gp = g;
      return Rejoin::on_wall;
    }
  }
  return Rejoin::too_deep;
}

// What following a curved wall adds to the normal forcing of a particle moving along it at v:
// |v_t|^2 (dn/ds . e), e = v_t/|v_t|, the turn of the wall normal along the slide. On a concave
// wall of radius R it is -|v_t|^2/R (the wall must push the particle round: it is pressed on,
// and rubs, by v_t^2/R more); on a convex one +|v_t|^2/R. Estimated from the normal a distance
// L = bed.curvature_probe(r) ahead (r on an exact SDF; max(r, 4 cells) on a baked one, whose
// normal is noisy over less); 0 where the normal turns by more than ~25 degrees over L (an edge,
// another face). The normal is read r/2 nearer the wall (at L = r the estimate is 1/(R -+ r/2)
// for 1/R): in a corner the point ahead can be nearer the other wall, whose normal zeroed the
// estimate (fast slides in the gap under the tube then bounced: docs/physics.md 4.7).
template <class Bed, class Real>
KOKKOS_INLINE_FUNCTION Real curvature_forcing(const Bed& bed, const Vec3<Real>& x, const Vec3<Real>& n,
                                              const Vec3<Real>& v, Real r) {
  const Vec3<Real> vt = v - n * dot(v, n);
  const Real s2 = dot(vt, vt);
  if (!(s2 > Real(0))) return Real(0);
  const Vec3<Real> e = vt * (Real(1) / kmath::sqrt(s2));
  const Real h = bed.curvature_probe(r);
  const Vec3<Real> n2 = bed.query(x + e * h - n * (Real(0.5) * r)).n;
  if (dot(n2, n) < Real(0.9)) return Real(0);
  return s2 * dot(n2 - n, e) / h;
}

// The velocity after the slide rule has lifted the particle by `lift` along the wall normal n:
// turned into the wall's plane (the turn a curved wall's normal force makes), and with the work
// of the normal forcing fn (per unit mass, < 0 into the wall) over the lift taken off its kinetic
// energy. The tangent path took no such work, so without it the lift would gain fn * lift per
// advance: a slide pressed on with N would speed up as if with a friction coefficient of
// -adv/(2R) (the review measured +1.1 % energy over three swings of a pendulum).
template <class Real>
KOKKOS_INLINE_FUNCTION Vec3<Real> turned_along_wall(const Vec3<Real>& v, const Vec3<Real>& n, Real fn, Real lift) {
  const Real vn = dot(v, n);
  const Vec3<Real> w = vn < Real(0) ? v - n * vn : v;
  const Real st = norm(w);
  const Real speed = kmath::sqrt(kmath::max(dot(v, v) + Real(2) * fn * lift, Real(0)));
  return st > Real(0) ? w * (speed / st) : w;
}

// The normal speed below which a contact pressed on by the normal forcing fn (< 0 into the wall,
// per unit mass) is sustained: rest_speed up to 1 g, and above it the speed of the same hop
// height, rest_speed^2 / (2 g0) (5 um at the default 0.01 m/s). A fast slide on a curved wall is
// pressed on by v_t^2/R (1200 g at 30 m/s on the vessel): with the speed alone as the threshold,
// its chord bounces decayed as e_n^k, each shorter than the last, until the impact budget ran out.
template <class Real>
KOKKOS_INLINE_FUNCTION Real rest_threshold(Real rest_speed, Real fn) {
  const Real g0 = Real(9.80665);
  return -fn > g0 ? rest_speed * kmath::sqrt(-fn / g0) : rest_speed;
}

// The gas velocity at x, and with WithCurl its vorticity into curl. A function of its own: nvcc
// refuses a device lambda's first use of a captured variable (gas) inside an if constexpr.
template <bool WithCurl, class Gas, class Real>
KOKKOS_INLINE_FUNCTION Vec3<Real> gas_sample(const Gas& gas, const Vec3<Real>& x, Vec3<Real>& curl) {
  if constexpr (WithCurl) return gas.velocity_and_vorticity(x, curl);
  else return (void)curl, gas.velocity(x);
}

template <bool Rotation, class Exec, class Real, class Mem, class Drag, class Integrator, class Bed, class Gas,
          class Walls, class Recorder, class Tracker>
PushTally push(const Exec& exec, const ParticleStore<Real, Mem>& p, const Bed& bed, const Gas& gas,
               const Drag& drag, const Walls& walls, const Recorder& rec, const Tracker& trk, const PushParams<Real>& prm) {
  static_assert(Kokkos::SpaceAccessibility<Exec, Mem>::accessible, "particles must live where they are pushed");
  using Segment = typename Integrator::template segment<Real>;
  const auto x = p.x, y = p.y, z = p.z, vx = p.vx, vy = p.vy, vz = p.vz, dia = p.d;
  const auto wx = p.wx, wy = p.wy, wz = p.wz;
  const auto id = p.id, impacts = p.impacts;              // uint32 (one type per auto declaration)
  const auto status = p.status, last_wall = p.last_wall;  // uint8
  const auto clearance = p.clearance;
  const PushParams<Real> P = prm;
  const Real mu18 = Real(18) * prm.fluid.viscosity;   // 1/tau_p = 18 mu / (rho_p d^2)

  PushTally result;
  auto kernel = KOKKOS_LAMBDA(const std::size_t i, PushTally& t) {
    if (status(i) != status_active) return;
    // The walls of this particle's sweep member (kernels/member_walls.hpp); a run's own walls else.
    const auto& W = walls.at(i);
    const Real d = dia(i), r = Real(0.5) * d;
    Vec3<Real> xs{x(i), y(i), z(i)};
    Vec3<Real> v{vx(i), vy(i), vz(i)};
    // With lift, the gas's vorticity from the same gather (lift_forces.hpp).
    Vec3<Real> curl_u{Real(0), Real(0), Real(0)};
    Vec3<Real> u = gas_sample<lift_of<Drag>::on>(gas, xs, curl_u);
    const Real inv_tau_p = mu18 / (P.particle_density * d * d);
    Real lambda = drag.rate(norm(u - v), d, inv_tau_p, P.fluid);
    if constexpr (Integrator::midpoint) {
      // exponential midpoint: gas and drag rate where the first-order segment is at dt/2
      const Segment half(xs, v, u, P.accel, lambda);
      const Vec3<Real> xm = half.position(Real(0.5) * P.dt);
      u = gas.velocity(xm);
      lambda = drag.rate(norm(u - half.velocity(Real(0.5) * P.dt)), d, inv_tau_p, P.fluid);
    }
    // Spin relaxes by the Stokes torque T = pi mu d^3 (Omega_f - omega) (docs/physics.md 3.5, low Re_r),
    // i.e. at the rate (10/3)/tau_p, towards Omega_f = 0: without Magnus lift the gas vorticity is
    // not sampled. With it (lift_forces.hpp), towards curl(u)/2 with the rotational drag torque of
    // Dennis et al. at the step's start, frozen over the step like the drag rate.
    // spin.w0 is omega at the start of the current segment; spin.at(t, v) is omega along it.
    SpinPath<Real> spin;
    if (Rotation) {
      spin.w0 = {wx(i), wy(i), wz(i)};
      spin.kappa = Drag::has_fluid ? Real(10.0 / 3.0) * inv_tau_p : Real(0);
      spin.inv_r = Real(1) / r;
    }
    if constexpr (lift_of<Drag>::spins) {
      spin.wf = curl_u * Real(0.5);
      spin.kappa = drag.lift.spin_rate(norm(spin.wf - spin.w0), d, P.particle_density, P.fluid);
    }
    // Body acceleration of the step: gravity with buoyancy, and the lift when the drag law
    // carries one (lift_forces.hpp), from the slip, the gas vorticity and the spin at the step's start.
    Vec3<Real> accel = P.accel;
    if constexpr (lift_of<Drag>::on)
      accel += drag.lift.acceleration(u - v, curl_u, spin.w0, d, P.particle_density, P.fluid);

    Segment seg(xs, v, u, accel, lambda);
    Real remaining = P.dt;   // length of the current segment
    Real ts = 0;             // time reached on it
    Vec3<Real> xend, vend;
    seg.end_state(remaining, xend, vend);
    Real vmax = seg.max_speed_to(vend);
    // Free flight: phi changes by at most L |dx| (L = Bed::lipschitz, 1 for an exact SDF), so a
    // particle whose clearance bound exceeds L vmax dt meets no wall; its new bound is the old
    // one less that.
    const Real bound = Real(clearance(i)), reach = vmax * remaining * Real(Bed::lipschitz);
    Real t_end = remaining, g_end;   // g_end: lower bound of phi - r at the end position
    if (bound > reach) {
      xs = xend;
      g_end = bound - reach;
    } else {
      Real g = bed.phi(xs) - r;
      if (!(g >= Real(0))) {   // never expected (injection and every step keep phi >= r): refuse, don't guess
        status(i) = status_error;
        t.v[tally::errors] += 1;
        return;
      }
      const Real tol = P.contact_tol * r;
      const Real min_adv = P.min_advance * r;
      // The wall the particle is held against (sustained contact), if any: a second wall met while
      // held makes a crease; the same wall met again (sliding on a curved wall) is no new impact.
      bool held = false, creased = false;
      int n_rest = 0;   // resting or sliding contacts of this particle-step
      Vec3<Real> n_held{Real(0), Real(0), Real(1)}, n_crease{Real(0), Real(0), Real(1)};
      if (g <= tol) {
        // Already in contact (left there by the previous step): a particle resting or sliding on
        // the wall continues on it without re-detecting the contact by bisection.
        const SdfHit<Real> hit = bed.query(xs);
        const Real vn = dot(v, hit.n);
        const Real curv = curvature_forcing(bed, xs, hit.n, v, r);
        const Real fn = seg.normal_forcing(hit.n) + curv;
        if (fn < Real(0) && kmath::abs(vn) <= rest_threshold(P.rest_speed, fn)) {
          seg = contact_segment<Rotation, Segment>(xs, v, hit.n, u, accel, lambda, W.contact_friction(hit.face),
                                                   curv, remaining, spin);
          ++n_rest;
          vmax = seg.max_speed(remaining);
          held = true;
          n_held = hit.n;
        }
      }
      int n_impacts = 0, n_trace = 0;
      bool truncated = false;
      while (ts < remaining) {
        if (++n_trace > P.max_trace) { truncated = true; break; }
        const Real adv = vmax > Real(0) ? kmath::max(g * Real(1.0f / Bed::lipschitz), min_adv) / vmax : remaining;
        const Real t1 = kmath::min(ts + adv, remaining);
        const Vec3<Real> x1 = seg.position(t1);
        const Real g1 = bed.phi(x1) - r;
        if (g1 >= Real(0)) { ts = t1; xs = x1; g = g1; continue; }
        SdfHit<Real> on{};
        Vec3<Real> xp{};
        Real gp = 0;
        // Held, and still moving along the plane the segment is held to (inward speed below the
        // rest speed against that plane's normal): still sliding on the same wall. Not the new
        // normal: against it a slide at v on a wall of radius R dips at v^2 adv/(v_max R) from the
        // curvature alone (7.5 m/s on the vessel would exceed the rest speed, stalling the slide).
        const Vec3<Real> v_dip = seg.velocity(t1);
        const Rejoin rejoin =
            held && -dot(v_dip, n_held) <= P.rest_speed && (!creased || -dot(v_dip, n_crease) <= P.rest_speed)
                ? back_onto_held_wall(bed, x1, g1, r, tol, Real(0.1) * min_adv, n_held, creased ? n_crease : n_held, on, xp, gp)
                : Rejoin::too_deep;
        if (rejoin == Rejoin::on_wall) {
          const Real fn_dip = dot(lambda * (u - v_dip) + accel, on.n);
          const Vec3<Real> v1 = turned_along_wall(v_dip, on.n, fn_dip, dot(xp - x1, on.n));
          if (Rotation) spin.w0 = spin.at(t1, v1);
          remaining -= t1;
          ts = Real(0);
          xs = xp;
          g = gp;
          seg = contact_segment<Rotation, Segment>(xs, v1, on.n, u, accel, lambda, W.contact_friction(on.face),
                                                   curvature_forcing(bed, xs, on.n, v1, r), remaining, spin);
          if (creased) {
            const Vec3<Real> other = dot(on.n, n_held) < dot(on.n, n_crease) ? n_held : n_crease;
            seg.crease(other, on.n);
            n_crease = other;
          }
          n_held = on.n;
          vmax = seg.max_speed(remaining);
          continue;
        }
        // Contact inside (ts, t1): bisect, keeping the side with clearance.
        Real ta = ts, tb = t1;
        for (int k = 0; k < 64 && (tb - ta) * vmax > tol; ++k) {
          const Real tm = Real(0.5) * (ta + tb);
          const Vec3<Real> xm = seg.position(tm);
          const Real gm = bed.phi(xm) - r;
          if (gm >= Real(0)) { ta = tm; xs = xm; g = gm; } else { tb = tm; }
        }
        // The wall being entered is the one nearest the point just past the contact: at a corner
        // the nearest wall at the safe point may be the other one (the one the particle rests on).
        SdfHit<Real> hit = bed.query(seg.position(tb));
        if (held && dot(hit.n, n_held) >= Real(0.99)) {
          // Held in a corner, the held wall can still be the nearest at the contact (both within
          // the tolerance): the wall entered is the one the path went into, at x1. Taking the
          // held one restarted the same slide at the same point until the trace budget ran out.
          const SdfHit<Real> deep = bed.query(x1);
          if (dot(deep.n, n_held) < Real(0.99)) hit = deep;
          else if (rejoin == Rejoin::other_wall) hit = on;   // off the held wall, still in the other
        }
        const Vec3<Real> va = seg.velocity(ta);
        const Real vn = dot(va, hit.n);
        if (Rotation) spin.w0 = spin.at(ta, va);
        spin.mode = spin_free;
        remaining -= ta;
        ts = Real(0);
        // A contact slower than the rest threshold against a normal forcing into the wall (the
        // wall's curvature included) is resting or sliding, not an impact (no Zeno bouncing): the
        // same physical speed in float and double.
        const Real curv_in = curvature_forcing(bed, xs, hit.n, va, r);
        const Real fn = dot(lambda * (u - va) + accel, hit.n) + curv_in;   // same ODE for every integrator
        const bool resting_in = vn >= Real(0) || (fn < Real(0) && -vn <= rest_threshold(P.rest_speed, fn));
        Vec3<Real> vnew = va;
        if (!resting_in) {
          const CounterRng rng(P.seed, id(i), P.step, /*stream: walls*/ 2);
          const ImpactOutcome<Real> out = W.impact(va, spin.w0, hit.n, hit.face, r, rng, std::uint64_t(64 * n_impacts));
          vnew = out.v;
          if (Rotation) spin.w0 = out.omega;
          rec.record(i, hit.face, bed.zone(xs), -vn, out.theta, out.e_n, out.e_t);
          t.v[tally::impacts] += 1;
          impacts(i) += 1;
          last_wall(i) = std::uint8_t(hit.face);
        }
        seg = Segment(xs, vnew, u, accel, lambda);
        const Real vn_out = dot(vnew, hit.n);
        // resting: no rebound, vnew is va, and so is its curvature term
        const Real curv_out = resting_in ? curv_in : curvature_forcing(bed, xs, hit.n, vnew, r);
        const Real fn_out = seg.normal_forcing(hit.n) + curv_out;
        const bool again = resting_in && held;   // still held: a re-contact, bounded by max_trace alone
        if (resting_in || (fn_out < Real(0) && vn_out <= rest_threshold(P.rest_speed, fn_out))) {
          seg = contact_segment<Rotation, Segment>(xs, vnew, hit.n, u, accel, lambda, W.contact_friction(hit.face),
                                                   curv_out, remaining, spin);
          creased = again && dot(hit.n, n_held) < Real(0.99);
          if (creased) {
            seg.crease(n_held, hit.n);
            n_crease = n_held;
          }
          ++n_rest;
          held = true;
          n_held = hit.n;
        } else {
          held = creased = false;
        }
        vmax = seg.max_speed(remaining);
        if (!again && ++n_impacts > P.max_impacts) { truncated = true; break; }
      }
      t_end = truncated ? ts : remaining;
      vend = seg.velocity(t_end);
      g_end = g;   // evaluated at xs
      if (truncated) t.v[tally::truncated] += 1;
      t.v[tally::resting] += n_rest;
      rec.contacts(i, n_rest, truncated);   // a sweep member's share of the two tallies
    }
    // The watchdog (docs/physics.md 4.8): a non-finite or unphysically fast particle (an unstable
    // explicit update) is frozen at its last finite state and counted; it never feeds NaN to stats.
    if (!(dot(vend, vend) <= P.max_speed * P.max_speed) ||
        !(kmath::isfinite(xs.x) && kmath::isfinite(xs.y) && kmath::isfinite(xs.z))) {
      status(i) = status_error;
      t.v[tally::errors] += 1;
      return;
    }
    x(i) = xs.x; y(i) = xs.y; z(i) = xs.z;
    vx(i) = vend.x; vy(i) = vend.y; vz(i) = vend.z;
    clearance(i) = g_end > Real(0) ? float(g_end) * (1.0f - 1e-6f) : 0.0f;   // rounded down: still a bound
    trk(i, xs);   // statistics hook on the end-of-step position (run_statistics.hpp; a no-op by default)
    if (Rotation) {
      const Vec3<Real> w = spin.at(t_end, vend);
      wx(i) = w.x; wy(i) = w.y; wz(i) = w.z;
    }
  };
  Kokkos::parallel_reduce("spoutflow::push", Kokkos::RangePolicy<Exec>(exec, 0, p.size()), kernel,
                          IntArraySum<tally::size, Kokkos::HostSpace>(result));
  return result;
}

}  // namespace push_detail

// A push hook that does nothing (the default of push_particles).
struct NoPushHook {
  template <class Real>
  KOKKOS_INLINE_FUNCTION void operator()(std::size_t, const Vec3<Real>&) const {}
};

// One time step for all particles. Spin is tracked only when the particles carry it (a wall
// model with friction is in the scene) and the wall type can change it, or the Magnus lift
// needs it (then always); otherwise the kernel
// is instantiated without a single spin operation. Bed: SpoutBed (analytic SDF) or BakedBed.
// `hook(i, x)` is called inside the kernel for every particle still active after the step, with
// its new position (the circulation tracker of run_statistics.hpp, so that it needs no second
// pass over the particles).
template <class Exec, class Real, class Mem, class Drag, class Integrator, class Bed, class Gas, class Walls,
          class Recorder = NoImpactRecorder, class Hook = NoPushHook>
PushTally push_particles(const Exec& exec, const ParticleStore<Real, Mem>& p, const Bed& bed,
                         const Gas& gas, const Drag& drag, const Integrator& /*integrator*/, const Walls& walls,
                         const PushParams<Real>& prm, const Recorder& rec = Recorder(), const Hook& hook = Hook()) {
  if constexpr (lift_of<Drag>::spins) {
    // Magnus lift: the spin is carried whatever the walls (fixed walls leave it unchanged).
    if (!p.has_rotation()) throw std::invalid_argument("push_particles: Magnus lift needs particles that carry spin");
    return push_detail::push<true, Exec, Real, Mem, Drag, Integrator>(exec, p, bed, gas, drag, walls, rec, hook, prm);
  } else if constexpr (Walls::can_spin) {
    if (p.has_rotation())
      return push_detail::push<true, Exec, Real, Mem, Drag, Integrator>(exec, p, bed, gas, drag, walls, rec, hook, prm);
  }
  return push_detail::push<false, Exec, Real, Mem, Drag, Integrator>(exec, p, bed, gas, drag, walls, rec, hook, prm);
}

}  // namespace spoutflow
