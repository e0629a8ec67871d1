// lattice_regularized.hpp: the recursive-regularised (RR) collision for D3Q19, selectable beside
// TRT (lattice.collision = "regularized"), with the same walls, inlets, outlet, Smagorinsky model
// and Guo forcing.
//
// Why RR: a BGK or TRT collision relaxes every non-equilibrium moment the lattice carries,
// including the "ghost" moments that have no hydrodynamic meaning; as tau -> 1/2 they are barely
// damped and feed back into the flow, which is how an under-resolved jet blows up. Regularisation
// (Latt & Chopard 2006, Math. Comput. Simul. 72, 165) rebuilds the non-equilibrium part from its
// hydrodynamic moments only, so every ghost moment is reset to equilibrium each step; the
// recursive version (Malaspinas 2015, arXiv:1505.06900; Coreixas, Wissocq, Puigt, Boussuge &
// Sagaut 2017, Phys. Rev. E 96, 033306) adds the third-order moments the lattice supports, with
// a^(3)_neq from the Chapman-Enskog recursion, and the same for the equilibrium. In Coreixas et
// al.'s 2-D shear layers RR extended the stable Reynolds-number range well beyond BGK and plain
// regularisation (a linear analysis on D2Q9: Wissocq, Coreixas & Boussuge 2020, Phys. Rev. E 102,
// 053305); its hybrid form is what Jacob, Malaspinas & Sagaut (2018, J. Turbulence 19, 1051) used
// with a subgrid model for under-resolved flows. A cumulant operator (Geier et al. 2015) was the
// alternative; RR was chosen because its collision moments up to second order are BGK's exactly
// (the same stress, the same Smagorinsky estimate as TRT, the same Guo forcing), so the two
// operators differ only in the moments above second order, and because it is ~30 lines beside
// the TRT kernel. (The higher moments still reach the hydrodynamics through streaming: RR's wall
// slip is not BGK's.)
//
// The operator (c_s^2 = 1/3, omega = 1/tau, tau from Smagorinsky as TRT):
//   f_q* = w_q { rho [1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u.u]                      equilibrium, 2nd order
//              + (1 - omega) [3 c.a1 + 9/2 (c c : a2 - c_s^2 tr a2)]          non-equilibrium, 1st + 2nd
//              + 27/2 sum_k (t_k1 + t_k2) P1_k(c) + 9/2 sum_k (t_k1 - t_k2) P2_k(c) }   3rd order
//          + (1 - omega/2) S_q                                                 Guo forcing
// with a1 = sum c f - rho u = -F/2 (the Guo shift), a2 = Pi_neq (lattice_d3q19.hpp), and for the
// third order t_abc = rho u_a u_b u_c + (1 - omega)(u_a a2_bc + u_b a2_ac + u_c a2_ab). D3Q19 has no
// (1,1,1) velocities, so H_xxy and H_yzz are not orthogonal on it; its orthogonal third-order
// polynomials are the pairs (Coreixas et al. 2017, D3Q19):
//   k = (xxy, yzz): P1 = c_y (c_x^2 + c_z^2 - 2 c_s^2), P2 = c_y (c_x^2 - c_z^2)
//   k = (xzz, xyy): P1 = c_x (c_z^2 + c_y^2 - 2 c_s^2), P2 = c_x (c_z^2 - c_y^2)
//   k = (yyz, xxz): P1 = c_z (c_y^2 + c_x^2 - 2 c_s^2), P2 = c_z (c_y^2 - c_x^2)
// of weighted norms 2 c_s^6 and 6 c_s^6, whence 1/(2 c_s^6) = 27/2 and 1/(6 c_s^6) = 9/2. The a1
// term makes mass, momentum and the second moment after collision equal BGK's with Guo forcing
// (so the lattice momentum still grows by exactly F per step). The recursion uses Pi_neq without
// Guo's (uF + Fu)/2: that changes the third-order terms by O(u u F), never the stress (the same
// approximation as the Smagorinsky estimate, lattice_d3q19.hpp). The coefficients are checked
// against a moment-space projection built with Eigen on the host (tests/test_lattice_regularized.cpp).
#pragma once

#include "lattice_d3q19.hpp"

namespace spoutflow {

struct CollisionRegularized {
  static constexpr const char* name = "regularized";
  // A third-order coefficient t_abc: the equilibrium rho u_a u_b u_c plus the recursive
  // non-equilibrium (1 - omega)(u_a a2_bc + u_b a2_ac + u_c a2_ab); keep = 1 - omega.
  template <class Real>
  KOKKOS_FORCEINLINE_FUNCTION static Real t3(Real r, Real keep, Real ua, Real ub, Real uc, Real a_bc, Real a_ac, Real a_ab) {
    return r * ua * ub * uc + keep * (ua * a_bc + ub * a_ac + uc * a_ab);
  }
  // TrtParams: only tau0 and smag are read (the operator has one relaxation rate).
  template <class Real, bool Force, bool Smag>
  KOKKOS_FORCEINLINE_FUNCTION static void apply(Real (&f)[d3q19::Q], const TrtParams<Real>& p, Real Fx, Real Fy, Real Fz,
                                                Real& rho, Real& ux, Real& uy, Real& uz) {
    using namespace d3q19;
    const Real inv_r = macroscopic<Real, Force>(f, Fx, Fy, Fz, rho, ux, uy, uz);
    const Real r = rho;
    const PiNeq<Real> a = pi_neq(f, r, ux, uy, uz);
    const Real tau = Smag ? smagorinsky_tau(a, p, inv_r) : p.tau0;
    const Real om = Real(1) / tau, keep = Real(1) - om, gf = Real(1) - Real(0.5) * om;
    const Real uu = ux * ux + uy * uy + uz * uz;
    const Real tr = a.xx + a.yy + a.zz;
    const Real t_xxy = t3(r, keep, ux, ux, uy, a.xy, a.xy, a.xx), t_yzz = t3(r, keep, uy, uz, uz, a.zz, a.yz, a.yz);
    const Real t_xzz = t3(r, keep, ux, uz, uz, a.zz, a.xz, a.xz), t_xyy = t3(r, keep, ux, uy, uy, a.yy, a.xy, a.xy);
    const Real t_yyz = t3(r, keep, uy, uy, uz, a.yz, a.yz, a.yy), t_xxz = t3(r, keep, ux, ux, uz, a.xz, a.xz, a.xx);
    const Real s1 = Real(13.5) * (t_xxy + t_yzz), d1 = Real(4.5) * (t_xxy - t_yzz);
    const Real s2 = Real(13.5) * (t_xzz + t_xyy), d2 = Real(4.5) * (t_xzz - t_xyy);
    const Real s3 = Real(13.5) * (t_yyz + t_xxz), d3 = Real(4.5) * (t_yyz - t_xxz);
    // a1 = -F/2; its term and Guo's share the factor 3 w c.F
    const Real a1x = Force ? Real(-0.5) * Fx : Real(0), a1y = Force ? Real(-0.5) * Fy : Real(0),
               a1z = Force ? Real(-0.5) * Fz : Real(0);
    const Real uF = ux * Fx + uy * Fy + uz * Fz;
    const Real two_cs2 = Real(2) * Real(cs2);
    SPOUTFLOW_UNROLL
    for (int q = 0; q < Q; ++q) {
      const Real x = Real(cx(q)), y = Real(cy(q)), z = Real(cz(q));
      const Real x2 = x * x, y2 = y * y, z2 = z * z;
      const Real cu = x * ux + y * uy + z * uz;
      const Real ccA = x2 * a.xx + y2 * a.yy + z2 * a.zz + Real(2) * (x * y * a.xy + x * z * a.xz + y * z * a.yz);
      Real g = r * (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - Real(1.5) * uu) +
               keep * (Real(4.5) * (ccA - Real(cs2) * tr)) +
               s1 * y * (x2 + z2 - two_cs2) + d1 * y * (x2 - z2) +
               s2 * x * (z2 + y2 - two_cs2) + d2 * x * (z2 - y2) +
               s3 * z * (y2 + x2 - two_cs2) + d3 * z * (y2 - x2);
      if (Force) {
        const Real cF = x * Fx + y * Fy + z * Fz;
        g += keep * Real(3) * (x * a1x + y * a1y + z * a1z) + gf * (Real(3) * (cF - uF) + Real(9) * cu * cF);
      }
      f[q] = w<Real>(q) * g;
    }
  }
};

}  // namespace spoutflow
