// lift_forces.hpp: shear lift on a particle as a small device-callable type, and the drag law
// that carries it into the push (WithLift<Law, Lift>: the law's drag rate plus the lift's
// acceleration, selected once per run; a run without lift instantiates the push without it).
#pragma once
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
  static constexpr const char* name = "saffman-mei";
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
    const Real k = Real(6.0 * 1.615 / 3.14159265358979323846) * f * kmath::sqrt(g.density * g.viscosity) /
                   (particle_density * d * kmath::sqrt(w));
    return cross(slip, omega) * k;
  }
};

// A drag law with a lift force: the push adds lift.acceleration(u - v, curl u at x, ...) to the
// body acceleration of the step (frozen over it, like the drag rate and the gas velocity). The
// gas then offers `Vec3 velocity_and_vorticity(x, curl&)` (kernels/gas_lattice.hpp).
template <class Law, class Lift>
struct WithLift : Law {
  Lift lift;
  WithLift() = default;
  explicit WithLift(const Law& law) : Law(law) {}
};

template <class Drag>
struct lift_of {
  static constexpr bool on = false;
  static constexpr const char* name = "none";
};
template <class Law, class Lift>
struct lift_of<WithLift<Law, Lift>> {
  static constexpr bool on = true;
  static constexpr const char* name = Lift::name;
};

}  // namespace spoutflow
