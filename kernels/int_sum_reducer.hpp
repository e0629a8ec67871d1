// int_sum_reducer.hpp: a Kokkos reducer that sums a fixed-size array of 64-bit integers.
// Integer sums are exact and order-free, so tallies (impact counts, fixed-point velocity sums)
// come out bit-identical on 1 or N threads and on any backend (docs/physics.md 8.3).
#pragma once
#include <cstdint>
#include "kokkos_compat.hpp"

namespace spoutflow {

template <int N>
struct IntArray {
  std::int64_t v[N];
};

template <int N, class Space>
struct IntArraySum {
  using reducer = IntArraySum;
  using value_type = IntArray<N>;
  using result_view_type = Kokkos::View<value_type, Space, Kokkos::MemoryUnmanaged>;
  value_type& ref;
  KOKKOS_INLINE_FUNCTION explicit IntArraySum(value_type& r) : ref(r) {}
  KOKKOS_INLINE_FUNCTION void join(value_type& dst, const value_type& src) const {
    for (int i = 0; i < N; ++i) dst.v[i] += src.v[i];
  }
#if KOKKOS_VERSION < 40000
  // Kokkos 3.x joins through volatile references; 4.x removed that path.
  KOKKOS_INLINE_FUNCTION void join(volatile value_type& dst, const volatile value_type& src) const {
    for (int i = 0; i < N; ++i) dst.v[i] = dst.v[i] + src.v[i];
  }
#endif
  KOKKOS_INLINE_FUNCTION void init(value_type& val) const {
    for (int i = 0; i < N; ++i) val.v[i] = 0;
  }
  KOKKOS_INLINE_FUNCTION value_type& reference() const { return ref; }
  KOKKOS_INLINE_FUNCTION result_view_type view() const { return result_view_type(&ref); }
  KOKKOS_INLINE_FUNCTION bool references_scalar() const { return true; }
};

// Fixed-point conversion for exact sums of real values (resolution `unit`).
template <class Real>
KOKKOS_INLINE_FUNCTION std::int64_t to_fixed(Real x, double unit) {
  const double s = double(x) / unit;
  return std::int64_t(s < 0 ? s - 0.5 : s + 0.5);
}

}  // namespace spoutflow
