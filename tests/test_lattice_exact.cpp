// Lattice results that are exact by construction, so that a small change of a constant shows:
// plane Poiseuille flow under TRT with the magic parameter 3/16, and the trilinear split of one
// deposited point force among its eight corners.
#include <catch2/catch.hpp>

#include <cmath>

#include "lattice_coupling.hpp"
#include "lattice_harness.hpp"
#include "lattice_solver.hpp"

#if !defined(KOKKOS_ENABLE_CUDA)

using namespace spoutflow;

namespace {

using Mem = Kokkos::DefaultExecutionSpace::memory_space;

// Body-force-driven flow between the halfway walls of a box H cells high (y), periodic in x
// and z: the largest deviation from u_x = F y (H - y) / (2 nu) (y from the wall), over u_max.
double plane_poiseuille_error(double tau, const LatticeOptions& opt) {
  const int H = 8;
  LatticeBox box = test::cube(3, H, 3, true);
  box.periodic[1] = false;
  auto geom = build_lattice_geometry<double, Mem>(test::AllGas{}, box, LatticeInlet{}, 1.0);
  LatticeSolver<double, Kokkos::Serial> s(geom, test::unit_lattice(tau), opt);
  const double nu = (tau - 0.5) / 3.0, umax = 0.01, F = 8.0 * nu * umax / (double(H) * H);
  {
    auto fh = Kokkos::create_mirror_view(s.force);
    for (std::size_t c = 0; c < fh.extent(0); ++c) { fh(c, 0) = F; fh(c, 1) = 0; fh(c, 2) = 0; }
    Kokkos::deep_copy(s.force, fh);
  }
  s.set_forcing(true);
  const auto res = s.run_to_steady(100, 1e-13, 200000);
  INFO("tau " << tau << ": residual " << res.residual << " after " << res.steps << " steps");
  REQUIRE(res.converged);
  auto u = s.host_velocity();
  double worst = 0.0;
  for (int j = 0; j < H; ++j) {
    const double y = j + 0.5, exact = F * y * (H - y) / (2.0 * nu);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) worst = std::fmax(worst, std::fabs(u(s.geom.dims.index(i, j, k), 0) - exact));
  }
  return worst / umax;
}

}  // namespace

TEST_CASE("lattice: TRT's default magic parameter 3/16 puts halfway walls midway: plane Poiseuille exact", "[lattice]") {
  // TRT with Lambda = (tau+ - 1/2)(tau- - 1/2) = 3/16 and halfway bounce-back reproduces the
  // parabola exactly, at any viscosity (Ginzburg & d'Humieres, Phys. Rev. E 68 (2003) 066614).
  // Another Lambda adds a uniform slip (16 Lambda - 3) F / (24 nu), the same at every viscosity:
  // with F = 8 nu u_max / H^2 that is (16 Lambda - 3) / (3 H^2) of u_max, 1/192 for Lambda = 1/4
  // and H = 8. tau 0.9 and 1.4 keep omega- above its floor of 1 (the default options, as the
  // engine runs them).
  const LatticeOptions engine;
  for (double tau : {0.9, 1.4}) CHECK(plane_poiseuille_error(tau, engine) < 1e-9);
  LatticeOptions other = engine;
  other.lambda = 1.0 / 4.0;
  other.omega_minus_min = 0.0;   // Lambda exactly 1/4
  for (double tau : {0.9, 1.4}) {
    const double slip = plane_poiseuille_error(tau, other);
    INFO("Lambda = 1/4, tau " << tau << ": largest error " << slip << " of u_max");
    CHECK(slip == Approx(1.0 / 192.0).epsilon(1e-6));   // the exactness is Lambda's, not the test's
  }
}

TEST_CASE("lattice: one deposited point force splits among its eight corners by the trilinear weights",
          "[lattice][two-way]") {
  // dx = 0.01 m, dt = 1e-4 s, rho = 1.2 kg/m^3: a point force of F newtons is F dt^2 / (rho dx^4)
  // = F / 1.2 lattice force units. At cell coordinates (3.3, 4.6, 2.25) from the first centre
  // the corners are i 3..4, j 4..5, k 2..3 with weights (0.7|0.3)(0.4|0.6)(0.75|0.25).
  LatticeUnitsInput in;
  in.dx = 0.01;
  in.rho = 1.2;
  in.mu = 0.12;
  in.u_max = 10.0;
  const LatticeUnits units = make_lattice_units(in);
  REQUIRE(units.dt == Approx(1e-4).epsilon(1e-12));
  REQUIRE(units.point_force_to_lattice() == Approx(1.0 / 1.2).epsilon(1e-12));
  LatticeBox box = test::cube(10, 9, 8, true);
  box.dx = units.dx;
  auto geom = build_lattice_geometry<double, Mem>(test::AllGas{}, box, LatticeInlet{}, units.velocity_to_lattice());
  LatticeSolver<double> s(geom, units);
  auto dep = make_force_deposit<double>(geom.dims, geom.origin, geom.dx, geom.flags, units.point_force_to_lattice());
  const double F[3] = {1e-3, -2e-3, 3e-3};
  const Vec3<double> x{(3.3 + 0.5) * 0.01, (4.6 + 0.5) * 0.01, (2.25 + 0.5) * 0.01};
  auto k = KOKKOS_LAMBDA(const int) { dep.deposit(x, {F[0], F[1], F[2]}); };
  Kokkos::parallel_for("test::deposit_one", 1, k);
  finish_force_deposit(Kokkos::DefaultExecutionSpace(), dep, s.force);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.force);
  const double wx[2] = {0.7, 0.3}, wy[2] = {0.4, 0.6}, wz[2] = {0.75, 0.25};
  double elsewhere = 0.0;
  for (int kk = 0; kk < 8; ++kk)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 10; ++i) {
        const int c = geom.dims.index(i, j, kk);
        const bool corner = (i == 3 || i == 4) && (j == 4 || j == 5) && (kk == 2 || kk == 3);
        for (int d = 0; d < 3; ++d) {
          if (!corner) {
            elsewhere = std::fmax(elsewhere, std::fabs(f(c, d)));
            continue;
          }
          const double expect = wx[i - 3] * wy[j - 4] * wz[kk - 2] * F[d] / 1.2;
          INFO("corner " << i << " " << j << " " << kk << ", component " << d);
          CHECK(f(c, d) == Approx(expect).epsilon(1e-9));
        }
      }
  CHECK(elsewhere == 0.0);
}

#endif
