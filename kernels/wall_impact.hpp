// wall_impact.hpp: what a wall does to a particle that hits it. The fixed-coefficient model
// (PHYSICS 2.1, the "reflect" condition):  v' = -e_n (v.n) n + e_t (v - (v.n) n), per wall id.
#pragma once
#include "spout_bed.hpp"

namespace spoutflow {

template <class Real>
struct FixedRestitution {
  static constexpr const char* name = "fixed";
  Real e_n[num_walls];
  Real e_t[num_walls];
  // v: incident velocity (v.n < 0), n: unit normal into the gas.
  KOKKOS_INLINE_FUNCTION Vec3<Real> rebound(const Vec3<Real>& v, const Vec3<Real>& n, int wall) const {
    const Real vn = dot(v, n);
    const Vec3<Real> vt = v - n * vn;
    return vt * e_t[wall] - n * (e_n[wall] * vn);
  }
};

}  // namespace spoutflow
