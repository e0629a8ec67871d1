// sdf_csg.hpp: constructive solid geometry on signed-distance hits (union, intersection,
// subtraction), keeping the wall id and the analytic normal of the surface that is active.
// min/max of exact SDFs is exact on the side where the result is used here (inside the gas:
// the distance to a boundary of an intersection is the min of the distances, see docs/physics.md 4.5);
// elsewhere it is a lower bound on |phi|, which is all sphere tracing needs.
#pragma once
#include "sdf_primitives.hpp"

namespace spoutflow {

template <class Real>
KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> csg_union(const SdfHit<Real>& a, const SdfHit<Real>& b) {
  return b.phi < a.phi ? b : a;
}
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> csg_intersection(const SdfHit<Real>& a, const SdfHit<Real>& b) {
  return b.phi > a.phi ? b : a;
}
// A minus B = A intersected with the complement of B (whose SDF is -phi_B, normal -n_B).
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> csg_complement(const SdfHit<Real>& a) { return {-a.phi, -a.n, a.face}; }
template <class Real>
KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> csg_subtraction(const SdfHit<Real>& a, const SdfHit<Real>& b) {
  return csg_intersection(a, csg_complement(b));
}
// Relabel a primitive's face with a wall id from a per-face table.
template <class Real, int N>
KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> with_wall(SdfHit<Real> h, const int (&wall_of_face)[N]) {
  h.face = wall_of_face[h.face];
  return h;
}

}  // namespace spoutflow
