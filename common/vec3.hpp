// vec3.hpp: the small device-callable 3-vector every layer uses (geometry, kernels, engine), and pi.
#pragma once
#include "kokkos_compat.hpp"

namespace spoutflow {

namespace detail {   // not spoutflow::pi: code that uses namespace spoutflow keeps its own pi
template <class Real>
KOKKOS_INLINE_FUNCTION constexpr Real pi() { return Real(3.14159265358979323846); }
}  // namespace detail

template <class Real>
struct Vec3 {
  Real x, y, z;
  KOKKOS_INLINE_FUNCTION Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  KOKKOS_INLINE_FUNCTION Vec3 operator-() const { return {-x, -y, -z}; }
  KOKKOS_INLINE_FUNCTION Vec3 operator*(Real s) const { return {x * s, y * s, z * s}; }
  KOKKOS_INLINE_FUNCTION Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  KOKKOS_INLINE_FUNCTION Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
};

template <class Real> KOKKOS_INLINE_FUNCTION Vec3<Real> operator*(Real s, const Vec3<Real>& v) { return v * s; }
template <class Real> KOKKOS_INLINE_FUNCTION Real dot(const Vec3<Real>& a, const Vec3<Real>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class Real> KOKKOS_INLINE_FUNCTION Vec3<Real> cross(const Vec3<Real>& a, const Vec3<Real>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class Real> KOKKOS_INLINE_FUNCTION Real norm(const Vec3<Real>& a) { return kmath::sqrt(dot(a, a)); }

}  // namespace spoutflow
