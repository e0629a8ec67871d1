// test_lattice.cpp: the D3Q19 TRT lattice gas against independent references: Poiseuille flow
// in a circular pipe (analytic parabola, observed convergence order with interpolated and with
// simple bounce-back), invariants (mass in a closed box, a uniform flow in a periodic box, the
// momentum balance of deposited forces), link detection across a wall thinner than a cell,
// the flagship jet (stable with Smagorinsky, refused without), determinism (Serial vs OpenMP,
// bitwise), the unit refusals, and the particle-side sampler (linear fields exact, no leak of
// solid cells).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "gas_lattice.hpp"
#include "lattice_coupling.hpp"
#include "lattice_harness.hpp"
#include "lattice_solver.hpp"
#include "spout_bed.hpp"

// These tests drive the lattice on the host backends (Serial for the small lattices, OpenMP,
// and Serial against OpenMP for determinism) with host-side geometry; a CUDA build (which has no
// GPU to run them here) compiles the lattice kernels through the engine and spoutflow_bench_lattice.
#if !defined(KOKKOS_ENABLE_CUDA)

using namespace spoutflow;

namespace {

using Mem = Kokkos::DefaultExecutionSpace::memory_space;

// Gas inside a circular pipe of radius R about the axis (cx, cy) along z.
struct PipeSdf {
  double R, cx, cy;
  KOKKOS_INLINE_FUNCTION SdfHit<double> query(const Vec3<double>& p) const {
    const double x = p.x - cx, y = p.y - cy, r = std::sqrt(x * x + y * y);
    return {R - r, r > 0 ? Vec3<double>{-x / r, -y / r, 0} : Vec3<double>{1, 0, 0}, wall_vessel};
  }
};
// A solid slab |x - x0| < t/2 (a wall thinner than a cell), gas elsewhere.
struct SlabSdf {
  double x0, t;
  KOKKOS_INLINE_FUNCTION SdfHit<double> query(const Vec3<double>& p) const {
    const double s = p.x >= x0 ? 1.0 : -1.0;
    return {std::fabs(p.x - x0) - 0.5 * t, {s, 0, 0}, wall_tube_outer};
  }
};

using test::AllGas;
using test::cube;
using test::unit_lattice;

// A random state near rest (density 1 +- 1 %, |u_k| <= 0.05) at equilibrium: a start whose
// mass and momentum are not special, for the conservation tests.
template <class Solver>
void random_equilibrium(Solver& s, unsigned seed) {
  auto u = Kokkos::create_mirror_view(s.u);
  auto r = Kokkos::create_mirror_view(s.rho);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (std::size_t c = 0; c < u.extent(0); ++c) {
    r(c) = 1.0 + 0.01 * d(rng);
    for (int k = 0; k < 3; ++k) u(c, k) = 0.05 * d(rng);
  }
  Kokkos::deep_copy(s.u, u);
  Kokkos::deep_copy(s.rho, r);
  s.set_equilibrium();
}
template <class Solver>
long double total_mass(const Solver& s) {
  auto f = s.host_populations();
  auto fl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.geom.flags);
  long double m = 0;
  for (std::size_t c = 0; c < f.extent(0); ++c)
    if (fl(c) != lattice_solid)
      for (int q = 0; q < d3q19::Q; ++q) m += f(c, q);
  return m;
}
template <class Solver>
void total_momentum(const Solver& s, long double (&p)[3]) {
  auto f = s.host_populations();
  p[0] = p[1] = p[2] = 0;
  for (std::size_t c = 0; c < f.extent(0); ++c)
    for (int q = 0; q < d3q19::Q; ++q) {
      p[0] += f(c, q) * d3q19::cx(q);
      p[1] += f(c, q) * d3q19::cy(q);
      p[2] += f(c, q) * d3q19::cz(q);
    }
}

// Poiseuille in a pipe of radius R cells: relative L2 error of u_z against F (R^2 - r^2)/(4 rho nu).
double poiseuille_error(int R, bool interpolated, long long& steps, LatticeCollision op = LatticeCollision::trt) {
  const double tau = 0.9, nu = (tau - 0.5) / 3.0;
  const int n = 2 * R + 2, nz = 4;
  // Axis off the cell lattice (0.3, 0.2 cell from a corner) so the wall cuts links at many q_w.
  const double cx = 0.5 * n + 0.3, cy = 0.5 * n + 0.2;
  LatticeBox box = cube(n, n, nz, false);
  box.periodic[2] = true;
  const PipeSdf sdf{double(R), cx, cy};
  auto geom = build_lattice_geometry<double, Mem>(sdf, box, LatticeInlet{}, 1.0);
  LatticeOptions opt;
  opt.interpolated_bounce_back = interpolated;
  opt.collision = op;
  // Serial: these lattices have 100 to 4600 cells, where an OpenMP fork/join per kernel costs
  // more than the work (and spins badly on a loaded machine). Serial == OpenMP is tested below.
  LatticeSolver<double, Kokkos::Serial> s(geom, unit_lattice(tau), opt);
  const double umax = 0.02, F = umax * 4.0 * nu / (double(R) * R);
  {
    auto fh = Kokkos::create_mirror_view(s.force);
    for (std::size_t c = 0; c < fh.extent(0); ++c) { fh(c, 0) = 0; fh(c, 1) = 0; fh(c, 2) = F; }
    Kokkos::deep_copy(s.force, fh);
  }
  s.set_forcing(true);
  const auto res = s.run_to_steady(200, 1e-9, 60000);
  steps = res.steps;
  INFO("R = " << R << (interpolated ? " Bouzidi" : " simple BB") << ": residual " << res.residual << " after " << res.steps << " steps");
  REQUIRE(res.converged);
  auto u = s.host_velocity();
  auto fl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.geom.flags);
  double e2 = 0, a2 = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int c = s.geom.dims.index(i, j, k);
        if (fl(c) == lattice_solid) continue;
        const double x = i + 0.5 - cx, y = j + 0.5 - cy;
        const double ua = F * (double(R) * R - x * x - y * y) / (4.0 * nu);
        e2 += (u(c, 2) - ua) * (u(c, 2) - ua);
        a2 += ua * ua;
        CHECK(std::fabs(u(c, 0)) < 1e-3 * umax);
      }
  return std::sqrt(e2 / a2);
}

}  // namespace

TEST_CASE("lattice: Poiseuille pipe flow converges at second order with interpolated bounce-back", "[lattice]") {
  const int Rs[3] = {4, 8, 16};
  double eb[3], es[3];
  long long steps;
  for (int r = 0; r < 3; ++r) {
    eb[r] = poiseuille_error(Rs[r], true, steps);
    es[r] = poiseuille_error(Rs[r], false, steps);
    std::printf("[lattice] Poiseuille R = %2d: L2 error Bouzidi %.3e, simple BB %.3e (%lld steps)\n", Rs[r], eb[r],
                es[r], steps);
  }
  const double pb1 = std::log2(eb[0] / eb[1]), pb2 = std::log2(eb[1] / eb[2]);
  const double ps1 = std::log2(es[0] / es[1]), ps2 = std::log2(es[1] / es[2]);
  std::printf("[lattice] observed order: Bouzidi %.2f, %.2f; simple BB %.2f, %.2f\n", pb1, pb2, ps1, ps2);
  const double pb = std::log(eb[0] / eb[2]) / std::log(4.0);
  CHECK(pb > 1.7);
  CHECK(pb < 2.6);
  CHECK(eb[2] < 2e-3);
  CHECK(eb[2] < es[2]);   // the interpolated wall is the more accurate one at the finest lattice
}

// The regularised operator (BGK's moments up to second order, its own above) with interpolated
// bounce-back: the error must still fall at second order (its wall slip differs from both BGK's
// and TRT's, which the magic parameter removes; a slip of O(dx^2) keeps the order).
TEST_CASE("lattice: Poiseuille pipe flow with the regularised operator converges at second order", "[lattice]") {
  const int Rs[3] = {4, 8, 16};
  double e[3];
  long long steps;
  for (int r = 0; r < 3; ++r) {
    e[r] = poiseuille_error(Rs[r], true, steps, LatticeCollision::regularized);
    std::printf("[lattice] Poiseuille regularised R = %2d: L2 error %.3e (%lld steps)\n", Rs[r], e[r], steps);
  }
  const double p = std::log(e[0] / e[2]) / std::log(4.0);
  std::printf("[lattice] regularised observed order %.2f\n", p);
  CHECK(p > 1.7);
  CHECK(p < 2.6);
  CHECK(e[2] < 3e-3);
}

TEST_CASE("lattice: mass is conserved in a closed box with Smagorinsky", "[lattice]") {
  auto geom = build_lattice_geometry<double, Mem>(AllGas{}, cube(12, 10, 8, false), LatticeInlet{}, 1.0);
  CHECK(geom.n_links[link_noslip] > 0);
  LatticeSolver<double, Kokkos::Serial> s(geom, unit_lattice(0.52, 0.15));   // tiny lattice: see Poiseuille
  random_equilibrium(s, 7);
  const long double m0 = total_mass(s);
  s.step(500);
  const long double m1 = total_mass(s);
  CHECK(double(std::fabs(m1 - m0) / m0) < 1e-13);
  CHECK(s.check().nonfinite == 0);
}

TEST_CASE("lattice: mass is conserved in a closed off-axis pipe, where the curved wall cuts links at q other than 1/2", "[lattice]") {
  // The box above has halfway walls only (q = 1/2), where interpolated bounce-back adds no mass.
  // Here a pipe of radius 4.6 cells about an axis 0.3, 0.2 cells off the cell lattice, closed at
  // both ends (non-periodic box): its wall cuts links at many q_w. Without the mass correction of
  // interpolated bounce-back the relative drift is ~1e-4 over these steps; with it, round-off.
  const int n = 12, nz = 6;
  auto geom = build_lattice_geometry<double, Mem>(PipeSdf{4.6, 0.5 * n + 0.3, 0.5 * n + 0.2}, cube(n, n, nz, false),
                                                  LatticeInlet{}, 1.0);
  REQUIRE(geom.n_links[link_noslip] > 0);
  {   // the wall does cut links away from 1/2 (else this test would repeat the box's)
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.bnd_kind);
    auto qw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.bnd_q);
    int off_half = 0;
    for (int b = 0; b < geom.n_boundary; ++b)
      for (int q = 1; q < d3q19::Q; ++q) off_half += kind(b, q) == link_noslip && std::fabs(qw(b, q) - 0.5) > 0.05;
    CHECK(off_half > 100);
  }
  LatticeSolver<double, Kokkos::Serial> s(geom, unit_lattice(0.52, 0.15));   // tiny lattice: see Poiseuille
  random_equilibrium(s, 8);
  const long double m0 = total_mass(s);
  s.step(500);
  const long double m1 = total_mass(s);
  const double drift = double(std::fabs(m1 - m0) / m0);
  std::printf("[lattice] closed off-axis pipe: relative mass drift %.2e over 500 steps\n", drift);
  CHECK(drift < 1e-12);
  CHECK(s.check().nonfinite == 0);
}

TEST_CASE("lattice: a uniform flow stays uniform in a periodic box", "[lattice]") {
  auto geom = build_lattice_geometry<double, Mem>(AllGas{}, cube(7, 6, 5, true), LatticeInlet{}, 1.0);
  CHECK(geom.n_links[link_noslip] == 0);
  LatticeSolver<double, Kokkos::Serial> s(geom, unit_lattice(0.6, 0.1));   // tiny lattice: see Poiseuille
  const double u0[3] = {0.05, -0.03, 0.02};
  s.set_uniform(1.0, u0[0], u0[1], u0[2]);
  s.step(200);
  auto u = s.host_velocity();
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.rho);
  double du = 0, dr = 0;
  for (std::size_t c = 0; c < u.extent(0); ++c) {
    for (int k = 0; k < 3; ++k) du = std::fmax(du, std::fabs(u(c, k) - u0[k]));
    dr = std::fmax(dr, std::fabs(r(c) - 1.0));
  }
  CHECK(du < 1e-14);
  CHECK(dr < 1e-14);
}

TEST_CASE("lattice: deposited point forces give the lattice exactly their momentum (two-way balance)", "[lattice]") {
  LatticeUnitsInput in;
  in.dx = 0.01;
  in.rho = 1.2;
  in.mu = 0.12;      // tau = 0.8
  in.u_max = 10.0;   // dt = 1e-4 s
  in.smagorinsky = 0.1;
  const LatticeUnits units = make_lattice_units(in);
  REQUIRE(units.tau == Approx(0.8));
  LatticeBox box = cube(10, 9, 8, true);
  box.dx = units.dx;
  box.origin[0] = -0.05;
  auto geom = build_lattice_geometry<double, Mem>(AllGas{}, box, LatticeInlet{}, units.velocity_to_lattice());
  LatticeSolver<double> s(geom, units);
  auto dep = make_force_deposit<double>(geom.dims, geom.origin, geom.dx, geom.flags, units.point_force_to_lattice());
  const int np = 500;
  Kokkos::View<double* [6], Mem> pts("pts", np);
  double Fsum[3] = {0, 0, 0};
  {
    auto h = Kokkos::create_mirror_view(pts);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> d(0, 1);
    for (int p = 0; p < np; ++p) {
      h(p, 0) = -0.05 + 0.1 * d(rng);
      h(p, 1) = 0.09 * d(rng);
      h(p, 2) = 0.08 * d(rng);
      for (int k = 0; k < 3; ++k) { h(p, 3 + k) = 1e-3 * (d(rng) - 0.3); Fsum[k] += h(p, 3 + k); }
    }
    Kokkos::deep_copy(pts, h);
  }
  s.set_forcing(true);
  long double p0[3], p1[3];
  for (int step = 0; step < 3; ++step) {
    auto k = KOKKOS_LAMBDA(const int p) {
      dep.deposit({pts(p, 0), pts(p, 1), pts(p, 2)}, {pts(p, 3), pts(p, 4), pts(p, 5)});
    };
    Kokkos::parallel_for("test::deposit", np, k);
    finish_force_deposit(Kokkos::DefaultExecutionSpace(), dep, s.force);
    total_momentum(s, p0);
    s.step(1);
    total_momentum(s, p1);
    for (int d = 0; d < 3; ++d) {
      const double gained = double(p1[d] - p0[d]) * units.momentum_to_physical();   // kg m/s
      CHECK(gained == Approx(Fsum[d] * units.dt).epsilon(1e-9));
    }
  }
  auto lost = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dep.lost);
  CHECK(lost(0) == 0);
}

TEST_CASE("lattice: a wall thinner than a cell between two fluid centres cuts the links", "[lattice]") {
  // cells at x = i + 0.5; slab 2.95 < x < 3.25: centres 2.5 and 3.5 are both gas
  const SlabSdf slab{3.1, 0.3};
  auto geom = build_lattice_geometry<double, Mem>(slab, cube(8, 4, 4, true), LatticeInlet{}, 1.0);
  auto fl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.flags);
  for (int i = 0; i < 8; ++i) CHECK(fl(geom.dims.index(i, 1, 1)) != lattice_solid);
  auto cell = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.bnd_cell);
  auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.bnd_kind);
  auto qw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geom.bnd_q);
  int checked = 0;
  for (int b = 0; b < geom.n_boundary; ++b) {
    const int c = cell(b), i = c % 8;
    for (int q = 1; q < d3q19::Q; ++q) {
      const int from = i - d3q19::cx(q);   // x index pulled from (no wrap needed for i = 2, 3)
      if (i == 2 && from == 3) {          // link 2.5 -> 3.5 crosses the slab at 2.95: q_w = 0.45
        CHECK(kind(b, q) == link_noslip);
        CHECK(qw(b, q) == Approx(0.45).margin(1e-9));
        ++checked;
      } else if (i == 3 && from == 2) {   // 3.5 -> 2.5 meets the slab at 3.25: q_w = 0.25
        CHECK(kind(b, q) == link_noslip);
        CHECK(qw(b, q) == Approx(0.25).margin(1e-9));
        ++checked;
      } else if ((i == 2 || i == 3) && from == i) {
        CHECK(kind(b, q) == link_fluid);
      }
    }
  }
  CHECK(checked == 2 * 5 * 16);   // 5 links each way from every one of 16 cells per side
}

namespace {
SpoutBedParams flagship_geometry() { return SpoutBedParams{}; }   // = scenes/wurster.toml [geometry]
LatticeUnitsInput flagship_units(int cells_across, double cs) {
  LatticeUnitsInput in;
  in.cells_across = cells_across;
  in.length_across = 0.15;
  in.rho = 1.205;
  in.mu = 1.81e-5;
  in.u_max = 30.0;
  in.smagorinsky = cs;
  in.ref_length = 0.02;
  return in;
}
LatticeInlet flagship_inlet() { return {0.01, 30.0, 0.5}; }
}  // namespace

TEST_CASE("lattice: the flagship jet without a subgrid model is refused before it starts", "[lattice]") {
  try {
    make_lattice_units(flagship_units(32, 0.0));
    FAIL("no LatticeSetupError");
  } catch (const LatticeSetupError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK(m.find("tau = 0.5000") != std::string::npos);
    CHECK(m.find("smagorinsky > 0") != std::string::npos);
    CHECK(m.find("refine the lattice to dx <= ") != std::string::npos);   // a finer lattice raises tau
  }
  LatticeUnitsInput fast = flagship_units(32, 0.1);
  fast.u_lb_max = 0.35;
  CHECK_THROWS_WITH(make_lattice_units(fast), Catch::Contains("u_lb_max = 0.35") && Catch::Contains("(0, 0.3]"));
  LatticeUnitsInput given = flagship_units(32, 0.1);
  given.dt = 2e-5;   // u_lb = 0.128 > 0.1
  CHECK_THROWS_WITH(make_lattice_units(given), Catch::Contains("exceeds the Mach limit 0.1"));
  CHECK_THROWS_WITH(check_lattice_memory(1000000, 400.0, 0.0, 1e8), Catch::Contains("exceeds the available"));
  CHECK_NOTHROW(check_lattice_memory(1000000, 400.0, 0.0, 1e9));
}

TEST_CASE("lattice: the flagship jet runs stably with Smagorinsky", "[lattice]") {
  const auto t0 = std::chrono::steady_clock::now();
  const LatticeUnits units = make_lattice_units(flagship_units(32, 0.1));
  std::printf("[lattice] flagship: %s\n", units.describe().c_str());
  CHECK(units.tau - 0.5 < 1e-4);
  const SpoutBedParams gp = flagship_geometry();
  const SpoutBed<double> bed(gp);
  const LatticeBox box = LatticeBox::around(gp, units.dx);
  CHECK(box.n[0] == 34);
  CHECK(box.n[2] == 130);
  auto geom = build_lattice_geometry<double, Mem>(bed, box, flagship_inlet(), units.velocity_to_lattice());
  CHECK(geom.n_links[link_inlet] > 0);
  CHECK(geom.n_links[link_outlet] > 0);
  LatticeOptions opt;
  opt.inlet_ramp_steps = 100;
  LatticeSolver<double> s(geom, units, opt);
  const auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) {
    s.step(100);
    const auto st = s.check();
    std::printf("[lattice] flagship step %lld: max Mach %.3f, max |rho - 1| %.3e\n", s.steps(), st.max_mach,
                st.max_density_deviation);
    // the field check's limits (perf/RESULTS.md 20, failure mode 8), after every block: finite, Mach <= 0.5, |rho - 1| <= 0.1
    INFO("after step " << s.steps());
    CHECK(st.nonfinite == 0);
    CHECK(st.max_mach <= 0.5);
    CHECK(st.max_density_deviation <= 0.1);
  }
  const auto t2 = std::chrono::steady_clock::now();
  // the jet has entered: fluid above the nozzle moves upward
  auto u = s.host_velocity();
  const int c = geom.dims.index(17, 17, 3);   // x = y = +2.3 mm, z = 11.7 mm
  CHECK(u(c, 2) > 0.02);
  std::printf("[lattice] flagship: geometry %.2f s, 300 steps %.2f s (%lld fluid cells, %d boundary)\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
              geom.n_fluid, geom.n_boundary);
}

TEST_CASE("lattice: Serial and OpenMP give bitwise identical fields, forces deposited included", "[lattice]") {
  const LatticeUnits units = make_lattice_units(flagship_units(16, 0.1));
  const SpoutBedParams gp = flagship_geometry();
  const SpoutBed<double> bed(gp);
  const LatticeBox box = LatticeBox::around(gp, units.dx);
  using HS = Kokkos::HostSpace;
  auto geom = build_lattice_geometry<double, HS>(bed, box, flagship_inlet(), units.velocity_to_lattice());
  const int np = 2000;
  Kokkos::View<double* [6], HS> pts("pts", np);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int p = 0; p < np; ++p) {
    pts(p, 0) = 0.07 * d(rng);
    pts(p, 1) = 0.07 * d(rng);
    pts(p, 2) = 0.3 + 0.29 * d(rng);
    for (int k = 3; k < 6; ++k) pts(p, k) = 1e-4 * d(rng);
  }
  auto run = [&](auto exec) {
    using Exec = decltype(exec);
    LatticeOptions opt;
    opt.inlet_ramp_steps = 20;
    LatticeSolver<double, Exec> s(geom, units, opt, exec);
    auto dep = make_force_deposit<double>(geom.dims, geom.origin, geom.dx, geom.flags, units.point_force_to_lattice());
    s.set_forcing(true);
    for (int st = 0; st < 40; ++st) {
      auto k = KOKKOS_LAMBDA(const int p) {
        dep.deposit({pts(p, 0), pts(p, 1), pts(p, 2)}, {pts(p, 3), pts(p, 4), pts(p, 5)});
      };
      Kokkos::parallel_for("test::deposit", Kokkos::RangePolicy<Exec>(exec, 0, np), k);
      finish_force_deposit(exec, dep, s.force);
      s.step(1);
    }
    return s.host_populations();
  };
  auto fs = run(Kokkos::Serial());
  auto fo = run(Kokkos::DefaultHostExecutionSpace());
  INFO("OpenMP threads: " << compat::host_concurrency());
  REQUIRE(fs.extent(0) == fo.extent(0));
  CHECK(std::memcmp(fs.data(), fo.data(), fs.span() * sizeof(double)) == 0);
  // and the run did something: populations differ from rest
  double dev = 0;
  for (std::size_t c = 0; c < fs.extent(0); ++c) dev = std::fmax(dev, std::fabs(fs(c, 5) - 1.0 / 18.0));
  CHECK(dev > 1e-4);
}

TEST_CASE("lattice: the sampler reproduces a linear field and never reads a solid cell", "[lattice]") {
  // solid for x < 2.2 (half-space, gas on the +x side), cells at x = i + 0.5
  const HalfSpace<double> wall{{2.2, 0, 0}, {1, 0, 0}};
  LatticeBox box = cube(8, 6, 5, false);
  auto geom = build_lattice_geometry<double, Mem>(wall, box, LatticeInlet{}, 1.0);
  CellVectorView<double, Mem> u("u", geom.dims.ncell(), 3);
  auto uh = Kokkos::create_mirror_view(u);
  auto lin = [](double x, double y, double z, int k) { return 0.3 + (k + 1) * 0.1 * x - 0.2 * y + 0.05 * k * z; };
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 8; ++i)
        for (int d = 0; d < 3; ++d) uh(geom.dims.index(i, j, k), d) = lin(i + 0.5, j + 0.5, k + 0.5, d);
  Kokkos::deep_copy(u, uh);
  auto g = make_gas_lattice<LatticeTrilinear>(Kokkos::DefaultExecutionSpace(), geom.dims, geom.origin, geom.dx,
                                              geom.flags, u, 2.0);
  auto gn = make_gas_lattice<LatticeNearest>(Kokkos::DefaultExecutionSpace(), geom.dims, geom.origin, geom.dx,
                                             geom.flags, u, 2.0);
  // poison the solid cells (x = 0.5, 1.5) in the sampler's own copy
  auto vh = Kokkos::create_mirror_view(g.vel);
  Kokkos::deep_copy(vh, g.vel);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 2; ++i)
        for (int d = 0; d < 3; ++d) vh(geom.dims.index(i, j, k), d) = 1e30;
  Kokkos::deep_copy(g.vel, vh);
  // Sample on the device, compare on the host.
  const int np = 6;
  Kokkos::View<double* [3], Mem> x("x", np), v("v", np), vn("vn", np);
  auto xh = Kokkos::create_mirror_view(x);
  const double pts[np][3] = {{3.1, 2.7, 1.9}, {5.4, 1.2, 3.3}, {7.49, 5.5, 4.5},   // all 8 corners fluid
                             {2.3, 2.0, 2.0}, {2.6, 3.3, 1.1},                     // next to the solid cells
                             {9.0, 2.0, 2.0}};                                     // outside the lattice
  for (int p = 0; p < np; ++p)
    for (int d = 0; d < 3; ++d) xh(p, d) = pts[p][d];
  Kokkos::deep_copy(x, xh);
  auto k = KOKKOS_LAMBDA(const int p) {
    const Vec3<double> a = g.velocity({x(p, 0), x(p, 1), x(p, 2)});
    const Vec3<double> b = gn.velocity({x(p, 0), x(p, 1), x(p, 2)});
    v(p, 0) = a.x; v(p, 1) = a.y; v(p, 2) = a.z;
    vn(p, 0) = b.x; vn(p, 1) = b.y; vn(p, 2) = b.z;
  };
  Kokkos::parallel_for("test::sample", np, k);
  auto vhh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  auto vnh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), vn);
  for (int p = 0; p < 3; ++p)
    for (int d = 0; d < 3; ++d) CHECK(vhh(p, d) == Approx(2.0 * lin(pts[p][0], pts[p][1], pts[p][2], d)).epsilon(1e-12));
  double vmax = 0;   // largest fluid value (physical)
  for (int i = 2; i < 8; ++i) vmax = std::fmax(vmax, 2.0 * std::fabs(lin(i + 0.5, 0.5, 4.5, 2)));
  for (int p = 3; p < 5; ++p)
    for (int d = 0; d < 3; ++d) {
      CHECK(std::isfinite(vhh(p, d)));
      CHECK(std::fabs(vhh(p, d)) <= vmax);
      CHECK(std::fabs(vnh(p, d)) <= vmax);
    }
  // nearest: the cell's own value; outside: zero
  CHECK(vnh(1, 0) == Approx(2.0 * lin(5.5, 1.5, 3.5, 0)));
  for (int d = 0; d < 3; ++d) { CHECK(vhh(5, d) == 0.0); CHECK(vnh(5, d) == 0.0); }
}

#endif  // !KOKKOS_ENABLE_CUDA
