// sdf_primitives.hpp: exact signed-distance functions of the solids spoutflow's vessels are
// built from (half-space, capped cylinder, tube wall, capped cone), with analytic gradients.
// Convention: a primitive describes a SOLID; phi < 0 inside it, phi > 0 outside; the normal is
// grad(phi) (outward of the solid); `face` names which surface is nearest.
#pragma once
#include "vec3.hpp"

namespace spoutflow {

template <class Real>
struct SdfHit {
  Real phi;       // signed distance
  Vec3<Real> n;   // unit gradient of phi
  int face;       // primitive-local face index
};

namespace sdf_detail {
// Maps a gradient given in the meridian half-plane (r, z) to 3-D. On the axis the radial
// direction is undefined; any unit vector serves (only reached by points far from walls
// whose nearest feature is radial, where the normal is not used).
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION Vec3<Real> meridian_to_3d(const Vec3<Real>& p, Real r, Real gr, Real gz) {
  if (r > Real(0)) return {gr * p.x / r, gr * p.y / r, gz};
  return {gr, Real(0), gz};
}
// Gradient and signed distance of an axis-aligned 2-D box given q = |p - c| - h per axis,
// with sign factors sr, sz restoring the quadrant. Exact (Quilez' box SDF), with its gradient.
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION void box2d(Real qr, Real qz, Real sr, Real sz, Real& phi, Real& gr, Real& gz,
                                  bool& radial) {
  if (qr > Real(0) || qz > Real(0)) {
    const Real ar = kmath::max(qr, Real(0)), az = kmath::max(qz, Real(0));
    phi = kmath::sqrt(ar * ar + az * az);
    gr = sr * ar / phi;
    gz = sz * az / phi;
    radial = qr > Real(0) && !(qz > Real(0));
  } else if (qr > qz) {
    phi = qr; gr = sr; gz = Real(0); radial = true;
  } else {
    phi = qz; gr = Real(0); gz = sz; radial = false;
  }
}
}  // namespace sdf_detail

// Half-space {x : (x - p0).n < 0}; `n` must be unit. phi = (x - p0).n, exact.
template <class Real>
struct HalfSpace {
  Vec3<Real> p0, n;
  KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const { return {dot(p - p0, n), n, 0}; }
};

// Solid cylinder about the z axis: r <= radius, z0 <= z <= z1. Faces: 0 side, 1 bottom, 2 top.
template <class Real>
struct SolidCylinder {
  Real radius, z0, z1;
  enum { side = 0, bottom = 1, top = 2 };
  KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const {
    const Real r = kmath::sqrt(p.x * p.x + p.y * p.y);
    const Real zc = Real(0.5) * (z0 + z1), hz = Real(0.5) * (z1 - z0);
    const Real sz = p.z >= zc ? Real(1) : Real(-1);
    Real phi, gr, gz;
    bool radial;
    sdf_detail::box2d(r - radius, kmath::abs(p.z - zc) - hz, Real(1), sz, phi, gr, gz, radial);
    return {phi, sdf_detail::meridian_to_3d(p, r, gr, gz), radial ? int(side) : (sz > 0 ? int(top) : int(bottom))};
  }
};

// Tube wall about the z axis: r_in <= r <= r_out, z0 <= z <= z1, open at both ends.
// Faces: 0 inner, 1 outer, 2 bottom rim, 3 top rim (rim edges count as rims).
template <class Real>
struct TubeWall {
  Real r_in, r_out, z0, z1;
  enum { inner = 0, outer = 1, bottom_rim = 2, top_rim = 3 };
  KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const {
    const Real r = kmath::sqrt(p.x * p.x + p.y * p.y);
    const Real rc = Real(0.5) * (r_in + r_out), hr = Real(0.5) * (r_out - r_in);
    const Real zc = Real(0.5) * (z0 + z1), hz = Real(0.5) * (z1 - z0);
    const Real sr = r >= rc ? Real(1) : Real(-1), sz = p.z >= zc ? Real(1) : Real(-1);
    Real phi, gr, gz;
    bool radial;
    sdf_detail::box2d(kmath::abs(r - rc) - hr, kmath::abs(p.z - zc) - hz, sr, sz, phi, gr, gz, radial);
    const int face = radial ? (sr > 0 ? int(outer) : int(inner)) : (sz > 0 ? int(top_rim) : int(bottom_rim));
    return {phi, sdf_detail::meridian_to_3d(p, r, gr, gz), face};
  }
};

// Capped cone (frustum) about the z axis: radius r0 at z0, r1 at z1 (z0 < z1).
// Exact SDF after I. Quilez ("sdCappedCone"), with the gradient taken from the nearest-point
// vector of whichever feature (cap or slanted side) is closer. Faces: 0 side, 1 bottom, 2 top.
template <class Real>
struct CappedCone {
  Real r0, z0, r1, z1;
  enum { side = 0, bottom = 1, top = 2 };
  KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const {
    const Real r = kmath::sqrt(p.x * p.x + p.y * p.y);
    const Real h = Real(0.5) * (z1 - z0);
    const Real y = p.z - Real(0.5) * (z0 + z1);     // axial coordinate about the mid-plane
    const Real rcap = y < Real(0) ? r0 : r1;
    // cap feature: vector from the nearest cap point to (r, y)
    const Real ca_r = r - kmath::min(r, rcap);
    const Real ca_z = kmath::abs(y) - h;
    // side feature: nearest point on the segment (r0,-h)-(r1,h)
    const Real k2r = r1 - r0, k2z = Real(2) * h;
    const Real t = kmath::clamp(((r1 - r) * k2r + (h - y) * k2z) / (k2r * k2r + k2z * k2z), Real(0), Real(1));
    const Real cb_r = r - r1 + k2r * t, cb_z = y - h + k2z * t;
    const bool inside = cb_r < Real(0) && ca_z < Real(0);
    const Real s = inside ? Real(-1) : Real(1);
    const Real dca = ca_r * ca_r + ca_z * ca_z, dcb = cb_r * cb_r + cb_z * cb_z;
    // when inside, the cap vector's radial part is zero; its axial part points away from the cap
    const Real sy = y >= Real(0) ? Real(1) : Real(-1);
    if (dca < dcb) {
      const Real d = kmath::sqrt(dca);
      Real gr, gz;
      if (d > Real(0)) { gr = s * ca_r / d; gz = s * sy * ca_z / d; } else { gr = Real(0); gz = sy; }
      return {s * d, sdf_detail::meridian_to_3d(p, r, gr, gz), y >= Real(0) ? int(top) : int(bottom)};
    }
    const Real d = kmath::sqrt(dcb);
    Real gr, gz;
    if (d > Real(0)) { gr = s * cb_r / d; gz = s * cb_z / d; } else {
      const Real l = kmath::sqrt(k2r * k2r + k2z * k2z);
      gr = k2z / l; gz = -k2r / l;   // outward normal of the slanted side
    }
    return {s * d, sdf_detail::meridian_to_3d(p, r, gr, gz), int(side)};
  }
};

}  // namespace spoutflow
