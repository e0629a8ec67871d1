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
  // Resting or sliding contact: the wall takes the normal part of the forcing and velocity.
  KOKKOS_INLINE_FUNCTION void constrain(const Vec3<Real>& n) {
    v0 -= n * dot(v0, n);
    const Real dn = dot(D, n);
    if (dn < Real(0)) D -= n * dn;
  }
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
  KOKKOS_INLINE_FUNCTION void constrain(const Vec3<Real>& n) {
    v0 -= n * dot(v0, n);
    const Real an = dot(A, n);
    if (an < Real(0)) A -= n * an;
  }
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

}  // namespace spoutflow
