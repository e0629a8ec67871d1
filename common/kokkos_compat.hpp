// kokkos_compat.hpp: every difference between Kokkos 3.4, 4.x and 5.x that spoutflow meets,
// in one place (math namespace, initialization settings, thread-count flag, profiling regions).
#pragma once

#ifdef SPOUTFLOW_HOST_ONLY
// A host-only translation unit: src/scene/scene.cpp in a CUDA build (see src/CMakeLists.txt). It runs
// no kernels, and toml++ 3.3 does not get through nvcc (cudafe++ loses a local alias inside a
// generic lambda, marzer/tomlplusplus#213), so the host compiler builds it without Kokkos, whose
// CUDA headers need nvcc. The device-callable headers it includes become plain inline host code
// with the std:: math that Kokkos' own functions call on the host.
#include <cmath>
#define KOKKOS_INLINE_FUNCTION inline
#define KOKKOS_FORCEINLINE_FUNCTION inline
#define KOKKOS_FUNCTION
namespace spoutflow::kmath {
using std::sqrt; using std::exp; using std::expm1; using std::pow; using std::atan2; using std::cos;
using std::sin; using std::log; using std::isfinite; using std::cbrt; using std::hypot;
template <class T> inline constexpr T min(T a, T b) { return b < a ? b : a; }
template <class T> inline constexpr T max(T a, T b) { return a < b ? b : a; }
template <class T> inline constexpr T abs(T a) { return a < T(0) ? -a : a; }
template <class T> inline constexpr T clamp(T a, T lo, T hi) { return a < lo ? lo : (hi < a ? hi : a); }
}  // namespace spoutflow::kmath
#else  // SPOUTFLOW_HOST_ONLY

#include <Kokkos_Core.hpp>
#include <Kokkos_ScatterView.hpp>
#include <Kokkos_Sort.hpp>   // BinSort (particle_sort.hpp); the same header in 3.4, 4.x and 5.x
#include <string>

#ifndef KOKKOS_VERSION
#error "spoutflow needs Kokkos (KOKKOS_VERSION undefined)"
#endif

namespace spoutflow::kmath {
// 3.4 has only Kokkos::Experimental::{sqrt,exp,...}; 3.7 moved them to Kokkos::; 4.0 dropped
// the Experimental aliases. min/max/abs are written out here: 3.4 has no floating versions.
#if KOKKOS_VERSION >= 30700
using Kokkos::sqrt; using Kokkos::exp; using Kokkos::expm1; using Kokkos::pow;
using Kokkos::atan2; using Kokkos::cos; using Kokkos::sin; using Kokkos::log;
using Kokkos::isfinite; using Kokkos::cbrt; using Kokkos::hypot;
#else
using Kokkos::Experimental::sqrt; using Kokkos::Experimental::exp; using Kokkos::Experimental::expm1;
using Kokkos::Experimental::pow; using Kokkos::Experimental::atan2; using Kokkos::Experimental::cos;
using Kokkos::Experimental::sin; using Kokkos::Experimental::log; using Kokkos::Experimental::isfinite;
using Kokkos::Experimental::cbrt; using Kokkos::Experimental::hypot;
#endif
template <class T> KOKKOS_INLINE_FUNCTION constexpr T min(T a, T b) { return b < a ? b : a; }
template <class T> KOKKOS_INLINE_FUNCTION constexpr T max(T a, T b) { return a < b ? b : a; }
template <class T> KOKKOS_INLINE_FUNCTION constexpr T abs(T a) { return a < T(0) ? -a : a; }
template <class T> KOKKOS_INLINE_FUNCTION constexpr T clamp(T a, T lo, T hi) { return a < lo ? lo : (hi < a ? hi : a); }
}  // namespace spoutflow::kmath

namespace spoutflow::compat {

// ScatterView is still Kokkos::Experimental in 3.4 and 4.x; one alias keeps the move in one place.
template <class... Args>
using ScatterView = Kokkos::Experimental::ScatterView<Args...>;
using Kokkos::Experimental::contribute;

// The command-line flag that sets the host thread count (3.4: --kokkos-threads).
inline std::string num_threads_flag(int n) {
#if KOKKOS_VERSION >= 30700
  return "--kokkos-num-threads=" + std::to_string(n);
#else
  return "--kokkos-threads=" + std::to_string(n);
#endif
}

// The flag that picks the GPU (3.4 to 5.x: --kokkos-device-id; 3.4 also took --kokkos-device).
inline std::string device_id_flag(int id) { return "--kokkos-device-id=" + std::to_string(id); }

// Kokkos 3.4 has no Kokkos::Profiling::ScopedRegion.
class ScopedRegion {
 public:
  explicit ScopedRegion(const std::string& name) { Kokkos::Profiling::pushRegion(name); }
  ~ScopedRegion() { Kokkos::Profiling::popRegion(); }
  ScopedRegion(const ScopedRegion&) = delete;
  ScopedRegion& operator=(const ScopedRegion&) = delete;
};

inline int concurrency() {
#if KOKKOS_VERSION >= 40000
  return Kokkos::DefaultExecutionSpace().concurrency();
#else
  return Kokkos::DefaultExecutionSpace::concurrency();
#endif
}

inline int host_concurrency() {
#if KOKKOS_VERSION >= 40000
  return Kokkos::DefaultHostExecutionSpace().concurrency();
#else
  return Kokkos::DefaultHostExecutionSpace::concurrency();
#endif
}

}  // namespace spoutflow::compat

#endif  // SPOUTFLOW_HOST_ONLY
