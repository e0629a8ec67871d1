// test_sdf_grid.cpp: the baked (grid) SDF against the analytic one it was baked from: error
// bounds, normals, wall ids, and particles pushed against it never leave its gas.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "push_harness.hpp"
#include "sdf_grid.hpp"

using namespace spoutflow;
using namespace spoutflow::test;
using Exec = Kokkos::DefaultExecutionSpace;

namespace {

// Host copy of a baked bed, to evaluate it at many random points from the test.
template <class Real>
BakedBed<Real, Kokkos::HostSpace> on_host(const BakedBed<Real>& b) {
  BakedBed<Real, Kokkos::HostSpace> h;
  h.phi_nodes = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.phi_nodes);
  h.wall_nodes = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.wall_nodes);
  h.origin = b.origin;
  h.h = b.h;
  h.inv_h = b.inv_h;
  h.nx = b.nx;
  h.ny = b.ny;
  h.nz = b.nz;
  h.analytic = b.analytic;
  return h;
}

}  // namespace

TEST_CASE("A baked SDF stays within its error bounds of the analytic SDF", "[sdf][baked]") {
  const SpoutBedParams g;
  const SpoutBed<double> exact(g);
  const double h = 1e-3;
  const auto baked = on_host(bake_spout_bed<double>(g, h));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0, worst_smooth = 0, worst_angle = 0;
  int wrong_wall = 0, near = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3<double> p{0.0755 * U(rng), 0.0755 * U(rng), 0.3 + 0.3005 * U(rng)};   // inside the grid
    const SdfHit<double> a = exact.query(p), b = baked.query(p);
    const double err = std::abs(a.phi - b.phi);
    // Lipschitz bound: each node value is within |node - p| <= sqrt(3) h of phi(p)
    worst = std::max(worst, err);
    // smooth part of the vessel wall (far from lid, distributor and the tube): error O(h^2 / R)
    const double r = std::hypot(p.x, p.y);
    if (r > 0.06 && p.z > 0.02 && p.z < 0.58 && a.phi > 0 && a.phi < 0.01) {
      worst_smooth = std::max(worst_smooth, err);
      worst_angle = std::max(worst_angle, std::acos(std::min(1.0, dot(a.n, b.n))));
    }
    if (a.phi > 0 && a.phi < 2e-3) {   // within two cells of a wall, where the id matters
      ++near;
      if (a.face != b.face) ++wrong_wall;
    }
  }
  INFO("max error " << worst / h << " h, smooth vessel wall " << worst_smooth / h << " h, normal " << worst_angle
                    << " rad, wrong wall id " << wrong_wall << " of " << near);
  CHECK(worst <= std::sqrt(3.0) * h);
  CHECK(worst_smooth <= 0.01 * h);   // h^2/(8 R) = 0.0017 h for R = 75 mm, plus float rounding
  CHECK(worst_angle < 0.02);
  CHECK(double(wrong_wall) < 0.05 * double(near));   // only near edges, where the nearest wall changes
}

TEST_CASE("A baked SDF refuses a tube wall thinner than two cells", "[sdf][baked]") {
  SpoutBedParams g;
  g.tube_wall_thickness = 0.003;
  CHECK_THROWS_WITH(bake_spout_bed<double>(g, 2e-3), Catch::Contains("two cells across the draft tube wall"));
  CHECK_NOTHROW(bake_spout_bed<double>(g, 1.5e-3));
}

TEST_CASE("Particles pushed against a baked SDF never leave its gas, even at huge steps", "[push][baked][leak]") {
  const SpoutBedParams g;
  const SpoutBed<double> exact(g);
  const auto baked = bake_spout_bed<double>(g, 1e-3);
  const QuiescentGas<double> gas;
  const auto init = fast_cloud(3000, 50.0, 1e-3, 5);
  ParticleStore<double> p(init.size());
  load(p, init);
  const auto prm = params<double>(5e-3, {0, 0, -9.81});
  const auto walls = uniform_walls<double>(0.8, 1.0);
  std::int64_t violations = 0, impacts = 0;
  for (int s = 0; s < 40; ++s) {
    impacts += push_particles(Exec(), p, baked, gas, DragNone{}, IntegratorExponential{}, walls, prm).v[tally::impacts];
    violations += count_wall_violations(Exec(), p, baked);
  }
  CHECK(impacts > 10000);
  CHECK(violations == 0);
  // Against the exact geometry the baked walls sit at most the interpolation error away.
  const auto o = read(p);
  double deepest = 0;
  for (std::size_t i = 0; i < o.p.size(); ++i) {
    CHECK(o.status[i] == status_active);
    deepest = std::max(deepest, 0.5e-3 - exact.phi(o.p[i].x));
  }
  INFO("deepest penetration of the exact walls: " << deepest * 1e6 << " um");
  CHECK(deepest <= std::sqrt(3.0) * 1e-3);
}
