// lift_forces.hpp: the lift forces on a particle (Saffman-Mei shear lift, Magnus lift with the
// rotational drag torque) as small device-callable types, and the drag law that carries them into
// the push (WithLift<Law, Lift>, selected once per run; a run without lift instantiates the push
// without it).
#pragma once
#include <type_traits>
#include "drag_laws.hpp"
#include "vec3.hpp"

namespace spoutflow {

// Saffman (1965) shear lift with Mei's (1992) correction for finite Re_p, in the form of
// OpenFOAM's SaffmanMeiLiftForce (docs/physics.md 3.8):
//   F = V_p rho_f C_l (u - v) x omega_f,   omega_f = curl u,   C_l = 3 / (2 pi sqrt(Re_w)) C_ld,
//   Re_w = rho_f |omega_f| d^2 / mu,  beta = Re_w / (2 Re_p),  alpha = 0.3314 sqrt(beta),
//   C_ld = 6.46 ((1 - alpha) e^(-0.1 Re_p) + alpha)   for Re_p < 40,
//   C_ld = 6.46 * 0.0524 sqrt(beta Re_p)              for Re_p >= 40.
// That is Saffman's F = 1.615 (C_ld / 6.46) d^2 sqrt(rho_f mu / |omega_f|) (u - v) x omega_f, per
// unit mass (m = rho_p pi d^3 / 6)
//   a = (6 * 1.615 / pi) (C_ld / 6.46) sqrt(rho_f mu) / (rho_p d sqrt|omega_f|) (u - v) x omega_f,
// which goes to 0 with omega_f (C_l alone does not). Saffman's result holds for Re_p << sqrt(Re_w)
// << 1; Mei's fit extends it to Re_p ~ 100 for 0.005 < beta < 0.4 (his data's range).
struct LiftSaffmanMei {
  template <class Real>
  KOKKOS_INLINE_FUNCTION Vec3<Real> acceleration(const Vec3<Real>& slip, const Vec3<Real>& omega, Real d,
                                                 Real particle_density, const Fluid<Real>& g) const {
    const Real w = norm(omega), s = norm(slip);
    if (!(w > Real(0)) || !(s > Real(0))) return {Real(0), Real(0), Real(0)};
    const Real re_p = g.density * s * d / g.viscosity;
    const Real re_w = g.density * w * d * d / g.viscosity;
    const Real beta = re_w / (Real(2) * re_p);
    Real f;   // C_ld / 6.46
    if (re_p < Real(40)) {
      const Real alpha = Real(0.3314) * kmath::sqrt(beta);
      f = (Real(1) - alpha) * kmath::exp(Real(-0.1) * re_p) + alpha;
    } else {
      f = Real(0.0524) * kmath::sqrt(beta * re_p);
    }
    // 6 * 1.615 / pi: Saffman's force over the particle's mass rho_p pi d^3 / 6
    const Real k = Real(6.0 * 1.615 / detail::pi<double>()) * f * kmath::sqrt(g.density * g.viscosity) /
                   (particle_density * d * kmath::sqrt(w));
    return cross(slip, omega) * k;
  }
  // The push's call: shear lift does not depend on the particle's spin.
  template <class Real>
  KOKKOS_INLINE_FUNCTION Vec3<Real> acceleration(const Vec3<Real>& slip, const Vec3<Real>& omega, const Vec3<Real>&,
                                                 Real d, Real particle_density, const Fluid<Real>& g) const {
    return acceleration(slip, omega, d, particle_density, g);
  }
};

// Magnus lift on a sphere spinning relative to the gas (docs/physics.md 3.9), Oesterle & Bui Dinh
// (1998) with the Rubinow-Keller (1961) limit, and the rotational drag torque of Dennis et al.
// (1980) that relaxes the spin towards half the gas vorticity. With Omega = curl(u)/2 - omega_p,
// Re_p = rho_f |u - v| d / mu, Re_r = rho_f d^2 |Omega| / mu:
//   F = (pi/8) rho_f d^2 C_LR |u - v| (Omega x (u - v)) / |Omega|,
//   C_LR = 0.45 + (d |Omega| / |u - v| - 0.45) exp(-0.05684 Re_r^0.4 Re_p^0.3)   (fit for Re_p < 140);
// as Re_p -> 0, C_LR -> d |Omega| / |u - v| and F -> (pi/8) rho_f d^3 Omega x (u - v), Rubinow and
// Keller's result. Per unit mass, with C_LR |u - v| = 0.45 s + (d |Omega| - 0.45 s) E (finite as s -> 0):
//   a = (3/4) rho_f / (rho_p d) (0.45 s + (d |Omega| - 0.45 s) E) (Omega x (u - v)) / |Omega|.
// The torque T = (rho_f/2)(d/2)^5 C_R |Omega| Omega, C_R = 64 pi / Re_r (Re_r <= 32, the Stokes torque
// pi mu d^3 Omega), 12.9 / sqrt(Re_r) + 128.4 / Re_r (32 < Re_r < 1000; extrapolated beyond), over
// I = rho_p pi d^5 / 60 is the rate kappa = (15 / 16 pi) (rho_f / rho_p) C_R |Omega| of
// d omega/dt = kappa (curl(u)/2 - omega): 60 mu / (rho_p d^2) = (10/3) / tau_p in the Stokes range.
// With `saffman` the shear lift is added (both from the same slip and vorticity).
struct LiftMagnus {
  bool saffman = false;

  template <class Real>
  KOKKOS_INLINE_FUNCTION Vec3<Real> magnus(const Vec3<Real>& slip, const Vec3<Real>& omega_rel, Real d,
                                           Real particle_density, const Fluid<Real>& g) const {
    const Real w = norm(omega_rel), s = norm(slip);
    if (!(w > Real(0)) || !(s > Real(0))) return {Real(0), Real(0), Real(0)};
    const Real re_p = g.density * s * d / g.viscosity;
    const Real re_r = g.density * w * d * d / g.viscosity;
    const Real e = kmath::exp(Real(-0.05684) * kmath::pow(re_r, Real(0.4)) * kmath::pow(re_p, Real(0.3)));
    const Real cs = Real(0.45) * s + (d * w - Real(0.45) * s) * e;   // C_LR |u - v|
    return cross(omega_rel, slip) * (Real(0.75) * g.density * cs / (particle_density * d * w));
  }

  // kappa (1/s) at |Omega| = w_rel.
  template <class Real>
  KOKKOS_INLINE_FUNCTION Real spin_rate(Real w_rel, Real d, Real particle_density, const Fluid<Real>& g) const {
    const Real re_r = g.density * w_rel * d * d / g.viscosity;
    if (!(re_r > Real(32))) return Real(60) * g.viscosity / (particle_density * d * d);
    const Real c_r = Real(12.9) / kmath::sqrt(re_r) + Real(128.4) / re_r;
    return Real(15.0 / (16.0 * detail::pi<double>())) * (g.density / particle_density) * c_r * w_rel;
  }

  // omega_p: the particle's spin at the step's start.
  template <class Real>
  KOKKOS_INLINE_FUNCTION Vec3<Real> acceleration(const Vec3<Real>& slip, const Vec3<Real>& curl, const Vec3<Real>& omega_p,
                                                 Real d, Real particle_density, const Fluid<Real>& g) const {
    Vec3<Real> a = magnus(slip, curl * Real(0.5) - omega_p, d, particle_density, g);
    if (saffman) a += LiftSaffmanMei{}.acceleration(slip, curl, d, particle_density, g);
    return a;
  }
};

// A drag law with a lift force: the push adds lift.acceleration(u - v, curl u at x, omega_p, ...)
// to the body acceleration of the step (frozen over it, like the drag rate and the gas velocity).
// The gas then offers `Vec3 velocity_and_vorticity(x, curl&)` (kernels/gas_lattice.hpp). A lift
// that `spins` (Magnus) makes the push carry every particle's spin, relaxing at lift.spin_rate.
template <class Law, class Lift>
struct WithLift : Law {
  Lift lift;
  WithLift() = default;
  explicit WithLift(const Law& law) : Law(law) {}
};

template <class Drag>
struct lift_of {
  static constexpr bool on = false, spins = false;
};
template <class Law, class Lift>
struct lift_of<WithLift<Law, Lift>> {
  static constexpr bool on = true, spins = std::is_same_v<Lift, LiftMagnus>;
};

}  // namespace spoutflow
