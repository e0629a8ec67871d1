// free_jet.hpp: a round jet into still gas on the D3Q19 solver: the flagship's nozzle at its
// Reynolds number against the self-similar far field of the turbulent round jet, and a laminar
// jet against Schlichting's exact solution. Used by perf/validate_lattice.cpp (--case jet) and
// tests/test_lattice_jet.cpp.
//
// The classical far field (Hussein, Capp & George 1994, J. Fluid Mech. 258, 31, by LDA): the mean
// centreline velocity decays as U_0 / u_c = (x - x_0) / (B d) with B = 5.8, the half-width
// (u = u_c / 2) grows as r_1/2 = S (x - x_0) with S = 0.094 (other measurements, tabled by Pope
// 2000, Turbulent Flows, Table 5.1, spread B over about 5-6 and S over about 0.086-0.102;
// Panchapakesan & Lumley 1993: 6.06, 0.096), and the volume flux as Q / Q_0 = 0.32 x / d
// (Ricou & Spalding 1961). The axial momentum
// flux, mean plus turbulent plus pressure, stays the nozzle's (no wall, no pressure gradient).
// A laminar jet's far field is Schlichting's (below), fixed by its momentum flux and viscosity.
//
// The case: a W x W x L box of cells (W odd, so the axis is the centre of a column of cells), the
// nozzle a disk of diameter d cells on the bottom face, driven at U_0 (the engine's inlet links,
// c_q . u_w = c_qz U_0, where the link crosses the face inside the disk), the rest of the bottom
// face a no-slip plate, the four sides and the top open (the engine's pressure outlet at
// rho = 1, which lets the entrained gas in). From rest, the nozzle ramped up over 500 steps,
// spun up for `spinup` flow-through times L / U_0, then the mean of u_z, u_z^2 and rho
// accumulated every `sample_every` steps over `average` flow-through times.
#pragma once
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lattice_case.hpp"
#include "lattice_solver.hpp"

namespace spoutflow {
namespace jet {

struct Params {
  double d = 5;                 // nozzle diameter, cells (the flagship: 30 mm at 6.25 mm = 4.8)
  double u0 = 0.08;             // nozzle velocity, lattice units (the flagship's mach_limit)
  double re = 6e4;              // U_0 d / nu (the flagship's nozzle: 30 m/s x 30 mm / 1.5e-5 m^2/s)
  double cs = 0.18;             // Smagorinsky constant (the flagship's)
  LatticeCollision op = LatticeCollision::trt;
  double length_d = 16, width_d = 10;   // box, in nozzle diameters (12 x 12 x 20 changed B by 5-9 %: RESULTS 13)
  double spinup = 8, average = 8;       // flow-through times L / U_0
  int sample_every = 10;
  double fit_lo = 8, fit_hi = 14;       // x / d range of the far-field fits (the top outlet's influence beyond)
};

struct Result {
  Params p;
  int w = 0, l = 0;                       // cells across, cells along
  double tau = 0, d_eff = 0;              // d_eff: diameter of the disk the inlet links deliver U_0 through
  long long steps = 0;
  double seconds = 0;
  // per plane: x / d, u_c / U_0, r_1/2 / d, Q / Q_0, M / M_0, the ambient's u_z / U_0
  std::vector<double> x_d, uc, r_half, flux, momentum, u_ambient;
  std::vector<double> m_mean, m_pressure;   // the parts of M / M_0: sum of <u_z>^2, the pressure term
  std::vector<double> intensity;            // sqrt(<u_z^2> - <u_z>^2) / <u_z> on the axis
  double axis_intensity = 0;                // its mean over the fit range (a turbulent jet's: ~0.25)
  // radial profiles at x / d = 4, 8, 12, 14 (the planes nearest): x / d, then (r / d, u_z / u_c) per ring
  std::vector<double> profile_x;
  std::vector<std::vector<std::pair<double, double>>> profile;
  double B = 0, x0_d = 0, S = 0, entrainment = 0;        // fits over [fit_lo, fit_hi]
  double momentum_min = 0, momentum_max = 0, momentum_mean = 0;   // M / M_0 over the fit range
  // B and the entrainment rate for the jet's own momentum flux M, not the nominal top hat's
  // M_0 = U_0^2 x area (the far field knows only M): U_0 d -> U_0 d_M with d_M = d_eff
  // sqrt(M / M_0), the top hat at U_0 that carries M. The lattice jets carry 0.4-0.9 of M_0.
  double B_momentum = 0, entrainment_momentum = 0;
  double uc_exit = 0;                                    // u_c / U_0 at plane k = d (x = d + 1/2 cells)
  // Schlichting's laminar round jet at the lattice's viscosity nu and the jet's measured momentum
  // flux K (lattice units): B, S and the entrainment rate it predicts, and the viscosity each of
  // the fitted B, S and entrainment rate would imply in a laminar jet, over the lattice's nu.
  double nu = 0, K = 0;
  double laminar_B = 0, laminar_S = 0, laminar_entrainment = 0;
  double nu_ratio_B = 0, nu_ratio_S = 0, nu_ratio_entrainment = 0;
};

// Schlichting's round laminar jet (Schlichting & Gersten, Boundary-Layer Theory, ch. 7; the
// similarity solution of the boundary-layer equations for a point source of kinematic momentum
// flux K = int u^2 dA in fluid of viscosity nu): u = 3 K / (8 pi nu x) / (1 + xi^2 / 4)^2 with
// xi = sqrt(3 K / (16 pi)) r / (nu x). So u_c x = 3 K / (8 pi nu); r_1/2 = 2 sqrt(sqrt(2) - 1)
// sqrt(16 pi / 3) nu x / sqrt(K) = 5.2695 nu x / sqrt(K); and the volume flux Q = 8 pi nu x,
// whatever K. In the nozzle's units: B = u_c x / (U_0 d), S = dr_1/2/dx, E = (dQ/dx) d / Q_0, E
// for the flux within 2.5 r_1/2 as planes() measures it: 1 - 1/(1 + 6.25 (sqrt(2) - 1)) = 72 % of
// the whole (the laminar profile's tail is long; a Gaussian's is 98.7 % there).
struct Laminar {
  double B, S, E;
};
inline Laminar schlichting(double nu, double K, double u0, double d, double area) {
  const double pi = 3.141592653589793;
  return {3.0 * K / (8.0 * pi * nu * u0 * d), 2.0 * std::sqrt(std::sqrt(2.0) - 1.0) * std::sqrt(16.0 * pi / 3.0) * nu / std::sqrt(K),
          8.0 * pi * nu * d / (u0 * area) * (1.0 - 1.0 / (1.0 + 6.25 * (std::sqrt(2.0) - 1.0)))};
}

// Least-squares line y = a + b x over the points with lo <= x <= hi.
inline void fit_line(const std::vector<double>& x, const std::vector<double>& y, double lo, double hi, double& a,
                     double& b) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] >= lo && x[i] <= hi) {
      n += 1; sx += x[i]; sy += y[i]; sxx += x[i] * x[i]; sxy += x[i] * y[i];
    }
  if (n < 2) throw std::invalid_argument("jet: fewer than two planes in the fit range");
  b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  a = (sy - b * sx) / n;
}

// Per-cell time means of the sampled quantities (host).
struct Means {
  std::vector<double> uz, uz2, rho;
  long long samples = 0;
};

template <class Real, class Exec = Kokkos::DefaultExecutionSpace>
void accumulate(const LatticeSolver<Real, Exec>& s, Means& m) {
  const auto u = s.host_velocity();
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.rho);
  for (std::size_t c = 0; c < m.uz.size(); ++c) {
    const double v = double(u(c, 2));
    m.uz[c] += v;
    m.uz2[c] += v * v;
    m.rho[c] += double(r(c));
  }
  ++m.samples;
}

// One plane's azimuthal means of u_z and rho in rings 1/2 cell wide around the axis (i, j) = (a, a).
struct Rings {
  int a = 0;
  std::vector<double> uz, rho, count;
  static int of(int a, int i, int j) { return int(2.0 * std::hypot(double(i - a), double(j - a)) + 0.5); }
  double mean_uz(int b) const { return uz[b] / count[b]; }
};

inline Rings rings(const Means& m, const LatticeDims& dims, int k) {
  Rings g;
  g.a = (dims.nx - 1) / 2;
  const int nbin = dims.nx;   // rings up to radius a, the box's half-width (its corners left out)
  g.uz.assign(nbin, 0.0);
  g.rho = g.count = g.uz;
  const double inv = 1.0 / double(m.samples);
  for (int j = 0; j < dims.ny; ++j)
    for (int i = 0; i < dims.nx; ++i) {
      const int b = Rings::of(g.a, i, j);
      if (b >= nbin) continue;
      const std::size_t c = std::size_t(dims.index(i, j, k));
      g.uz[b] += m.uz[c] * inv;
      g.rho[b] += m.rho[c] * inv;
      g.count[b] += 1;
    }
  return g;
}

// r_1/2 in cells: the first ring whose mean falls below u_c / 2, interpolated linearly from the
// ring inside it (0 when none does).
inline double half_width(const Rings& g, double uc) {
  for (int b = 1; b < int(g.uz.size()); ++b)
    if (g.count[b] > 0 && g.mean_uz(b) < 0.5 * uc) {
      int p = b - 1;
      while (g.count[p] == 0) --p;
      const double up = g.mean_uz(p), ub = g.mean_uz(b);
      return 0.5 * (p + (b - p) * (up - 0.5 * uc) / (up - ub));
    }
  return 0.0;
}

// The far-field quantities of each plane k from the means: u_c on the axis column; r_1/2 from
// the rings; the volume flux of the jet, sum of u_z > 0 within 2.5 r_1/2 (where a Gaussian
// profile has fallen to 1.3 %); the axial momentum flux, sum(<u_z^2> + c_s^2 (rho - rho_inf))
// over the plane, the pressure measured from the ambient's (rho_inf: the mean of the outermost
// rings inside the box, radii a - 1.5 .. a cells, where the jet has not arrived; the momentum
// theorem of a free jet holds for p - p_inf). Also the ambient's own u_z there.
inline void planes(const Means& m, const LatticeDims& dims, double u0, double d, double area, Result& r) {
  const double inv = 1.0 / double(m.samples);
  for (int k = 0; k < dims.nz; ++k) {
    auto cell = [&](int i, int j) { return std::size_t(dims.index(i, j, k)); };
    const Rings g = rings(m, dims, k);
    const int a = g.a;
    const double uc = g.mean_uz(0), uc2 = m.uz2[cell(a, a)] * inv;
    const double rh = half_width(g, uc);
    double rho_inf = 0, u_inf = 0, n_inf = 0;
    for (int b = 2 * a - 3; b <= 2 * a; ++b) {
      rho_inf += g.rho[b]; u_inf += g.uz[b]; n_inf += g.count[b];
    }
    rho_inf /= n_inf;
    double flux = 0, mom = 0, pres = 0, mean = 0;
    const int jet_ring = rh > 0 ? int(2.0 * 2.5 * rh) : dims.nx;
    for (int j = 0; j < dims.ny; ++j)
      for (int i = 0; i < dims.nx; ++i) {
        const std::size_t c = cell(i, j);
        const double uz = m.uz[c] * inv, p = (m.rho[c] * inv - rho_inf) / 3.0;
        if (uz > 0 && Rings::of(a, i, j) <= jet_ring) flux += uz;
        mom += m.uz2[c] * inv + p;
        pres += p;
        mean += uz * uz;
      }
    for (const double xp : {4.0, 8.0, 12.0, 14.0})
      if (k == int(std::lround(xp * d - 0.5))) {
        r.profile_x.push_back((k + 0.5) / d);
        r.profile.emplace_back();
        for (int b = 0; b < int(g.uz.size()); ++b)
          if (g.count[b] > 0) r.profile.back().push_back({0.5 * b / d, g.mean_uz(b) / uc});
      }
    const double m0 = u0 * u0 * area;
    r.x_d.push_back((k + 0.5) / d);
    r.uc.push_back(uc / u0);
    r.intensity.push_back(std::sqrt(std::max(0.0, uc2 - uc * uc)) / uc);
    r.r_half.push_back(rh / d);
    r.flux.push_back(flux / (u0 * area));
    r.momentum.push_back(mom / m0);
    r.m_pressure.push_back(pres / m0);
    r.m_mean.push_back(mean / m0);
    r.u_ambient.push_back(u_inf / n_inf / u0);
  }
}

// The far-field fits over x / d in [fit_lo, fit_hi]: B and x_0 from U_0 / u_c = (x/d - x_0/d) / B,
// S from r_1/2, the entrainment rate from Q, M's range and mean, the mean axis intensity.
inline void far_field(Result& r) {
  std::vector<double> inv_uc(r.uc.size());
  for (std::size_t k = 0; k < r.uc.size(); ++k) inv_uc[k] = 1.0 / r.uc[k];
  double i0, slope;
  fit_line(r.x_d, inv_uc, r.p.fit_lo, r.p.fit_hi, i0, slope);   // U_0 / u_c = (x/d - x0/d) / B
  r.B = 1.0 / slope;
  r.x0_d = -i0 * r.B;
  double h0;
  fit_line(r.x_d, r.r_half, r.p.fit_lo, r.p.fit_hi, h0, r.S);
  double q0;
  fit_line(r.x_d, r.flux, r.p.fit_lo, r.p.fit_hi, q0, r.entrainment);
  r.momentum_min = 1e30;
  r.momentum_max = -1e30;
  int n_fit = 0;
  for (std::size_t k = 0; k < r.x_d.size(); ++k) {
    if (r.x_d[k] < r.p.fit_lo || r.x_d[k] > r.p.fit_hi) continue;
    r.momentum_min = std::min(r.momentum_min, r.momentum[k]);
    r.momentum_max = std::max(r.momentum_max, r.momentum[k]);
    r.momentum_mean += r.momentum[k];
    r.axis_intensity += r.intensity[k];
    ++n_fit;
  }
  r.momentum_mean /= n_fit;
  r.axis_intensity /= n_fit;
  // B = u_c (x - x0) / (U_0 d) -> u_c (x - x0) / (U_0 d_M); E = (dQ/dx) d / (U_0 area) -> (dQ/dx) d_M /
  // (U_0 pi d_M^2 / 4), with area = pi d_eff^2 / 4 and d_M = d_eff sqrt(M / M_0)
  const double d_m = r.d_eff * std::sqrt(r.momentum_mean);
  r.B_momentum = r.B * r.p.d / d_m;
  r.entrainment_momentum = r.entrainment * r.d_eff * r.d_eff / (r.p.d * d_m);
}

// Schlichting's jet at the lattice's nu and the measured K = (M / M_0) U_0^2 area, and the
// viscosities the fitted far field implies (each prediction is proportional to nu or 1 / nu).
inline void laminar_comparison(Result& r, double nu, double u0, double d, double area) {
  r.nu = nu;
  r.K = r.momentum_mean * u0 * u0 * area;
  const Laminar lam = schlichting(nu, r.K, u0, d, area);
  r.laminar_B = lam.B;
  r.laminar_S = lam.S;
  r.laminar_entrainment = lam.E;
  r.nu_ratio_B = lam.B / r.B;
  r.nu_ratio_S = r.S / lam.S;
  r.nu_ratio_entrainment = r.entrainment / lam.E;
}

template <class Real, class Exec = Kokkos::DefaultExecutionSpace>
Result run(const Params& p) {
  using Mem = typename Exec::memory_space;
  Result r;
  r.p = p;
  r.w = 2 * int(std::lround(0.5 * p.width_d * p.d)) + 1;
  r.l = int(std::lround(p.length_d * p.d));
  const int w = r.w, l = r.l, a = (w - 1) / 2;
  auto geom = build_lattice_geometry<Real, Mem>(lattice_case::AllGas{}, lattice_case::cube(w, w, l, false),
                                                 LatticeInlet{}, 1.0);
  double area = 0;   // sum of 6 w_q c_qz over the inlet links: the area that delivers U_0 (as the engine's)
  lattice_case::set_face_links(geom, [&](int i, int j, int k, int q, std::uint8_t& kind, double& uw) {
    if (k == 0 && d3q19::cz(q) == 1) {   // pulls from below the bottom face
      const double x = i + 0.5 - 0.5 * d3q19::cx(q) - (a + 0.5), y = j + 0.5 - 0.5 * d3q19::cy(q) - (a + 0.5);
      if (std::hypot(x, y) < 0.5 * p.d) {
        kind = link_inlet;
        uw = p.u0;
        area += 6.0 * d3q19::w<double>(q);
      }
      return;
    }
    kind = link_outlet;   // the sides and the top
  });
  r.d_eff = std::sqrt(4.0 * area / 3.141592653589793);
  const double nu = p.u0 * p.d / p.re;
  r.tau = 3.0 * nu + 0.5;
  LatticeOptions opt;
  opt.collision = p.op;
  opt.interpolated_bounce_back = false;   // the faces are halfway walls
  opt.inlet_ramp_steps = 500;
  LatticeSolver<Real, Exec> s(geom, lattice_case::unit_lattice(r.tau, p.cs, p.u0), opt);
  const long long through = (long long)std::ceil(l / p.u0);
  const long long spin = (long long)std::ceil(p.spinup * through), avg = (long long)std::ceil(p.average * through);
  const auto t0 = std::chrono::steady_clock::now();
  for (long long n = 0; n < spin; n += 500) {   // the field check every 500 steps (throws LatticeFieldError)
    s.step(std::min<long long>(500, spin - n));
    s.check();
  }
  Means m;
  m.uz.assign(std::size_t(w) * w * l, 0.0);
  m.uz2 = m.rho = m.uz;
  for (long long n = 0; n < avg; n += p.sample_every) {
    s.step(p.sample_every);
    if ((n / p.sample_every) % 50 == 0) s.check();
    accumulate(s, m);
  }
  r.steps = spin + avg;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  planes(m, geom.dims, p.u0, p.d, area, r);
  far_field(r);
  laminar_comparison(r, nu, p.u0, p.d, area);
  r.uc_exit = r.uc[std::min<std::size_t>(r.uc.size() - 1, std::size_t(p.d))];
  return r;
}

}  // namespace jet
}  // namespace spoutflow
