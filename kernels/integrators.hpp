// integrators.hpp: particle integrators as trajectory segments. With the gas velocity u, the
// drag rate lambda and the body acceleration a frozen over a step, a segment gives x(t) and v(t)
// for 0 <= t <= its length, so wall impacts can be found on the path itself and the
// particle restarted from the contact point (docs/physics.md 4.1-4.6).
#pragma once
#include "vec3.hpp"

namespace spoutflow {

// phi1(z) = (1 - e^-z)/z and phi2(z) = (z - 1 + e^-z)/z^2, evaluated without cancellation:
// Taylor series below z = 0.05, closed form above (both about 1e-14 relative at the switch).
template <class Real>
KOKKOS_INLINE_FUNCTION void phi12(Real z, Real& p1, Real& p2) {
  if (z < Real(0.05)) {
    // sum_k (-z)^k/(k+1)!  and  sum_k (-z)^k/(k+2)!
    p1 = Real(1) - z * (Real(1) / 2 - z * (Real(1) / 6 - z * (Real(1) / 24 - z * (Real(1) / 120 - z * (Real(1) / 720 - z * Real(1) / 5040)))));
    p2 = Real(1) / 2 - z * (Real(1) / 6 - z * (Real(1) / 24 - z * (Real(1) / 120 - z * (Real(1) / 720 - z * (Real(1) / 5040 - z * Real(1) / 40320)))));
  } else {
    const Real em1 = kmath::expm1(-z);   // e^-z - 1
    p1 = -em1 / z;
    p2 = (z + em1) / (z * z);
  }
}

// Both segments are v(t) = v0 + F c(t) with c >= 0 (F the forcing: D or A), so a wall acts on
// them alike. Resting or sliding contact: the wall takes the normal part of the velocity and of a
// forcing into it.
template <class Real>
KOKKOS_INLINE_FUNCTION void constrain_to_plane(const Vec3<Real>& n, Vec3<Real>& v0, Vec3<Real>& F) {
  v0 -= n * dot(v0, n);
  const Real fn = dot(F, n);
  if (fn < Real(0)) F -= n * fn;
}
// Held by two walls at once (a corner): only motion along their crease n1 x n2 is left.
template <class Real>
KOKKOS_INLINE_FUNCTION void constrain_to_crease(const Vec3<Real>& n1, const Vec3<Real>& n2, Vec3<Real>& v0, Vec3<Real>& F) {
  Vec3<Real> e = cross(n1, n2);
  const Real l = norm(e);
  if (!(l > Real(0))) return;
  e = e * (Real(1) / l);
  v0 = e * dot(v0, e);
  F = e * dot(F, e);
}

// Exponential (analytic relaxation) integrator, exact for frozen u, lambda, a and any step:
//   v(t) = v0 + D t phi1(lambda t),  x(t) = x0 + v0 t + D t^2 phi2(lambda t),  D = lambda (u - v0) + a.
// lambda = 0 gives the exact ballistic parabola. Unconditionally stable: v(t) moves on the
// segment from v0 toward the terminal velocity u + a/lambda and never overshoots.
template <class Real>
struct ExponentialSegment {
  static constexpr const char* name = "exponential";
  Vec3<Real> x0, v0, D;
  Real lambda;

  KOKKOS_INLINE_FUNCTION ExponentialSegment(const Vec3<Real>& x, const Vec3<Real>& v, const Vec3<Real>& u,
                                            const Vec3<Real>& a, Real lam)
      : x0(x), v0(v), D(lam * (u - v) + a), lambda(lam) {}
  KOKKOS_INLINE_FUNCTION Vec3<Real> position(Real t) const {
    Real p1, p2;
    phi12(lambda * t, p1, p2);
    return x0 + v0 * t + D * (t * t * p2);
  }
  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(Real t) const {
    Real p1, p2;
    phi12(lambda * t, p1, p2);
    return v0 + D * (t * p1);
  }
  // Position and velocity at t = T from one evaluation of phi1, phi2.
  KOKKOS_INLINE_FUNCTION void end_state(Real T, Vec3<Real>& x, Vec3<Real>& v) const {
    Real p1, p2;
    phi12(lambda * T, p1, p2);
    x = x0 + v0 * T + D * (T * T * p2);
    v = v0 + D * (T * p1);
  }
  // Largest speed on [0, T]: v(t) = v0 + c(t) D with c increasing, so |v| peaks at an end.
  KOKKOS_INLINE_FUNCTION Real max_speed(Real T) const { return max_speed_to(velocity(T)); }
  KOKKOS_INLINE_FUNCTION Real max_speed_to(const Vec3<Real>& v_end) const { return kmath::max(norm(v0), norm(v_end)); }
  KOKKOS_INLINE_FUNCTION Real normal_forcing(const Vec3<Real>& n) const { return dot(D, n); }
  KOKKOS_INLINE_FUNCTION void constrain(const Vec3<Real>& n) { constrain_to_plane(n, v0, D); }
  KOKKOS_INLINE_FUNCTION void crease(const Vec3<Real>& n1, const Vec3<Real>& n2) { constrain_to_crease(n1, n2, v0, D); }
};

// Explicit Euler, the cheap baseline: x(t) = x0 + v0 t, v(t) = v0 + A t, A = lambda (u - v0) + a.
// Unstable for lambda dt > 2 (docs/physics.md 4.4); kept to measure what the exponential update buys.
template <class Real>
struct EulerSegment {
  static constexpr const char* name = "euler";
  Vec3<Real> x0, v0, A;

  KOKKOS_INLINE_FUNCTION EulerSegment(const Vec3<Real>& x, const Vec3<Real>& v, const Vec3<Real>& u,
                                      const Vec3<Real>& a, Real lam)
      : x0(x), v0(v), A(lam * (u - v) + a) {}
  KOKKOS_INLINE_FUNCTION Vec3<Real> position(Real t) const { return x0 + v0 * t; }
  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(Real t) const { return v0 + A * t; }
  KOKKOS_INLINE_FUNCTION void end_state(Real T, Vec3<Real>& x, Vec3<Real>& v) const {
    x = position(T);
    v = velocity(T);
  }
  KOKKOS_INLINE_FUNCTION Real max_speed(Real) const { return norm(v0); }   // the path moves at v0
  KOKKOS_INLINE_FUNCTION Real max_speed_to(const Vec3<Real>&) const { return norm(v0); }
  KOKKOS_INLINE_FUNCTION Real normal_forcing(const Vec3<Real>& n) const { return dot(A, n); }
  KOKKOS_INLINE_FUNCTION void constrain(const Vec3<Real>& n) { constrain_to_plane(n, v0, A); }
  KOKKOS_INLINE_FUNCTION void crease(const Vec3<Real>& n1, const Vec3<Real>& n2) { constrain_to_crease(n1, n2, v0, A); }
};

// An integrator is a segment type and whether the gas is sampled at the start of the step
// (first order in the gas-velocity variation along the path) or at the midpoint predicted by a
// first segment (second order: the exponential midpoint rule, one more gas sample and drag
// evaluation per particle-step). Wall impacts restart segments with the step's u and lambda.
struct IntegratorExponential {
  template <class Real> using segment = ExponentialSegment<Real>;
  static constexpr const char* name = "exponential";
  static constexpr bool midpoint = false;
};
struct IntegratorEuler {
  template <class Real> using segment = EulerSegment<Real>;
  static constexpr const char* name = "euler";
  static constexpr bool midpoint = false;
};
struct IntegratorExponentialMidpoint {
  template <class Real> using segment = ExponentialSegment<Real>;
  static constexpr const char* name = "exponential-midpoint";
  static constexpr bool midpoint = true;
};

// ---------------------------------------------------------------------------------------------
// Sustained (resting or sliding) wall contact: the constrained state the push enters when a
// contact's normal speed is below the rest speed. The wall takes the normal velocity and the
// normal forcing; its normal force per unit mass is N = -(lambda (u - v_t) + a).n - curv > 0 (gravity,
// drag and the turn a curved wall imposes pushing into the wall), and with a Coulomb coefficient mu the tangential force is:
//  - point mass (no spin carried): kinetic -mu N v_t/|v_t| while sliding; when the slide would
//    end (reverse) within the step, it stops at the step's start (it then had |v_t| below the
//    step's tangential deceleration times T, so this loses O(T) once per stop; when drag rather
//    than friction reverses it the lost velocity is not bounded by mu N T) and is held while the
//    tangential driving force |F| = |lambda u_t + a_t| is at most mu N, else it slides from rest
//    along F;
//  - solid sphere carrying spin (I = (2/5) m R^2): kinetic -mu N s/|s| against the contact-point
//    slip s = v_t - R omega x n, which it removes at (7/2) mu N (plus the other forcing), with
//    the torque -(5/(2R)) n x f on omega; when the slip would end within the step the sticking
//    impulse J = -(2/7) s (the one of the hard-sphere model, docs/physics.md 2.4, with beta0 = 0) ends it
//    now: it keeps the angular momentum about the contact point, so a sphere launched sliding at
//    v0 without spin rolls on at exactly (5/7) v0. Rolling needs the friction
//    f = -(2/7)(G_t + kappa v_t) (G: tangential forcing, kappa: the spin relaxation rate of the
//    gas torque), held while |f| <= mu N: then dv_t/dt = (5/7)(lambda (u_t - v_t) + a_t) -
//    (2/7) kappa v_t, an exponential segment with rate (5 lambda + 2 kappa)/7, and
//    omega = (omega.n) n e^-kappa t + n x v_t / R. Beyond the limit the sphere slides along G.
//    With Magnus lift the gas torque relaxes omega to wf = curl(u)/2 instead of 0: f becomes
//    -(2/7)(G_t + kappa (v_t - R wf x n)), dv_t/dt gains +(2/7) kappa R wf x n, and omega.n relaxes
//    to wf.n.
// The friction direction is frozen over a segment (like u and lambda), which makes each case an
// ordinary segment with a constant added acceleration: no sign flips, stable for any dt. Rolling
// resistance and the friction torque about n (pivoting) are not modelled: a sphere is never held
// still on a flat wall by a tangential force, it rolls. Held by a second wall in the same step
// (a corner), the push keeps only the motion along the crease (Segment::crease).
enum : int { spin_free = 0, spin_sliding = 1, spin_rolling = 2 };

// How the angular velocity moves along the current segment (the push evaluates it at the
// segment's end or at an impact on it).
template <class Real>
struct SpinPath {
  Vec3<Real> w0{}, c{}, n{};   // omega at the segment start; c: constant friction torque / I; n: wall normal
  Vec3<Real> wf{};             // the spin the gas torque relaxes to: half its vorticity (Magnus lift only)
  Real kappa = 0, inv_r = 0;   // spin relaxation rate (1/s); 1/R
  int mode = spin_free;
  // v: the particle velocity at t (rolling ties omega to it). d omega/dt = kappa (wf - omega) + c.
  KOKKOS_INLINE_FUNCTION Vec3<Real> at(Real t, const Vec3<Real>& v) const {
    const Real decay = kmath::exp(-kappa * t);
    if (mode == spin_rolling) return n * (dot(w0 - wf, n) * decay + dot(wf, n)) + cross(n, v) * inv_r;
    Vec3<Real> w = wf + (w0 - wf) * decay;
    if (mode == spin_sliding) {
      Real p1, p2;
      phi12(kappa * t, p1, p2);
      w += c * (t * p1);   // d omega/dt = kappa (wf - omega) + c
    }
    return w;
  }
};

template <class Segment, class Real>
KOKKOS_INLINE_FUNCTION Segment constrained_segment(const Vec3<Real>& x, const Vec3<Real>& v, const Vec3<Real>& u,
                                                   const Vec3<Real>& a, Real lambda, const Vec3<Real>& n) {
  Segment s(x, v, u, a, lambda);
  s.constrain(n);
  return s;
}

// The segment of a particle in sustained contact with a wall of unit normal n and Coulomb
// coefficient mu (0: frictionless), over at most T seconds, from x with velocity v; u, a, lambda
// as for free flight; curv is what the wall's curvature adds to the normal forcing along the
// slide (-v_t^2/R on a concave wall: the normal force, and so the friction, grows by v_t^2/R).
// With Rotation, spin.w0, spin.kappa, spin.wf and spin.inv_r hold the spin at x, its
// relaxation rate and target, and 1/R on entry; spin is left describing omega along the returned segment.
template <bool Rotation, class Segment, class Real>
KOKKOS_INLINE_FUNCTION Segment contact_segment(const Vec3<Real>& x, const Vec3<Real>& v, const Vec3<Real>& n,
                                               const Vec3<Real>& u, const Vec3<Real>& a, Real lambda, Real mu,
                                               Real curv, Real T, SpinPath<Real>& spin) {
  const Vec3<Real> zero{Real(0), Real(0), Real(0)};
  Vec3<Real> vt = v - n * dot(v, n);
  const Real muN = mu * kmath::max(-(dot(lambda * (u - vt) + a, n) + curv), Real(0));
  spin.mode = spin_free;
  if (!(muN > Real(0))) return constrained_segment<Segment>(x, vt, u, a, lambda, n);
  if (!Rotation) {
    const Real s = norm(vt);
    if (s > Real(0)) {
      const Segment seg = constrained_segment<Segment>(x, vt, u, a + vt * (-muN / s), lambda, n);
      if (dot(seg.velocity(T), vt) > Real(0)) return seg;   // still sliding forward at the end
    }
    Vec3<Real> F = lambda * u + a;   // tangential driving force at rest, per unit mass
    F -= n * dot(F, n);
    const Real Fm = norm(F);
    if (Fm <= muN) return Segment(x, zero, zero, zero, Real(0));   // static friction holds it
    return constrained_segment<Segment>(x, zero, u, a + F * (-muN / Fm), lambda, n);
  }
  const Real r = Real(1) / spin.inv_r, kappa = spin.kappa;
  Vec3<Real> w = spin.w0;
  const Vec3<Real> slip = vt - cross(w, n) * r;
  const Real s = norm(slip);
  if (s > Real(0)) {
    const Vec3<Real> f = slip * (-muN / s);
    const Segment seg = constrained_segment<Segment>(x, vt, u, a + f, lambda, n);
    Real p1, p2;
    phi12(kappa * T, p1, p2);
    // slip at T: v_t(T) - R omega(T) x n,
    // omega(T) x n = (wf x n) + ((omega - wf) x n) e^-kappa T - (5/(2R)) f T phi1
    const Vec3<Real> slip_T = seg.velocity(T) - cross(spin.wf, n) * r - cross(w - spin.wf, n) * (r * kmath::exp(-kappa * T)) +
                              f * (Real(2.5) * T * p1);
    if (dot(slip_T, slip) > Real(0)) {   // still slipping the same way at the end
      spin.mode = spin_sliding;
      spin.c = cross(n, f) * (Real(-2.5) * spin.inv_r);
      return seg;
    }
    const Vec3<Real> J = slip * Real(-2.0 / 7.0);   // the slip ends within the step: end it now
    vt += J;
    w -= cross(n, J) * (Real(2.5) * spin.inv_r);
    spin.w0 = w;
  }
  // Rolling (v_t = R omega x n) needs the friction f = -(2/7) H; the gas torque kappa (wf - omega)
  // adds kappa (v_t - R wf x n) to H.
  const Vec3<Real> wf_t = cross(spin.wf, n) * (r * kappa);
  Vec3<Real> H = lambda * (u - vt) + a;
  H = H - n * dot(H, n) + vt * kappa - wf_t;
  const Real Hm = norm(H);
  if (Real(2.0 / 7.0) * Hm <= muN) {   // friction can keep it rolling
    spin.mode = spin_rolling;
    spin.n = n;
    return constrained_segment<Segment>(x, vt, u, a * Real(5.0 / 7.0) - u * (Real(2.0 / 7.0) * kappa) + wf_t * Real(2.0 / 7.0),
                                        (Real(5) * lambda + Real(2) * kappa) / Real(7), n);
  }
  const Vec3<Real> f = H * (-muN / Hm);   // slip starts along H
  spin.mode = spin_sliding;
  spin.c = cross(n, f) * (Real(-2.5) * spin.inv_r);
  return constrained_segment<Segment>(x, vt, u, a + f, lambda, n);
}

}  // namespace spoutflow
