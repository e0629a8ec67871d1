// sdf_grid.hpp: a signed-distance field baked onto a uniform grid of nodes (phi in float, the
// nearest wall id per node) and read back by trilinear interpolation, for shapes without an
// analytic SDF and to measure what the analytic one buys (perf/TRADEOFF.md).
//
// phi is the trilinear interpolant of the node values; its gradient is the interpolant's own
// gradient, normalised. Against an exact SDF the error is O(h^2 kappa) on smooth walls (kappa the
// curvature) and up to about h/2 at edges and corners, where the SDF has a kink the grid
// smooths; a wall must be at least two cells thick to keep nodes inside it (checked where the
// grid is made). The wall id is that of the node nearest the point. Zones stay those of the
// analytic bed (they are defined by the geometry's parameters, not by its surface).
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "kokkos_compat.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

template <class Real, class Mem = Kokkos::DefaultExecutionSpace::memory_space>
struct BakedBed {
  Kokkos::View<float***, Kokkos::LayoutRight, Mem> phi_nodes;          // (i, j, k): x slowest
  Kokkos::View<std::uint8_t***, Kokkos::LayoutRight, Mem> wall_nodes;  // WallId of the nearest wall
  Vec3<Real> origin;   // position of node (0, 0, 0), m
  Real h, inv_h;       // node spacing, m
  int nx, ny, nz;
  SpoutBed<Real> analytic;   // for zones only
  // The trilinear interpolant of a distance field is not a distance: each component of its
  // gradient is a node difference over h, at most 1, so |grad phi| <= sqrt(3). The push divides
  // its trace advances and its free-flight bound by this.
  static constexpr float lipschitz = 1.7320509f;

  KOKKOS_INLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const {
    Real fx = (p.x - origin.x) * inv_h, fy = (p.y - origin.y) * inv_h, fz = (p.z - origin.z) * inv_h;
    // outside the grid: solid (the grid covers the vessel with a margin, so only a lost particle gets here)
    if (!(fx >= Real(0) && fy >= Real(0) && fz >= Real(0) && fx <= Real(nx - 1) && fy <= Real(ny - 1) &&
          fz <= Real(nz - 1)))
      return {Real(-1), Vec3<Real>{Real(0), Real(0), Real(1)}, int(wall_vessel)};
    const int i = kmath::min(int(fx), nx - 2), j = kmath::min(int(fy), ny - 2), k = kmath::min(int(fz), nz - 2);
    const Real a = fx - Real(i), b = fy - Real(j), c = fz - Real(k);
    const Real p000 = phi_nodes(i, j, k), p100 = phi_nodes(i + 1, j, k), p010 = phi_nodes(i, j + 1, k),
               p110 = phi_nodes(i + 1, j + 1, k), p001 = phi_nodes(i, j, k + 1), p101 = phi_nodes(i + 1, j, k + 1),
               p011 = phi_nodes(i, j + 1, k + 1), p111 = phi_nodes(i + 1, j + 1, k + 1);
    // bilinear in (b, c) at a = 0 and a = 1, then linear in a; the gradient differentiates the same form
    const Real q00 = p000 + (p010 - p000) * b, q01 = p001 + (p011 - p001) * b;
    const Real q10 = p100 + (p110 - p100) * b, q11 = p101 + (p111 - p101) * b;
    const Real s0 = q00 + (q01 - q00) * c, s1 = q10 + (q11 - q10) * c;
    const Real phi = s0 + (s1 - s0) * a;
    const Real dx = s1 - s0;
    const Real d0 = (p010 - p000) + ((p011 - p001) - (p010 - p000)) * c;
    const Real d1 = (p110 - p100) + ((p111 - p101) - (p110 - p100)) * c;
    const Real dy = d0 + (d1 - d0) * a;
    const Real e0 = (q01 - q00), e1 = (q11 - q10);
    const Real dz = e0 + (e1 - e0) * a;
    const Real len = kmath::sqrt(dx * dx + dy * dy + dz * dz);
    const Vec3<Real> n = len > Real(0) ? Vec3<Real>{dx / len, dy / len, dz / len} : Vec3<Real>{Real(0), Real(0), Real(1)};
    const int wall = wall_nodes(i + (a >= Real(0.5)), j + (b >= Real(0.5)), k + (c >= Real(0.5)));
    return {phi, n, wall};
  }
  KOKKOS_INLINE_FUNCTION Real phi(const Vec3<Real>& p) const { return query(p).phi; }
  // The interpolant's tangential gradient jumps at cell faces, so the turn of its normal over a
  // distance L is read with an error of about h/(2L) of the true turn (sd, the vessel wall at
  // 1 mm cells: 1.1 at L = r = 0.5 mm, 0.13 at 4 cells; tests/test_wall_models_push.cpp).
  KOKKOS_INLINE_FUNCTION Real curvature_probe(Real r) const { return kmath::max(r, Real(4) * h); }
  KOKKOS_INLINE_FUNCTION int zone(const Vec3<Real>& p) const { return analytic.zone(p); }

  static constexpr std::size_t bytes_per_node() { return sizeof(float) + sizeof(std::uint8_t); }
};

// Nodes a grid of spacing h over the vessel needs (one layer of margin on each side).
inline void baked_grid_shape(const SpoutBedParams& g, double h, int& nx, int& ny, int& nz) {
  const double half = 0.5 * g.vessel_diameter + h;
  nx = ny = int(std::ceil(2.0 * half / h)) + 1;
  nz = int(std::ceil((g.vessel_height + 2.0 * h) / h)) + 1;
}

// Bakes the analytic spout bed onto nodes of spacing h, on the device. Throws
// std::invalid_argument when the tube wall is thinner than two cells (it would leak).
template <class Real, class Exec = Kokkos::DefaultExecutionSpace>
BakedBed<Real, typename Exec::memory_space> bake_spout_bed(const SpoutBedParams& g, double h) {
  if (!(h > 0.0) || h > 0.5 * g.tube_wall_thickness)
    throw std::invalid_argument("a baked SDF needs at least two cells across the draft tube wall (" +
                                std::to_string(g.tube_wall_thickness) + " m): spacing <= " +
                                std::to_string(0.5 * g.tube_wall_thickness) + " m");
  using Mem = typename Exec::memory_space;
  BakedBed<Real, Mem> b;
  baked_grid_shape(g, h, b.nx, b.ny, b.nz);
  b.h = Real(h);
  b.inv_h = Real(1.0 / h);
  const double half = 0.5 * g.vessel_diameter + h;
  b.origin = {Real(-half), Real(-half), Real(-h)};
  b.phi_nodes = decltype(b.phi_nodes)("spoutflow::baked_phi", b.nx, b.ny, b.nz);
  b.wall_nodes = decltype(b.wall_nodes)("spoutflow::baked_wall", b.nx, b.ny, b.nz);
  b.analytic = SpoutBed<Real>(g);
  const SpoutBed<double> exact(g);   // baked in double whatever Real the run uses
  const auto phi = b.phi_nodes;
  const auto wall = b.wall_nodes;
  const double ox = -half, oy = -half, oz = -h;
  Kokkos::parallel_for(
      "spoutflow::bake_sdf",
      Kokkos::MDRangePolicy<Exec, Kokkos::Rank<3>>({0, 0, 0}, {b.nx, b.ny, b.nz}),
      KOKKOS_LAMBDA(const int i, const int j, const int k) {
        const SdfHit<double> hit = exact.query(Vec3<double>{ox + i * h, oy + j * h, oz + k * h});
        phi(i, j, k) = float(hit.phi);
        wall(i, j, k) = std::uint8_t(hit.face);
      });
  Kokkos::fence();
  return b;
}

}  // namespace spoutflow
