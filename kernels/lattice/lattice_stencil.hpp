// lattice_stencil.hpp: which corners of a trilinear stencil a point may use — the rule shared
// by the gas sampler (gas_lattice.hpp) and the two-way deposit (lattice_coupling.hpp), so the
// particles read the gas from, and give their drag back to, the same cells.
//
// A corner (cell centre) is used when it is a fluid cell on the lattice AND the point reaches it
// without crossing a wall. Why the second test: the draft-tube wall (3 mm) is thinner than a
// cell (6.25 mm on the flagship), so cells on both sides of it are fluid and share stencils; a
// core next to the tube's outside would read a share of the jet inside it.
// The criterion, exact: the segment point -> corner crosses solid iff it meets the tube wall,
// the closed annulus r_in <= r <= r_out, z0 <= z <= z1 (TubeWall of spout_bed.hpp). Clipped to
// z0 <= z <= z1, r^2 along the segment is a convex quadratic in t, so its range there is
// [min at the vertex or an end, max at an end]: the segment meets the wall iff that range meets
// [r_in^2, r_out^2]. This includes the tube's open ends and the gap (a point below the rim reaches
// corners inside and outside the tube when its segments pass under the rim). The other walls of
// the spout bed (vessel cylinder, cone, distributor, lid) bound a convex gas region, so a segment
// between two gas points never crosses them, and their solid cells are dropped by the flags.
// Limits: the tube is the only non-convex obstacle known here; another geometry with thin
// internal walls would need its own occluder (TubeOcclusion::none() disables the test, which is
// then the plain fluid-corner rule). Cost: a box test per point, the segment test only for points
// within sqrt(3) dx of the wall (a few tens of flops per corner).
#pragma once
#include <cstdint>

#include "lattice_d3q19.hpp"
#include "spout_bed.hpp"
#include "vec3.hpp"

namespace spoutflow {

template <class Real>
struct TubeOcclusion {
  Real ri2 = Real(0), ro2 = Real(-1), z0 = Real(0), z1 = Real(-1);   // wall: r_in^2 <= r^2 <= r_out^2, z0 <= z <= z1
  Real dx = Real(0);                                                // cell size (corner offsets)
  // Box around the wall grown by the stencil reach sqrt(3) dx: points outside cannot see it.
  Real near_z0 = Real(0), near_z1 = Real(-1), near_ri2 = Real(-1), near_ro2 = Real(-1);
  bool active = false;

  static TubeOcclusion none() { return {}; }
  static TubeOcclusion tube(double r_in, double r_out, double z_lo, double z_hi, double cell) {
    TubeOcclusion o;
    const double reach = 1.7320508075688772 * cell * (1.0 + 1e-6);
    o.ri2 = Real(r_in * r_in);
    o.ro2 = Real(r_out * r_out);
    o.z0 = Real(z_lo);
    o.z1 = Real(z_hi);
    o.dx = Real(cell);
    o.near_z0 = Real(z_lo - reach);
    o.near_z1 = Real(z_hi + reach);
    o.near_ri2 = r_in > reach ? Real((r_in - reach) * (r_in - reach)) : Real(-1);
    o.near_ro2 = Real((r_out + reach) * (r_out + reach));
    o.active = r_out > r_in && z_hi > z_lo;
    return o;
  }
  static TubeOcclusion of(const SpoutBed<double>& bed, double cell) {
    return tube(bed.tube.r_in, bed.tube.r_out, bed.tube.z0, bed.tube.z1, cell);
  }

  KOKKOS_INLINE_FUNCTION bool near(const Vec3<Real>& p) const {
    if (!active || p.z < near_z0 || p.z > near_z1) return false;
    const Real r2 = p.x * p.x + p.y * p.y;
    return r2 < near_ro2 && r2 > near_ri2;
  }

  // Does the segment a -> a + d meet the (closed) tube wall?
  KOKKOS_INLINE_FUNCTION bool crosses(const Vec3<Real>& a, const Vec3<Real>& d) const {
    Real t0 = Real(0), t1 = Real(1);
    if (d.z == Real(0)) {
      if (a.z < z0 || a.z > z1) return false;
    } else {
      const Real inv = Real(1) / d.z;
      const Real ta = (z0 - a.z) * inv, tb = (z1 - a.z) * inv;
      t0 = kmath::max(t0, kmath::min(ta, tb));
      t1 = kmath::min(t1, kmath::max(ta, tb));
      if (t0 > t1) return false;
    }
    // r^2(t) = A + 2 B t + C t^2
    const Real A = a.x * a.x + a.y * a.y, B = a.x * d.x + a.y * d.y, C = d.x * d.x + d.y * d.y;
    const Real r2a = A + t0 * (Real(2) * B + t0 * C), r2b = A + t1 * (Real(2) * B + t1 * C);
    Real lo = kmath::min(r2a, r2b);
    const Real hi = kmath::max(r2a, r2b);
    if (C > Real(0)) {
      const Real tv = -B / C;
      if (tv > t0 && tv < t1) lo = kmath::min(lo, A - B * B / C);
    }
    return lo <= ro2 && hi >= ri2;
  }
};

// Bit c8 (corner (i0 + (c8 & 1), j0 + (c8 >> 1 & 1), k0 + (c8 >> 2)), as in the trilinear
// loops) set when that corner is a fluid cell on the lattice and x reaches it. (tx, ty, tz):
// x's position in the stencil, in cells from corner 0 (the trilinear weights' fractions).
template <class Real, class Flags>
KOKKOS_INLINE_FUNCTION unsigned stencil_corners(const LatticeDims& dims, const Flags& flags,
                                                const TubeOcclusion<Real>& occ, const Vec3<Real>& x, int i0, int j0,
                                                int k0, Real tx, Real ty, Real tz) {
  unsigned mask = 0;
  for (int c8 = 0; c8 < 8; ++c8) {
    const int i = i0 + (c8 & 1), j = j0 + ((c8 >> 1) & 1), k = k0 + ((c8 >> 2) & 1);
    if (i >= 0 && j >= 0 && k >= 0 && i < dims.nx && j < dims.ny && k < dims.nz &&
        flags(dims.index(i, j, k)) != lattice_solid)
      mask |= 1u << c8;
  }
  if (mask == 0 || !occ.near(x)) return mask;
  for (int c8 = 0; c8 < 8; ++c8) {
    if (!(mask & (1u << c8))) continue;
    const Vec3<Real> d{(Real(c8 & 1) - tx) * occ.dx, (Real((c8 >> 1) & 1) - ty) * occ.dx,
                       (Real((c8 >> 2) & 1) - tz) * occ.dx};
    if (occ.crosses(x, d)) mask &= ~(1u << c8);
  }
  return mask;
}

}  // namespace spoutflow
