// spout_bed.hpp: the spout-fluid bed with a draft tube as one device-callable signed-distance
// field of the GAS region (phi > 0 in the gas, normal pointing into the gas), with wall ids,
// and the zones (draft tube, annulus, gap, fountain) statistics are reported in.
//
// Frame: z up, the distributor plate at z = 0, the vessel and tube axis at x = y = 0.
// Gas = (vessel cylinder [∩ cone]) minus the tube wall. Inside the gas, phi is exact: the
// distance to the boundary of an intersection is the smallest distance to any of its parts.
#pragma once
#include "sdf_csg.hpp"

namespace spoutflow {

enum WallId : int {
  wall_vessel = 0,       // cylindrical (and conical) vessel wall
  wall_tube_inner = 1,   // draft tube, inner face
  wall_tube_outer = 2,   // draft tube, outer face
  wall_tube_rims = 3,    // draft tube, both annular end faces and their edges
  wall_distributor = 4,  // distributor plate (with the spout nozzle in it)
  wall_top = 5,          // vessel lid / filter
  num_walls = 6
};
inline const char* wall_name(int w) {
  static const char* names[num_walls] = {"vessel", "tube_inner", "tube_outer", "tube_rims", "distributor", "top"};
  return (w >= 0 && w < num_walls) ? names[w] : "none";
}

enum Zone : int { zone_tube = 0, zone_annulus = 1, zone_gap = 2, zone_fountain = 3, num_zones = 4 };
inline const char* zone_name(int z) {
  static const char* names[num_zones] = {"draft_tube", "annulus", "gap", "fountain"};
  return (z >= 0 && z < num_zones) ? names[z] : "none";
}

// Dimensions in metres (SI at the interface); see scenes/wurster.toml for a documented set.
struct SpoutBedParams {
  double vessel_diameter = 0.15;
  double vessel_height = 0.6;
  double cone_bottom_diameter = 0.0;   // 0: no conical bottom
  double cone_height = 0.0;            // height over which the cone widens to vessel_diameter
  double tube_inner_diameter = 0.05;
  double tube_wall_thickness = 0.003;
  double tube_length = 0.2;
  double tube_gap = 0.015;             // distributor to tube bottom rim
  double nozzle_diameter = 0.02;       // spout nozzle in the distributor (gas inlet)
};

template <class Real>
struct SpoutBed {
  SolidCylinder<Real> vessel;
  CappedCone<Real> cone;   // used when has_cone
  TubeWall<Real> tube;
  bool has_cone;
  Real r_nozzle;

  // phi is an exact distance: |grad phi| = 1, so no point moves closer to a wall than it moves
  // (the sphere tracing and the free-flight bound of particle_push.hpp rely on it).
  static constexpr float lipschitz = 1.0f;

  SpoutBed() = default;
  explicit SpoutBed(const SpoutBedParams& g) {
    const double Rv = 0.5 * g.vessel_diameter;
    vessel = {Real(Rv), Real(0), Real(g.vessel_height)};
    has_cone = g.cone_bottom_diameter > 0.0 && g.cone_height > 0.0;
    if (has_cone) {
      // Extend the cone with the same slope up to the lid so that above cone_height the
      // cylinder is the nearer surface and the intersection is exact.
      const double Rb = 0.5 * g.cone_bottom_diameter;
      const double slope = (Rv - Rb) / g.cone_height;
      cone = {Real(Rb), Real(0), Real(Rb + slope * g.vessel_height), Real(g.vessel_height)};
    } else {
      cone = {Real(Rv), Real(0), Real(Rv), Real(g.vessel_height)};
    }
    const double ri = 0.5 * g.tube_inner_diameter;
    tube = {Real(ri), Real(ri + g.tube_wall_thickness), Real(g.tube_gap), Real(g.tube_gap + g.tube_length)};
    r_nozzle = Real(0.5 * g.nozzle_diameter);
  }

  // phi (> 0 in the gas), unit normal into the gas, wall id of the nearest wall.
  KOKKOS_FORCEINLINE_FUNCTION SdfHit<Real> query(const Vec3<Real>& p) const {
    constexpr int vessel_walls[3] = {wall_vessel, wall_distributor, wall_top};
    constexpr int tube_walls[4] = {wall_tube_inner, wall_tube_outer, wall_tube_rims, wall_tube_rims};
    SdfHit<Real> container = with_wall(vessel.query(p), vessel_walls);
    if (has_cone) container = csg_intersection(container, with_wall(cone.query(p), vessel_walls));
    const SdfHit<Real> gas_as_solid = csg_subtraction(container, with_wall(tube.query(p), tube_walls));
    return csg_complement(gas_as_solid);
  }
  KOKKOS_FORCEINLINE_FUNCTION Real phi(const Vec3<Real>& p) const { return query(p).phi; }
  // How far ahead along a slide the push reads the wall's normal to estimate its turn
  // (particle_push.hpp curvature_forcing): exact normals need no more than the particle's radius.
  KOKKOS_INLINE_FUNCTION Real curvature_probe(Real r) const { return r; }

  KOKKOS_INLINE_FUNCTION int zone(const Vec3<Real>& p) const {
    if (p.z > tube.z1) return zone_fountain;
    if (p.z < tube.z0) return zone_gap;
    const Real r2 = p.x * p.x + p.y * p.y;
    return r2 < tube.r_in * tube.r_in ? int(zone_tube) : int(zone_annulus);  // r in the wall: annulus side
  }
};

}  // namespace spoutflow
