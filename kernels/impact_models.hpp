// impact_models.hpp: owns the per-impact rebound physics, resolve_impact() (device code, float or
// double), and the two host set-up helpers (Thornton-Ning yield velocity, Sommerfeld-Huber tilt).
// Particle-wall impact models that compute e_n and e_t from each impact
// (docs/physics.md 2): fixed coefficients, angle polynomials (Grant-Tabakoff 1975, Forder et al.
// 1998, user-given), speed-dependent e_n (Thornton-Ning 1998, power law), the hard-sphere
// impulse model with Coulomb friction and rotation (Walton's beta0), and Sommerfeld-Huber wall
// roughness (random virtual-wall tilt with the shadow effect). One WallModel per wall id;
// composition: roughness tilts the normal, then a normal law gives e_n and a tangential law
// gives the tangential rebound (which may use e_n and the particle's spin).
//
// Conventions (docs/physics.md 1.2, 2): theta is the impact angle measured FROM THE WALL PLANE (pi/2 is a
// normal impact), n is the unit normal into the gas, v_n = v.n < 0 on approach,
// v_t = v - v_n n, e_n = -v'_n/v_n, e_t = |v'_t|/|v_t|.
// Device code below uses only spoutflow::kmath (no std:: math, no exceptions, no virtuals, no
// allocation) so it compiles for CUDA; the host helpers at the end use std:: math and throw.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "counter_rng.hpp"
#include "vec3.hpp"

namespace spoutflow {

enum class NormalLaw : int { fixed = 0, grant_tabakoff, forder, polynomial, thornton_ning, power_law };
enum class TangentialLaw : int { fixed = 0, grant_tabakoff, forder, polynomial, friction };
constexpr int max_poly = 6;   // polynomial coefficients c0..c5

template <class Real>
struct WallModel {
  NormalLaw normal = NormalLaw::fixed;
  TangentialLaw tangential = TangentialLaw::fixed;
  Real e_n = Real(0.9), e_t = Real(1);        // fixed laws
  Real cn[max_poly] = {}, ct[max_poly] = {};  // polynomial laws: e(theta) = sum c_k theta^k, theta in rad from the wall
  Real yield_velocity = Real(0);              // thornton_ning: v_y in m/s
  Real power_a = Real(1), power_b = Real(0);  // power_law: e = min(1, a * (v_n / 1 m/s)^-b)
  Real friction = Real(0), beta0 = Real(0);   // friction: Coulomb mu_w and Walton's tangential restitution
  Real roughness_sigma = Real(0);             // std dev of the virtual wall tilt, rad; 0: smooth wall
};

template <class Real>
KOKKOS_INLINE_FUNCTION bool needs_rotation(const WallModel<Real>& m) {
  return m.tangential == TangentialLaw::friction;
}

template <class Real>
struct ImpactOutcome {
  Vec3<Real> v;       // rebound velocity
  Vec3<Real> omega;   // angular velocity after the impact (unchanged unless friction)
  Real e_n;           // -v'_n / v_n applied (w.r.t. the normal used, tilted if rough)
  Real e_t;           // |v'_t| / |v_t| (1 when v_t = 0)
  Real theta;         // impact angle from the (tilted) wall plane, rad
};

namespace detail {

// Roughness draw budget: 2 uniform draws per try (one Box-Muller pair: both tilts), at most
// rough_max_tries tries, so one impact uses draws draw0 .. draw0 + 31. The particle push spaces
// the impacts of a particle-step 64 draws apart, so the ranges never overlap.
constexpr int rough_max_tries = 16;
constexpr int rough_draws_per_try = 2;
constexpr int rough_draw_budget = rough_max_tries * rough_draws_per_try;  // 32

// Machine epsilon without std::numeric_limits (not callable from device code everywhere).
template <class Real>
KOKKOS_INLINE_FUNCTION constexpr Real epsilon() {
  return sizeof(Real) == sizeof(float) ? Real(1.1920928955078125e-7) : Real(2.220446049250313e-16);
}

// Horner evaluation of sum_{k<max_poly} c_k x^k.
template <class Real>
KOKKOS_INLINE_FUNCTION Real poly(const Real (&c)[max_poly], Real x) {
  Real s = c[max_poly - 1];
  for (int k = max_poly - 2; k >= 0; --k) s = s * x + c[k];
  return s;
}

template <class Real>
KOKKOS_INLINE_FUNCTION Real clamp01(Real e) { return kmath::clamp(e, Real(0), Real(1)); }

// Orthonormal tangent basis (t1, t2) of a unit vector n, with (t1, t2, n) right-handed. Branch on
// the sign of n.z so it is well-conditioned for every n (Duff et al., "Building an orthonormal
// basis, revisited", JCGT 6(1) 2017).
template <class Real>
KOKKOS_INLINE_FUNCTION void tangent_basis(const Vec3<Real>& n, Vec3<Real>& t1, Vec3<Real>& t2) {
  const Real s = n.z >= Real(0) ? Real(1) : Real(-1);
  const Real a = Real(-1) / (s + n.z);
  const Real b = n.x * n.y * a;
  t1 = {Real(1) + s * n.x * n.x * a, s * b, -s * n.x};
  t2 = {b, s + n.y * n.y * a, -n.y};
}

// Normal law (docs/physics.md 2.1, 2.2, 2.3, 2.6, 2.8): e_n from the impact angle theta (rad, from the
// wall) and the normal impact speed vi = |v_n| (m/s). Always clamped to [0, 1].
template <class Real>
KOKKOS_INLINE_FUNCTION Real normal_restitution(const WallModel<Real>& m, Real theta, Real vi) {
  Real e = Real(1);
  switch (m.normal) {
    case NormalLaw::fixed: e = m.e_n; break;
    case NormalLaw::grant_tabakoff:
      // Grant & Tabakoff, J. Aircraft 12(5) (1975) 471, radian form (docs/physics.md 2.2). Fitted to
      // sand on 2024 aluminium at erosion-tunnel speeds: at the 1-5 m/s of a Wurster tube this is
      // an extrapolation.
      {
        const Real c[max_poly] = {Real(0.993), Real(-1.76), Real(1.56), Real(-0.49), Real(0), Real(0)};
        e = poly(c, theta);
      }
      break;
    case NormalLaw::forder:
      // Forder, Thew & Harrison, Wear 216 (1998) 184, sand on AISI 4130 (docs/physics.md 2.3).
      // Unverified: coefficients as reproduced in erosion tutorials, not checked against the paper.
      {
        const Real c[max_poly] = {Real(0.988), Real(-0.78), Real(0.19), Real(-0.024), Real(0.027), Real(0)};
        e = poly(c, theta);
      }
      break;
    case NormalLaw::polynomial: e = poly(m.cn, theta); break;
    case NormalLaw::thornton_ning: {
      // Thornton & Ning, Powder Technol. 99 (1998) 154 (docs/physics.md 2.6; this form is not
      // verified against the paper): elastic below the yield velocity v_y; above, with x = v_y/v_i,
      // e^2 = (6 sqrt3/5)(1 - x^2/6) sqrt( x / (x + 2 sqrt(6/5 - x^2/5)) ),  e ~ v_i^-1/4 for v_i >> v_y.
      const Real vy = kmath::max(m.yield_velocity, Real(0));  // v_y <= 0: fully plastic, e = 0
      if (vi <= vy) {
        e = Real(1);
      } else {
        const Real x = vy / vi;
        const Real x2 = x * x;
        const Real root = kmath::sqrt(kmath::max(Real(6) / Real(5) - x2 / Real(5), Real(0)));
        const Real e2 = Real(6) * kmath::sqrt(Real(3)) / Real(5) * (Real(1) - x2 / Real(6)) *
                        kmath::sqrt(x / (x + Real(2) * root));
        e = kmath::sqrt(kmath::max(e2, Real(0)));
      }
      break;
    }
    case NormalLaw::power_law:
      // e = min(1, a v_i^-b), v_i in m/s (docs/physics.md 2.8); a normal speed of zero is elastic.
      e = vi > Real(0) ? kmath::min(Real(1), m.power_a * kmath::pow(vi, -m.power_b)) : Real(1);
      break;
  }
  return clamp01(e);
}

// Angle-only tangential laws (docs/physics.md 2.1-2.3): v'_t = e_t v_t, e_t clamped to [0, 1].
template <class Real>
KOKKOS_INLINE_FUNCTION Real tangential_restitution(const WallModel<Real>& m, Real theta) {
  Real e = Real(1);
  switch (m.tangential) {
    case TangentialLaw::fixed: e = m.e_t; break;
    case TangentialLaw::grant_tabakoff:
      // Grant & Tabakoff 1975, radian form (docs/physics.md 2.2; sand on Al at erosion speeds).
      {
        const Real c[max_poly] = {Real(0.988), Real(-1.66), Real(2.11), Real(-0.67), Real(0), Real(0)};
        e = poly(c, theta);
      }
      break;
    case TangentialLaw::forder:
      // Forder et al. 1998 (docs/physics.md 2.3), unverified: coefficients not verified against the paper.
      {
        const Real c[max_poly] = {Real(1), Real(-0.78), Real(0.84), Real(-0.21), Real(0.028), Real(-0.022)};
        e = poly(c, theta);
      }
      break;
    case TangentialLaw::polynomial: e = poly(m.ct, theta); break;
    case TangentialLaw::friction: e = Real(1); break;  // not an angle law: see rebound()
  }
  return clamp01(e);
}

// The impact against a flat wall of unit normal nn (the true or the tilted one), v.nn < 0.
template <class Real>
KOKKOS_INLINE_FUNCTION ImpactOutcome<Real> rebound(const WallModel<Real>& m, const Vec3<Real>& v,
                                                   const Vec3<Real>& omega, const Vec3<Real>& nn, Real radius) {
  const Real vn = dot(v, nn);
  const Vec3<Real> vt = v - nn * vn;
  const Real vt_mag = norm(vt);
  const Real vi = kmath::abs(vn);
  // theta = asin(|v_n|/|v|), written as atan2 so it stays accurate at grazing and normal incidence.
  const Real theta = kmath::atan2(vi, vt_mag);
  const Real en = normal_restitution(m, theta, vi);

  ImpactOutcome<Real> out;
  out.omega = omega;
  out.e_n = en;
  out.theta = theta;
  if (m.tangential != TangentialLaw::friction) {
    const Real et = tangential_restitution(m, theta);
    out.v = vt * et - nn * (en * vn);
    out.e_t = et;
    return out;
  }

  // Hard-sphere impulse model with Coulomb friction and Walton's beta0 (docs/physics.md 2.4(b); Walton
  // 1993, Tsuji et al. 1987). Solid sphere, I = (2/5) m R^2, contact point at x - R n. Impulses
  // per unit mass:
  //   slip velocity     u_c = v_t + omega x (-R n) = v_t - R omega x n
  //   normal            J_n = -(1 + e_n) v_n  (> 0)
  //   sticking          J_t = -(2/7)(1 + beta0) u_c   (u'_c = -beta0 u_c; 2/7 = 1/(1 + m R^2/I))
  //   sliding if (2/7)(1 + beta0)|u_c| > mu (1 + e_n)|v_n|:  J_t = -mu J_n u_c/|u_c|
  //   v' = v + J_n n + J_t,  omega' = omega - (5/(2R)) n x J_t.
  // Sign: a sphere moving +x onto a floor (n = +z) gets J_t along -x and omega'_y > 0, i.e. it
  // leaves rolling towards +x. Energy never increases for -1 <= beta0 <= 1 (test_impact_models).
  const Vec3<Real> uc = vt - cross(omega, nn) * radius;
  const Real uc_mag = norm(uc);
  const Real jn = -(Real(1) + en) * vn;
  const Real stick = Real(2) / Real(7) * (Real(1) + m.beta0);
  Vec3<Real> jt;
  if (stick * uc_mag > m.friction * jn) {
    jt = uc * (-m.friction * jn / uc_mag);  // uc_mag > 0 here since the left side is > 0
  } else {
    jt = uc * (-stick);
  }
  const Vec3<Real> vt_new = vt + jt;
  out.v = vt_new + nn * (en * vi);
  out.omega = omega - cross(nn, jt) * (Real(5) / (Real(2) * radius));
  out.e_t = vt_mag > Real(0) ? norm(vt_new) / vt_mag : Real(1);
  return out;
}

// The impact plane of v on a wall of normal n: e_in along the incident tangential velocity (any
// tangent for a normal impact), e_out = n x e_in across the plane.
template <class Real>
KOKKOS_INLINE_FUNCTION void impact_plane_basis(const Vec3<Real>& v, const Vec3<Real>& n, Vec3<Real>& e_in,
                                               Vec3<Real>& e_out) {
  const Vec3<Real> vt = v - n * dot(v, n);
  const Real vt_mag = norm(vt);
  Vec3<Real> t2;
  tangent_basis(n, e_in, t2);
  if (vt_mag > Real(0)) e_in = vt * (Real(1) / vt_mag);
  e_out = cross(n, e_in);
}

// One Sommerfeld-Huber virtual-wall normal, before the shadow rule: the in-plane tilt g1 and the
// out-of-plane tilt g2 are independent Normal(0, sigma) (one Box-Muller pair from draws d, d+1),
// n' = cos g2 (cos g1 n + sin g1 e_in) + sin g2 e_out, so that n' seen in the impact plane is
// tilted by exactly g1 and leans out of it by exactly g2. (One Normal(0, sigma) magnitude at a
// uniform azimuth would leave the in-plane part a std of only sigma/sqrt2.)
template <class Real>
KOKKOS_INLINE_FUNCTION Vec3<Real> rough_normal(const Vec3<Real>& n, const Vec3<Real>& e_in, const Vec3<Real>& e_out,
                                               Real sigma, const CounterRng& rng, std::uint64_t d) {
  // 1 - u lies in (0, 1], so the log never sees 0 (computed in double so that a float build
  // cannot round it to 0 either).
  const Real u1 = Real(1.0 - rng.uniform(d));
  const Real rad = sigma * kmath::sqrt(Real(-2) * kmath::log(u1));
  const Real phase = Real(2) * pi<Real>() * Real(rng.uniform(d + 1));
  const Real g1 = rad * kmath::cos(phase), g2 = rad * kmath::sin(phase);
  const Real c2 = kmath::cos(g2);
  const Vec3<Real> nt = (n * kmath::cos(g1) + e_in * kmath::sin(g1)) * c2 + e_out * kmath::sin(g2);
  return nt * (Real(1) / norm(nt));  // unit to round-off
}

// resolve_impact, also returning the normal it used (the tilted one if the wall is rough and a
// tilt was accepted, else n). Exposed for the statistical tests of the tilt distribution.
template <class Real>
KOKKOS_INLINE_FUNCTION ImpactOutcome<Real> resolve_impact_with_normal(const WallModel<Real>& m, const Vec3<Real>& v,
                                                                      const Vec3<Real>& omega, const Vec3<Real>& n,
                                                                      Real radius, const CounterRng& rng,
                                                                      std::uint64_t draw0, Vec3<Real>& n_used) {
  n_used = n;
  if (!(dot(v, n) < Real(0))) {
    // Not approaching the wall (or NaN): nothing to resolve; the particle keeps its velocity.
    ImpactOutcome<Real> none;
    none.v = v;
    none.omega = omega;
    none.e_n = Real(1);
    none.e_t = Real(1);
    none.theta = Real(0);
    return none;
  }

  if (m.roughness_sigma > Real(0)) {
    // Sommerfeld & Huber, IJMF 25 (1999) 1457; Sommerfeld, IJMF 18 (1992) 905 (docs/physics.md 2.5):
    // the particle sees a virtual wall tilted by two independent Normal(0, sigma) angles, one in
    // the impact plane and one across it (rough_normal()).
    // Shadow effect: a tilt the particle cannot hit (v.n' >= 0: the facet faces away, hidden
    // behind the roughness) or whose rebound would go into the true wall (v'.n < 0) is rejected
    // and resampled, with fresh draws, up to 16 times; then the untilted wall is used.
    Vec3<Real> e_in, e_out;
    impact_plane_basis(v, n, e_in, e_out);
    for (int k = 0; k < rough_max_tries; ++k) {
      const std::uint64_t d = draw0 + std::uint64_t(rough_draws_per_try * k);
      const Vec3<Real> nt = rough_normal(n, e_in, e_out, m.roughness_sigma, rng, d);
      if (!(dot(v, nt) < Real(0))) continue;
      const ImpactOutcome<Real> out = rebound(m, v, omega, nt, radius);
      if (!(dot(out.v, n) >= Real(0))) continue;
      n_used = nt;
      return out;
    }
  }

  ImpactOutcome<Real> out = rebound(m, v, omega, n, radius);
  // Round-off guard for e_n ~ 0, where v'.n is zero plus rounding: push it just outside.
  for (int it = 0; it < 3; ++it) {
    const Real dn = dot(out.v, n);
    if (dn >= Real(0)) break;
    out.v += n * (-dn + Real(8) * epsilon<Real>() * norm(out.v));
  }
  return out;
}

}  // namespace detail

// v: incident velocity with v.n < 0; omega: particle angular velocity (zero if not tracked);
// n: unit wall normal into the gas; radius: particle radius; rng/draw0: counter-based random
// numbers for the roughness (draws draw0, draw0+1, ... are used; each impact of a particle-step
// passes a different draw0). Guarantees v'.n >= 0 for the TRUE normal n.
// Roughness uses at most detail::rough_draw_budget = 32 draws (draw0 .. draw0+31). A velocity
// with v.n >= 0 is returned unchanged (e_n = e_t = 1, theta = 0).
template <class Real>
KOKKOS_INLINE_FUNCTION ImpactOutcome<Real> resolve_impact(const WallModel<Real>& m, const Vec3<Real>& v,
                                                          const Vec3<Real>& omega, const Vec3<Real>& n, Real radius,
                                                          const CounterRng& rng, std::uint64_t draw0) {
  Vec3<Real> n_used;
  return detail::resolve_impact_with_normal(m, v, omega, n, radius, rng, draw0, n_used);
}

// Host helpers for scene set-up (SI units).
// Thornton & Ning (1998) yield velocity v_y = 1.56 sqrt(p_y^5 / (E*^4 rho)), 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2.
// (docs/physics.md 2.6, after PyGran's ThorntonNing.yieldVel.) Throws std::invalid_argument unless
// E1, E2, p_y, rho > 0 and -1 < nu <= 0.5.
inline double thornton_ning_yield_velocity(double E1, double nu1, double E2, double nu2, double p_y, double rho) {
  if (!(E1 > 0.0) || !(E2 > 0.0)) throw std::invalid_argument("thornton_ning_yield_velocity: Young's moduli must be > 0");
  if (!(nu1 > -1.0 && nu1 <= 0.5) || !(nu2 > -1.0 && nu2 <= 0.5))
    throw std::invalid_argument("thornton_ning_yield_velocity: Poisson ratios must lie in (-1, 0.5]");
  if (!(p_y > 0.0)) throw std::invalid_argument("thornton_ning_yield_velocity: yield pressure p_y must be > 0");
  if (!(rho > 0.0)) throw std::invalid_argument("thornton_ning_yield_velocity: density must be > 0");
  const double e_star = 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2);
  return 1.56 * std::sqrt(std::pow(p_y, 5) / (std::pow(e_star, 4) * rho));
}

// Sommerfeld & Huber (1999): std dev of the wall tilt (rad) from roughness R_a, R_q, RS_m (m) and particle diameter D (m).
// docs/physics.md 2.5: a particle smaller than the roughness structure, D < RS_m / sin(atan(2 R_a/RS_m)),
// sees the full facet slope atan(2 R_a/RS_m); a larger one bridges the peaks and sees
// atan(2 R_q/RS_m). Throws std::invalid_argument unless all four are > 0.
inline double sommerfeld_huber_sigma(double Ra, double Rq, double RSm, double D) {
  if (!(Ra > 0.0) || !(Rq > 0.0) || !(RSm > 0.0) || !(D > 0.0))
    throw std::invalid_argument("sommerfeld_huber_sigma: R_a, R_q, RS_m and D must all be > 0");
  const double slope = std::atan(2.0 * Ra / RSm);
  if (D < RSm / std::sin(slope)) return slope;
  return std::atan(2.0 * Rq / RSm);
}

}  // namespace spoutflow
