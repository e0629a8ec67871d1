// gas_analytic.hpp: analytic gas velocity fields for cheap runs and analytic tests, sampled
// through the interface every gas model offers particles: `Vec3 velocity(const Vec3& x) const`.
//
// The spout-bed field is kinematic, not a flow solution (the lattice solver gives that):
//  - draft tube (r < R_i, z_gap <= z <= z_top): upward plug flow u_t (the spout velocity);
//  - annulus (r > R_o): upward plug flow u_a (fluidizing air);
//  - gap (z < z_gap): u_z blends linearly in z from the distributor profile (nozzle jet u_n for
//    r < r_n, u_a elsewhere) to the tube-bottom profile (u_t for r < R_i, u_a elsewhere). Below
//    the tube the radial velocity follows from continuity of that u_z, (1/r) d(r u_r)/dr = -du_z/dz,
//    which draws the entrained flux Q_e = Q_tube - Q_under_tube in from the annulus; outside the
//    tube it carries Q_e/(2 pi r h) and is tapered to zero at the vessel wall;
//  - fountain (z > z_top): the jet decays to the freeboard superficial velocity U_f over a length
//    L_f, u_z = U_f + (u_exit - U_f) exp(-(z - z_top)/L_f); inside r < R_i the radial outflow is the
//    continuity partner of that decay, outside it falls as 1/r and is tapered at the wall.
// Mass is conserved inside the tube cross-section and the jet core, not across the whole vessel.
#pragma once
#include "vec3.hpp"

namespace spoutflow {

// No gas motion (settling and bounce tests, or gas off).
template <class Real>
struct QuiescentGas {
  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(const Vec3<Real>&) const { return {Real(0), Real(0), Real(0)}; }
};

// The same velocity everywhere (terminal-velocity and transport tests).
template <class Real>
struct UniformGas {
  Vec3<Real> u;
  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(const Vec3<Real>&) const { return u; }
};

struct SpoutGasParams {   // SI units
  double r_tube_in, r_tube_out, r_vessel, r_nozzle, z_gap, z_top;
  double u_spout, u_annulus, u_nozzle;
  double gap_inflow = -1.0;       // m/s at r = R_o; < 0: from continuity
  double fountain_decay = -1.0;   // m; < 0: the tube's inner diameter
};

template <class Real>
struct SpoutGas {
  Real ri, ro, rv, rn, zg, zt, ut, ua, un;
  bool gap_given;       // gap inflow prescribed: u_r(R_o) = -gap_given_u
  Real gap_given_u;
  Real uf, lf;          // freeboard superficial velocity, fountain decay length

  SpoutGas() = default;
  explicit SpoutGas(const SpoutGasParams& p)
      : ri(Real(p.r_tube_in)), ro(Real(p.r_tube_out)), rv(Real(p.r_vessel)), rn(Real(p.r_nozzle)),
        zg(Real(p.z_gap)), zt(Real(p.z_top)), ut(Real(p.u_spout)), ua(Real(p.u_annulus)), un(Real(p.u_nozzle)) {
    gap_given = p.gap_inflow >= 0.0;
    gap_given_u = Real(gap_given ? p.gap_inflow : 0.0);
    // flux through the distributor spread over the whole cross-section
    const double q_dist = p.u_nozzle * p.r_nozzle * p.r_nozzle + p.u_annulus * (p.r_vessel * p.r_vessel - p.r_nozzle * p.r_nozzle);
    uf = Real(q_dist / (p.r_vessel * p.r_vessel));
    lf = Real(p.fountain_decay > 0.0 ? p.fountain_decay : 2.0 * p.r_tube_in);
  }

  // Entrained radial flux function F(r) = integral_0^r (du_z/dz * h) r' dr' (per radian), r <= R_i.
  KOKKOS_INLINE_FUNCTION Real gap_flux(Real r) const {
    const Real a = kmath::min(r, rn), b = kmath::clamp(r, rn, ri);
    return Real(0.5) * ((ut - un) * a * a + (ut - ua) * (b * b - rn * rn));
  }
  // Taper to zero radial velocity at the vessel wall, from 1 at radius r0.
  KOKKOS_INLINE_FUNCTION Real taper(Real r, Real r0) const {
    return r <= r0 ? Real(1) : kmath::max(Real(0), (rv - r) / (rv - r0));
  }

  KOKKOS_INLINE_FUNCTION Vec3<Real> velocity(const Vec3<Real>& p) const {
    const Real r = kmath::sqrt(p.x * p.x + p.y * p.y);
    Real uz, ur = Real(0);
    if (p.z < zg) {
      const Real s = kmath::max(p.z, Real(0)) / zg;
      const Real ud = r < rn ? un : ua;
      const Real utop = r < ri ? ut : ua;
      uz = ud + (utop - ud) * s;
      if (gap_given) {
        ur = -gap_given_u * (r < ro ? r / ro : (ro / r) * taper(r, ro));
      } else if (r > Real(0)) {
        ur = -gap_flux(kmath::min(r, ri)) / (zg * r) * taper(r, ro);
      }
    } else if (p.z <= zt) {
      uz = r < ri ? ut : ua;
    } else {
      const Real decay = kmath::exp(-(p.z - zt) / lf);
      const Real uexit = r < ri ? ut : ua;
      uz = uf + (uexit - uf) * decay;
      // continuity with d(u_z)/dz = -(u_t - U_f)/L_f decay inside the jet core
      const Real ur_edge = ri * (ut - uf) / (Real(2) * lf) * decay;
      ur = r < ri ? ur_edge * r / ri : ur_edge * (ri / r) * taper(r, ri);
    }
    if (r > Real(0)) return {ur * p.x / r, ur * p.y / r, uz};
    return {Real(0), Real(0), uz};
  }
};

}  // namespace spoutflow
