// lattice_units.hpp: the host-side map between physical (SI) and lattice units of the gas
// lattice, and the refusals of setups that would be unstable or would not fit (docs/physics.md 5.6).
//
// Lattice units: length dx, time dt, mass rho_gas dx^3 (lattice density 1 = rho_gas).
//   dt    = u_lb_max dx / u_max            (the largest inlet velocity sits at the Mach limit)
//   nu_lb = nu dt / dx^2,  tau = 3 nu_lb + 1/2                 (c_s^2 = 1/3)
//   velocity: u_lb = u dt / dx;  force density: F_lb = f dt^2 / (rho dx)  (f in N/m^3);
//   a point force F (N) spread over cells: sum of F_lb = F dt^2 / (rho dx^4).
// Why these limits: the LBM reproduces Navier-Stokes with an O(Ma^2) compressibility error and
// goes unstable as u_lb approaches c_s = 0.577; u_lb <= 0.1 (Ma 0.17) is the usual accuracy
// limit and 0.3 an absolute cap here. BGK/TRT lose stability as tau -> 1/2 once the grid
// Reynolds number u_lb/nu_lb is large; without a subgrid model we refuse tau - 1/2 below
// `min_tau_margin` (default 0.005, i.e. nu_lb >= 1.7e-3: with u_lb = 0.1 a grid Reynolds number
// <= 60, where TRT with Lambda = 3/16 still runs; Krueger et al. 2017, The Lattice Boltzmann
// Method, discusses the same bound for BGK).
#pragma once
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "kokkos_compat.hpp"

namespace spoutflow {

// A lattice setup that must not start; the message names the limit, the value, the allowed
// range and the remedy.
struct LatticeSetupError : std::runtime_error {
  using std::runtime_error::runtime_error;
  // > 0 for the refusal of a tau too near 1/2 without a subgrid model: the largest dx (m) that
  // passes, so that a caller can say it in its own terms (the scene: cells across the vessel).
  double refine_to_dx = 0.0;
};
// A field that went bad during a run; the message names the step and the offending quantity.
struct LatticeFieldError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct LatticeUnitsInput {          // SI
  double dx = 0.0;                  // m; or 0 and cells_across > 0
  int cells_across = 0;             // cells across `length_across` (used when dx == 0)
  double length_across = 0.0;       // m (e.g. the vessel diameter)
  double rho = 1.205;               // kg/m^3
  double mu = 1.81e-5;              // Pa s
  double u_max = 0.0;               // m/s, the largest inlet velocity (> 0)
  double u_lb_max = 0.1;            // Mach limit in lattice velocity units (<= 0.3)
  double dt = 0.0;                  // s; > 0 overrides the Mach-limit choice (then checked)
  double smagorinsky = 0.1;         // C_s; 0: no subgrid model
  double min_tau_margin = 0.005;    // tau - 1/2 must be >= this when smagorinsky == 0
  double ref_length = 0.0;          // m, for the reported Reynolds number (e.g. nozzle diameter)
};

struct LatticeUnits {
  double dx = 0, dt = 0, rho = 0, nu = 0;   // SI
  double nu_lb = 0, tau = 0, u_lb_max = 0;  // lattice
  double mach = 0;                          // u_lb_max / c_s
  double smagorinsky = 0;
  double reynolds = 0;                      // u_max ref_length / nu (0 when no ref_length)
  double grid_reynolds = 0;                 // u_lb_max / nu_lb: Reynolds number of one cell

  double velocity_to_lattice() const { return dt / dx; }       // u_lb = u * this
  double velocity_to_physical() const { return dx / dt; }
  double point_force_to_lattice() const { return dt * dt / (rho * dx * dx * dx * dx); }   // N -> lattice
  double momentum_to_physical() const { return rho * dx * dx * dx * dx / dt; }          // lattice -> kg m/s
  double density_to_physical() const { return rho; }
  std::string describe() const {
    std::ostringstream s;
    s << "dx = " << dx << " m, dt = " << dt << " s, tau = " << tau << ", nu_lb = " << nu_lb
      << ", u_lb_max = " << u_lb_max << " (Mach " << mach << "), grid Re = " << grid_reynolds;
    if (reynolds > 0) s << ", Re = " << reynolds;
    s << ", Smagorinsky C_s = " << smagorinsky;
    return s.str();
  }
};

// Physical -> lattice units with the stability refusals (throws LatticeSetupError).
inline LatticeUnits make_lattice_units(const LatticeUnitsInput& in) {
  auto fail = [](const std::string& m) { throw LatticeSetupError("lattice setup: " + m); };
  std::ostringstream m;
  double dx = in.dx;
  if (!(dx > 0.0)) {
    if (in.cells_across > 0 && in.length_across > 0.0) dx = in.length_across / in.cells_across;
    else fail("dx = " + std::to_string(in.dx) + " m: must be > 0 (or give cells_across > 0 and length_across > 0)");
  }
  if (!(in.rho > 0.0) || !(in.mu > 0.0))
    fail("gas density and viscosity must be > 0 (rho = " + std::to_string(in.rho) + " kg/m^3, mu = " +
         std::to_string(in.mu) + " Pa s)");
  if (!(in.u_max > 0.0)) fail("largest inlet velocity u_max = " + std::to_string(in.u_max) + " m/s: must be > 0");
  if (!(in.u_lb_max > 0.0) || in.u_lb_max > 0.3) {
    m << "Mach limit u_lb_max = " << in.u_lb_max << ": must be in (0, 0.3] (lattice velocity; 0.1 is the accuracy "
      << "limit, above 0.3 the lattice is unstable); lower it";
    fail(m.str());
  }
  if (!(in.smagorinsky >= 0.0) || in.smagorinsky > 0.5) {
    m << "smagorinsky C_s = " << in.smagorinsky << ": must be in [0, 0.5] (0.1 to 0.2 is usual)";
    fail(m.str());
  }
  LatticeUnits u;
  u.dx = dx;
  u.rho = in.rho;
  u.nu = in.mu / in.rho;
  u.smagorinsky = in.smagorinsky;
  u.dt = in.dt > 0.0 ? in.dt : in.u_lb_max * dx / in.u_max;
  u.u_lb_max = in.u_max * u.dt / dx;
  if (u.u_lb_max > in.u_lb_max * (1.0 + 1e-12)) {
    m << "lattice velocity u_lb = " << u.u_lb_max << " (u_max = " << in.u_max << " m/s, dt = " << u.dt
      << " s, dx = " << dx << " m) exceeds the Mach limit " << in.u_lb_max << "; allowed u_lb <= " << in.u_lb_max
      << ": reduce dt to <= " << in.u_lb_max * dx / in.u_max << " s or leave dt unset";
    fail(m.str());
  }
  u.nu_lb = u.nu * u.dt / (dx * dx);
  u.tau = 3.0 * u.nu_lb + 0.5;
  u.mach = u.u_lb_max / std::sqrt(1.0 / 3.0);
  u.grid_reynolds = u.u_lb_max / u.nu_lb;
  u.reynolds = in.ref_length > 0.0 ? in.u_max * in.ref_length / u.nu : 0.0;
  if (in.smagorinsky == 0.0 && u.tau - 0.5 < in.min_tau_margin) {
    // tau - 1/2 = 3 nu_lb = 3 nu dt / dx^2, and dt = u_lb dx / u_max at the lattice velocity u_lb:
    // tau - 1/2 = 3 nu u_lb / (u_max dx). It grows as dx shrinks, so a FINER lattice is the
    // remedy: at this u_lb the margin holds for dx <= 3 nu u_lb / (u_max margin).
    const double dx_max = 3.0 * u.nu * u.u_lb_max / (in.u_max * in.min_tau_margin);
    m << "tau = " << u.tau << " is within " << in.min_tau_margin << " of 1/2 without a subgrid model (tau - 1/2 = "
      << u.tau - 0.5 << ", allowed >= " << in.min_tau_margin << "; nu_lb = " << u.nu_lb << ", grid Re = "
      << u.grid_reynolds << "): unstable. Set smagorinsky > 0 (e.g. 0.1), or refine the lattice to dx <= " << dx_max
      << " m (it is " << dx << " m; tau - 1/2 = 3 nu u_lb / (u_max dx) grows as dx shrinks)";
    LatticeSetupError e("lattice setup: " + m.str());
    e.refine_to_dx = dx_max;
    throw e;
  }
  if (!(u.tau > 0.5)) {
    m << "tau = " << u.tau << ": must be > 1/2";
    fail(m.str());
  }
  return u;
}

// Refuse a lattice whose memory exceeds the available bytes.
inline void check_lattice_memory(std::int64_t ncell, double bytes_per_cell, double extra_bytes, double available_bytes) {
  const double need = double(ncell) * bytes_per_cell + extra_bytes;
  if (need > available_bytes) {
    std::ostringstream m;
    m << "lattice setup: memory " << need / 1048576.0 << " MiB (" << ncell << " cells x " << bytes_per_cell
      << " B/cell + " << extra_bytes / 1048576.0 << " MiB wall links) exceeds the available " << available_bytes / 1048576.0
      << " MiB; coarsen the lattice (memory falls as dx^-3) or use float";
    throw LatticeSetupError(m.str());
  }
}

// Runtime field check (docs/physics.md 5.6): every fluid cell finite, |u| / c_s <= max_mach,
// |rho - 1| <= max_density_deviation.
struct LatticeFieldLimits {
  double max_mach = 0.5;                 // u/c_s (u_lb = 0.29)
  double max_density_deviation = 0.1;
};
struct LatticeFieldStats {
  double max_mach = 0, max_density_deviation = 0;
  long long nonfinite = 0;
};

template <class Real, class Exec, class Mem>
LatticeFieldStats lattice_field_stats(const Exec& exec, const Kokkos::View<const std::uint8_t*, Mem>& flags,
                                      const Kokkos::View<Real*, Mem>& rho,
                                      const Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>& u, int lo = 0, int hi = -1) {
  const int n = hi < 0 ? int(flags.extent(0)) : hi;   // cells lo .. n - 1
  double umax = 0.0, dmax = 0.0;   // max reductions: order-independent, deterministic
  long long bad = 0;
  auto k_u = KOKKOS_LAMBDA(const int c, double& m) {
    if (flags(c) == 0) return;
    const double uu = double(u(c, 0)) * u(c, 0) + double(u(c, 1)) * u(c, 1) + double(u(c, 2)) * u(c, 2);
    if (uu > m) m = uu;
  };
  Kokkos::parallel_reduce("spoutflow::lattice::field_umax", Kokkos::RangePolicy<Exec>(exec, lo, n), k_u,
                          Kokkos::Max<double>(umax));
  auto k_r = KOKKOS_LAMBDA(const int c, double& m) {
    if (flags(c) == 0) return;
    const double d = kmath::abs(double(rho(c)) - 1.0);
    if (d > m) m = d;
  };
  Kokkos::parallel_reduce("spoutflow::lattice::field_drho", Kokkos::RangePolicy<Exec>(exec, lo, n), k_r,
                          Kokkos::Max<double>(dmax));
  auto k_nan = KOKKOS_LAMBDA(const int c, long long& cnt) {
    if (flags(c) == 0) return;
    const bool ok = kmath::isfinite(rho(c)) && kmath::isfinite(u(c, 0)) && kmath::isfinite(u(c, 1)) &&
                    kmath::isfinite(u(c, 2));
    if (!ok) ++cnt;
  };
  Kokkos::parallel_reduce("spoutflow::lattice::field_nonfinite", Kokkos::RangePolicy<Exec>(exec, lo, n), k_nan, bad);
  LatticeFieldStats s;
  s.max_mach = std::sqrt(umax) / std::sqrt(1.0 / 3.0);
  s.max_density_deviation = dmax;
  s.nonfinite = bad;
  return s;
}

// Throws LatticeFieldError naming the step when the field's stats show it not finite or
// breaking a limit; returns them otherwise.
inline LatticeFieldStats check_lattice_field(const LatticeFieldStats& s, long long step, const LatticeFieldLimits& lim) {
  std::ostringstream m;
  if (s.nonfinite > 0) {
    m << "lattice field at step " << step << ": " << s.nonfinite << " cells with a non-finite density or velocity "
      << "(the lattice went unstable; raise smagorinsky, lower the Mach limit or coarsen the lattice)";
  } else if (!(s.max_mach <= lim.max_mach)) {   // NaN-safe comparison
    m << "lattice field at step " << step << ": max Mach " << s.max_mach << " exceeds the limit " << lim.max_mach
      << " (allowed <= " << lim.max_mach << "); lower the Mach limit (u_lb_max) of the setup";
  } else if (!(s.max_density_deviation <= lim.max_density_deviation)) {
    m << "lattice field at step " << step << ": max density deviation |rho - 1| = " << s.max_density_deviation
      << " exceeds the limit " << lim.max_density_deviation << "; lower the Mach limit or ramp the inlets up";
  } else {
    return s;
  }
  throw LatticeFieldError(m.str());
}
template <class Real, class Exec, class Mem>
LatticeFieldStats check_lattice_field(const Exec& exec, const Kokkos::View<const std::uint8_t*, Mem>& flags,
                                      const Kokkos::View<Real*, Mem>& rho,
                                      const Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>& u, long long step,
                                      const LatticeFieldLimits& lim = {}) {
  return check_lattice_field(lattice_field_stats<Real>(exec, flags, rho, u), step, lim);
}

}  // namespace spoutflow
