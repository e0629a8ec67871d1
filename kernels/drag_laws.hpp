// drag_laws.hpp: drag laws as small device-callable types. Each returns the relaxation rate
// lambda = f(Re_p) / tau_p [1/s] of  dv/dt = lambda (u - v) + a  (docs/physics.md 3),
// with tau_p = rho_p d^2 / (18 mu) and Re_p = rho_g |u - v| d / mu.
#pragma once
#include "kokkos_compat.hpp"

namespace spoutflow {

template <class Real>
struct Fluid {
  Real density;    // kg/m^3
  Real viscosity;  // Pa s
};

// No drag at all: ballistic particles (lambda = 0). For the analytic bounce and energy tests.
struct DragNone {
  static constexpr const char* name = "none";
  static constexpr bool has_fluid = false;   // no fluid torque on spin either
  template <class Real>
  KOKKOS_INLINE_FUNCTION Real rate(Real /*slip*/, Real /*d*/, Real /*inv_tau_p*/, const Fluid<Real>&) const {
    return Real(0);
  }
};

// Stokes drag, f = 1, valid for Re_p << 1.
struct DragStokes {
  static constexpr const char* name = "stokes";
  static constexpr bool has_fluid = true;
  template <class Real>
  KOKKOS_INLINE_FUNCTION Real rate(Real /*slip*/, Real /*d*/, Real inv_tau_p, const Fluid<Real>&) const {
    return inv_tau_p;
  }
};

// Schiller & Naumann (1933): f = 1 + 0.15 Re^0.687 for Re <= 1000, else C_D = 0.44, f = 0.44 Re / 24.
// The two branches meet within 0.4 % at Re = 1000 (f = 18.26 vs 18.33), as in the original fit.
struct DragSchillerNaumann {
  static constexpr const char* name = "schiller-naumann";
  static constexpr bool has_fluid = true;
  // Re^0.687 as exp(0.687 ln Re): a third of pow's instructions (it is a sixth of a push step),
  // the same value to a few ulp; Re = 0 gives exp(-inf) = 0.
  template <class Real>
  KOKKOS_INLINE_FUNCTION static Real f(Real re) {
    return re <= Real(1000) ? Real(1) + Real(0.15) * kmath::exp(Real(0.687) * kmath::log(re)) : Real(0.44 / 24.0) * re;
  }
  template <class Real>
  KOKKOS_INLINE_FUNCTION Real rate(Real slip, Real d, Real inv_tau_p, const Fluid<Real>& g) const {
    return f(g.density * slip * d / g.viscosity) * inv_tau_p;
  }
};

}  // namespace spoutflow
