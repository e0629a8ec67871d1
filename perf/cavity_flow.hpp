// cavity_flow.hpp: the lid-driven square cavity on the D3Q19 solver, against the centreline
// profiles of Ghia, Ghia & Shin (1982, J. Comput. Phys. 48, 387, Tables I and II: u on the
// vertical and v on the horizontal centreline; multigrid vorticity-stream-function solutions of
// the 2-D equations on a 129 x 129 grid). Used by tests/test_lattice_cavity.cpp and by
// perf/validate_lattice.cpp.
//
// The case: N x N cells in x, y with halfway no-slip walls at the lattice faces, one cell
// periodic in z (the flow is 2-D: a spanwise-periodic slab one cell thick admits no 3-D mode),
// the lid y = N moving at +U in x as a moving-wall bounce-back (the inlet link kind, Ladd 1994,
// with c_q . u_w = c_qx U, ramped up from rest). Re = U N / nu. Run to a steady state (max|du|/max|u| over 500 steps
// below tol), then u(x = 1/2, y) and v(x, y = 1/2) are interpolated linearly between cell
// centres (and the walls' own velocities at the faces) at Ghia's stations.
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lattice_case.hpp"
#include "lattice_solver.hpp"

namespace spoutflow {
namespace cavity {

struct GhiaProfile {
  double re;
  std::vector<double> y, u;   // vertical centreline: u / U at y / L
  std::vector<double> x, v;   // horizontal centreline: v / U at x / L
};

// Ghia, Ghia & Shin (1982), Tables I and II (the 17 stations each, walls included).
inline GhiaProfile ghia(double re) {
  const std::vector<double> y = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000,
                                 0.4531, 0.2813, 0.1719, 0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
  const std::vector<double> x = {1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000,
                                 0.2344, 0.2266, 0.1563, 0.0938, 0.0781, 0.0703, 0.0625, 0.0000};
  if (re == 100.0)
    return {re, y,
            {1.00000, 0.84123, 0.78871, 0.73722, 0.68717, 0.23151, 0.00332, -0.13641, -0.20581, -0.21090, -0.15662,
             -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.00000},
            x,
            {0.00000, -0.05906, -0.07391, -0.08864, -0.10313, -0.16914, -0.22445, -0.24533, 0.05454, 0.17527, 0.17507,
             0.16077, 0.12317, 0.10890, 0.10091, 0.09233, 0.00000}};
  if (re == 1000.0)
    return {re, y,
            {1.00000, 0.65928, 0.57492, 0.51117, 0.46604, 0.33304, 0.18719, 0.05702, -0.06080, -0.10648, -0.27805,
             -0.38289, -0.29730, -0.22220, -0.20196, -0.18109, 0.00000},
            x,
            {0.00000, -0.21388, -0.27669, -0.33714, -0.39188, -0.51550, -0.42665, -0.31966, 0.02526, 0.32235, 0.33075,
             0.37095, 0.32627, 0.30353, 0.29012, 0.27485, 0.00000}};
  throw std::invalid_argument("cavity: Ghia's tables here are for Re 100 and 1000, not " + std::to_string(re));
}

struct CavityResult {
  double re = 0, u_lid = 0, tau = 0;
  int n = 0;
  bool converged = false;
  long long steps = 0;
  double seconds = 0;
  std::vector<double> u, v;       // u / U and v / U at Ghia's stations
  double max_error = 0;           // max |computed - Ghia| / U over the interior stations of both profiles
  double rms_error = 0;
};

// Linear interpolation of a centreline sampled at cell centres (i + 1/2)/N, with the wall values
// w0 at 0 and w1 at 1.
inline double interpolate(const std::vector<double>& c, double w0, double w1, double s) {
  const int n = int(c.size());
  const double g = s * n - 0.5;   // in cell-centre units
  if (g <= 0) return w0 + (c[0] - w0) * (s * n) / 0.5;
  if (g >= n - 1) return c[n - 1] + (w1 - c[n - 1]) * (g - (n - 1)) / 0.5;
  const int i = int(std::floor(g));
  return c[i] + (c[i + 1] - c[i]) * (g - i);
}

template <class Exec = Kokkos::DefaultExecutionSpace>
CavityResult run(int n, double re, LatticeCollision op, double u_lid = 0.1, double tol = 1e-7,
                 long long max_steps = 2000000) {
  using Mem = typename Exec::memory_space;
  if (n < 8 || n % 2) throw std::invalid_argument("cavity: N must be even and >= 8");
  LatticeBox box = lattice_case::cube(n, n, 1, false);
  box.periodic[2] = true;
  auto geom = build_lattice_geometry<double, Mem>(lattice_case::AllGas{}, box, LatticeInlet{}, 1.0);
  // The lid: the links of the top row that pull from beyond y = N (c_qy = -1) become moving-wall links.
  lattice_case::set_face_links(geom, [&](int, int j, int, int q, std::uint8_t& kind, double& uw) {
    if (j == n - 1 && d3q19::cy(q) == -1) {
      kind = link_inlet;
      uw = d3q19::cx(q) * u_lid;
    }
  });
  const double nu = u_lid * n / re;
  const LatticeUnits units = lattice_case::unit_lattice(3.0 * nu + 0.5, 0.0, u_lid);
  LatticeOptions opt;
  opt.collision = op;
  opt.interpolated_bounce_back = false;   // the faces are halfway walls; q_w = 1/2 either way
  // The lid accelerates over 10 N steps (about one convective time N / U), gentler on the
  // corners than an impulsive start; the steady state does not depend on the ramp.
  opt.inlet_ramp_steps = 10LL * n;
  // The lid's corners are a pressure singularity (p ~ 1/r in Stokes flow), so the density there
  // departs from 1 more the finer the lattice: |rho - 1| = 0.11 at N = 128, Re 100 (measured).
  // The field check's 0.1 is the flagship's guard against an unstable jet; here 0.25.
  opt.limits.max_density_deviation = 0.25;
  LatticeSolver<double, Exec> s(geom, units, opt);
  CavityResult r;
  r.re = re;
  r.u_lid = u_lid;
  r.tau = units.tau;
  r.n = n;
  const auto t0 = std::chrono::steady_clock::now();
  const LatticeSteadyResult st = s.run_to_steady(500, tol, max_steps);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.converged = st.converged;
  r.steps = st.steps;
  const auto u = s.host_velocity();
  std::vector<double> uc(n), vc(n);
  for (int j = 0; j < n; ++j) uc[j] = 0.5 * (u(geom.dims.index(n / 2 - 1, j, 0), 0) + u(geom.dims.index(n / 2, j, 0), 0)) / u_lid;
  for (int i = 0; i < n; ++i) vc[i] = 0.5 * (u(geom.dims.index(i, n / 2 - 1, 0), 1) + u(geom.dims.index(i, n / 2, 0), 1)) / u_lid;
  const GhiaProfile g = ghia(re);
  double e2 = 0;
  int ne = 0;
  for (std::size_t k = 0; k < g.y.size(); ++k) {
    r.u.push_back(interpolate(uc, 0.0, 1.0, g.y[k]));
    r.v.push_back(interpolate(vc, 0.0, 0.0, g.x[k]));
    if (k == 0 || k + 1 == g.y.size()) continue;   // the walls: boundary values, not results
    for (const double d : {r.u.back() - g.u[k], r.v.back() - g.v[k]}) {
      r.max_error = std::max(r.max_error, std::fabs(d));
      e2 += d * d;
      ++ne;
    }
  }
  r.rms_error = std::sqrt(e2 / ne);
  return r;
}

}  // namespace cavity
}  // namespace spoutflow
