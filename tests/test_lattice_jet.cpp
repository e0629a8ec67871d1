// test_lattice_jet.cpp: the free round jet of perf/free_jet.hpp. Its far-field analysis, on an
// analytic self-similar jet, returns the decay constant, virtual origin and spreading rate it
// was built with (and its B_M and entrainment rate, from the Gaussian's integrals); and a laminar lattice jet (both operators) decays, spreads and entrains as
// Schlichting's exact solution says at the lattice's viscosity. The turbulent jet at the
// flagship's Reynolds number against the classical values: perf/validate_lattice.cpp --case jet.
#include <catch2/catch.hpp>

#include "kokkos_compat.hpp"   // defines KOKKOS_ENABLE_CUDA for the guard below

#if !defined(KOKKOS_ENABLE_CUDA)
#include <cmath>
#include <cstdio>

#include "free_jet.hpp"

using namespace spoutflow;

TEST_CASE("jet: the far-field fits return B, x0 and S of an analytic self-similar jet", "[lattice]") {
  // u_z = U_0 B d / (x - x_0) exp(-ln 2 (r / r_1/2)^2), r_1/2 = S (x - x_0), on an 81 x 81 x 120 box
  // with d = 6 cells; its momentum flux is the same on every plane (u_c r_1/2 is constant).
  const double B = 5.8, x0 = -2.0, S = 0.094, d = 6.0, u0 = 0.08;
  const LatticeDims dims{81, 81, 120};   // wide enough for 2.5 r_1/2 (28 cells at the top)
  jet::Means m;
  m.samples = 1;
  m.uz.assign(std::size_t(dims.ncell()), 0.0);
  m.uz2 = m.uz;
  m.rho.assign(m.uz.size(), 1.0);
  for (int k = 0; k < dims.nz; ++k)
    for (int j = 0; j < dims.ny; ++j)
      for (int i = 0; i < dims.nx; ++i) {
        const double x = k + 0.5 - x0 * d, r = std::hypot(i - 40.0, j - 40.0);
        const double u = u0 * B * d / x * std::exp(-std::log(2.0) * std::pow(r / (S * x), 2));
        m.uz[std::size_t(dims.index(i, j, k))] = u;
        m.uz2[std::size_t(dims.index(i, j, k))] = u * u;
      }
  jet::Result r;
  r.p.d = d;
  r.d_eff = d;   // the nominal area below
  r.p.fit_lo = 8;
  r.p.fit_hi = 18;
  jet::planes(m, dims, u0, d, 3.141592653589793 * d * d / 4, r);
  jet::far_field(r);
  std::printf("[lattice] analytic jet: B %.3f (5.8), x0/d %.3f (-2), S %.4f (0.094), M/M0 %.3f-%.3f\n", r.B, r.x0_d, r.S,
              r.momentum_min, r.momentum_max);
  CHECK(r.B == Approx(B).epsilon(1e-6));      // u_c is sampled exactly on the axis
  CHECK(r.x0_d == Approx(x0).margin(1e-6));
  CHECK(r.S == Approx(S).epsilon(0.03));      // r_1/2 from rings 1/2 cell wide, linearly interpolated
  CHECK(r.momentum_max / r.momentum_min < 1.03);
  CHECK(r.axis_intensity == Approx(0.0).margin(1e-6));   // a steady field has no fluctuation
  // The Gaussian's own integrals: Q = u_c pi r_1/2^2 / ln 2 (98.7 % of it within 2.5 r_1/2), so
  // E = 4 B S^2 x 0.987 / ln 2; M = u_c^2 pi r_1/2^2 / (2 ln 2), so the top hat at U_0 carrying M
  // has d_M / d = B S sqrt(2 / ln 2) and B_M = B d / d_M = sqrt(ln 2 / 2) / S.
  const double ln2 = std::log(2.0);
  CHECK(r.entrainment == Approx(4 * B * S * S * (1 - std::pow(2.0, -6.25)) / ln2).epsilon(0.05));
  CHECK(r.B_momentum == Approx(std::sqrt(ln2 / 2) / S).epsilon(0.03));
}

TEST_CASE("jet: a laminar lattice jet (Re 100) has Schlichting's decay, spreading and entrainment, TRT and regularised",
          "[lattice]") {
  // Schlichting's similarity solution at the lattice's viscosity and the jet's own momentum flux:
  // u_c x = 3 K / (8 pi nu), r_1/2 = 5.27 nu x / sqrt(K), Q = 8 pi nu x. No subgrid model
  // (tau = 0.5072), d = 3 cells, 31 x 31 x 48 cells (a narrower box holds the jet's long laminar
  // tail less well: 8 d wide, the entrainment falls 30 % short), about 15 s per operator on 2 threads.
  jet::Params p;
  p.d = 3;
  p.re = 100;
  p.cs = 0;
  p.length_d = 16;
  p.width_d = 10;
  p.spinup = 12;   // the entrained outer flow settles on the viscous time scale: 5 falls 30 % short in E
  p.average = 1;   // the laminar jet is steady
  p.fit_lo = 4;
  p.fit_hi = 10;
  for (const auto op : {LatticeCollision::trt, LatticeCollision::regularized}) {
    p.op = op;
    const jet::Result r = jet::run<double>(p);
    std::printf("[lattice] laminar jet Re 100, d = 3, %s: B %.3f (Schlichting %.3f), S %.4f (%.4f), E %.3f (%.3f), "
                "M/M0 %.3f-%.3f, u'/u_c %.4f, %.1f s\n",
                op == LatticeCollision::trt ? "TRT" : "regularised", r.B, r.laminar_B, r.S, r.laminar_S, r.entrainment,
                r.laminar_entrainment, r.momentum_min, r.momentum_max, r.axis_intensity, r.seconds);
    // measured within 1.7, 5.7 and 1.7 % (TRT's S the farthest): a viscosity 10 % off fails B or E
    CHECK(r.B == Approx(r.laminar_B).epsilon(0.05));
    CHECK(r.S == Approx(r.laminar_S).epsilon(0.08));
    CHECK(r.entrainment == Approx(r.laminar_entrainment).epsilon(0.05));
    CHECK(r.momentum_max / r.momentum_min < 1.06);   // the momentum theorem, in a finite open box
    CHECK(r.axis_intensity < 0.01);                  // steady
  }
}

#endif
