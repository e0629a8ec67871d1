// test_sdf.cpp: the geometry layer against independent references: the SDF primitives at
// hand-computed points (every face, edge region and the axis, in double and float), their
// analytic normals against central differences, their exactness against a brute-force distance
// to the meridian boundary polygon, the CSG operators, the spout-fluid bed (flat and conical
// bottom) at hand-computed points and against a brute-force distance over the gas, and zones.
//
// Brute force: a solid of revolution about z is fixed by its boundary polygon in the meridian
// half-plane (r >= 0, z); the 3-D distance to its surface is the 2-D distance from (r, z) to
// that polygon (the part on the axis excluded: it is not a surface), the min over its segments
// of the analytic point-to-segment distance. The nearest point gives the exact gradient too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "spout_bed.hpp"

using namespace spoutflow;

namespace {

// Tolerances for O(1) lengths: double is exact to rounding, float to a few ulps.
template <class Real> struct SdfTol;
template <> struct SdfTol<double> { static constexpr double value = 1e-12; };
template <> struct SdfTol<float> { static constexpr double value = 1e-5; };

template <class Real>
Vec3<Real> pt(double x, double y, double z) { return {Real(x), Real(y), Real(z)}; }

const double s2 = std::sqrt(2.0), s5 = std::sqrt(5.0);

// phi, n and face of a hit against hand-computed values (face < 0: not checked; n_tol < 0:
// the normal to `tol` as well).
template <class Real>
void check_hit(const SdfHit<Real>& h, double phi, double nx, double ny, double nz, int face, double tol,
               double n_tol = -1) {
  if (n_tol < 0) n_tol = tol;
  CHECK(double(h.phi) == Approx(phi).margin(tol));
  CHECK(double(h.n.x) == Approx(nx).margin(n_tol));
  CHECK(double(h.n.y) == Approx(ny).margin(n_tol));
  CHECK(double(h.n.z) == Approx(nz).margin(n_tol));
  if (face >= 0) CHECK(h.face == face);
}

// ---------------------------------------------------------------------------------------------
// Brute-force distance in the meridian half-plane.

// A boundary segment from (ra, za) to (rb, zb) with the face label of its interior and of its
// two end points (-1: ambiguous there, not checked).
struct Seg {
  double ra, za, rb, zb;
  int label, label_a, label_b;
};

struct Nearest {
  double dist = std::numeric_limits<double>::infinity();
  double rn = 0, zn = 0;   // nearest boundary point
  int label = -1;          // face label there
  // distance to the nearest boundary point that lies more than `delta` away from (rn, zn),
  // counting the mirror image of the polygon across the axis, minus dist: where it is small
  // the point is near a kink of phi (a medial axis, or the axis of revolution itself).
  double gap = std::numeric_limits<double>::infinity();
};

void closest_on(const Seg& s, double r, double z, double& rn, double& zn, int& end) {
  const double dr = s.rb - s.ra, dz = s.zb - s.za;
  const double t = ((r - s.ra) * dr + (z - s.za) * dz) / (dr * dr + dz * dz);
  if (t <= 0.0) { rn = s.ra; zn = s.za; end = 0; }
  else if (t >= 1.0) { rn = s.rb; zn = s.zb; end = 1; }
  else { rn = s.ra + t * dr; zn = s.za + t * dz; end = -1; }
}

Nearest brute_nearest(const std::vector<Seg>& segs, double r, double z, double delta) {
  Nearest b;
  for (const Seg& s : segs) {
    double rn, zn;
    int end;
    closest_on(s, r, z, rn, zn, end);
    const double d = std::hypot(r - rn, z - zn);
    if (d < b.dist) {
      b.dist = d; b.rn = rn; b.zn = zn;
      b.label = end == 0 ? s.label_a : (end == 1 ? s.label_b : s.label);
    }
  }
  for (const Seg& s0 : segs) {
    for (const double m : {1.0, -1.0}) {
      const Seg s = {m * s0.ra, s0.za, m * s0.rb, s0.zb, 0, 0, 0};
      double rn, zn;
      int end;
      closest_on(s, r, z, rn, zn, end);
      if (std::hypot(rn - b.rn, zn - b.zn) > delta) b.gap = std::min(b.gap, std::hypot(r - rn, z - zn) - b.dist);
    }
  }
  return b;
}

// Meridian polygons (and labels) of the primitives, written from their definitions.
std::vector<Seg> cylinder_polygon(double R, double z0, double z1) {
  using C = SolidCylinder<double>;
  return {{0, z0, R, z0, C::bottom, C::bottom, C::bottom},
          {R, z0, R, z1, C::side, C::bottom, C::top},   // edges count as caps
          {R, z1, 0, z1, C::top, C::top, C::top}};
}
std::vector<Seg> tube_polygon(double ri, double ro, double z0, double z1) {
  using T = TubeWall<double>;   // rim edges count as rims
  return {{ri, z0, ri, z1, T::inner, T::bottom_rim, T::top_rim},
          {ro, z0, ro, z1, T::outer, T::bottom_rim, T::top_rim},
          {ri, z0, ro, z0, T::bottom_rim, T::bottom_rim, T::bottom_rim},
          {ri, z1, ro, z1, T::top_rim, T::top_rim, T::top_rim}};
}
std::vector<Seg> cone_polygon(double r0, double z0, double r1, double z1) {
  using K = CappedCone<double>;   // the rim edges are shared by a cap and the side: unchecked
  return {{0, z0, r0, z0, K::bottom, K::bottom, -1},
          {r0, z0, r1, z1, K::side, -1, -1},
          {r1, z1, 0, z1, K::top, -1, K::top}};
}

struct SampleBox {
  double xy, z_lo, z_hi;   // x, y uniform in [-xy, xy], z in [z_lo, z_hi]
};

struct Settings {
  double phi_tol;          // |phi| against the brute-force distance
  double n_tol;            // analytic normal against the brute-force gradient
  double delta, margin;    // safe points: gap > margin (see Nearest::gap)
  double fd_h;             // central-difference step; 0: no finite differences
  double fd_tol;           // FD gradient against n, and |FD gradient| against 1
  double n_min_dist;       // check normals only where the distance exceeds this
  int bound_side;          // 0: exact everywhere; -1 (+1): where phi < 0 (> 0) only |phi| <= distance
};

struct Stats {
  int points = 0, checked = 0, safe = 0, sign_errors = 0, face_errors = 0, bound_errors = 0, labelled = 0;
  double phi_err = 0, n_err = 0, unit_err = 0, fd_norm_err = 0, fd_n_err = 0;
  double wx = 0, wy = 0, wz = 0;   // the point of the largest phi error
};

// Samples `count` points, classifies each with `negative(r, z)` (where phi must be < 0: inside
// a solid primitive, outside the gas of the bed) and compares `query` with the brute-force
// distance to `segs`: phi = (negative ? -1 : +1) * dist, gradient (negative ? -1 : +1) *
// (p - nearest) / dist, face = the label of the nearest boundary point.
template <class Real, class Query, class Negative>
Stats compare_with_brute_force(const Query& query, const std::vector<Seg>& segs, const Negative& negative,
                               const SampleBox& box, std::uint64_t seed, int count, const Settings& st) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-box.xy, box.xy), uz(box.z_lo, box.z_hi);
  Stats s;
  for (int i = 0; i < count; ++i) {
    const Vec3<Real> p = pt<Real>(ux(rng), ux(rng), uz(rng));
    const double x = p.x, y = p.y, z = p.z;   // the reference sees exactly the queried point
    const double r = std::hypot(x, y);
    const Nearest b = brute_nearest(segs, r, z, st.delta);
    const bool neg = negative(r, z);
    const double sign = neg ? -1.0 : 1.0;
    const SdfHit<Real> h = query(p);
    ++s.points;
    if (b.dist > st.phi_tol && ((double(h.phi) < 0) != neg)) ++s.sign_errors;
    if (st.bound_side != 0 && (neg ? -1 : 1) == st.bound_side) {
      // a lower bound only: the sign, and |phi| <= dist
      if (!(sign * double(h.phi) >= 0.0 && std::abs(double(h.phi)) <= b.dist + st.phi_tol)) ++s.bound_errors;
      continue;
    }
    ++s.checked;
    const double e = std::abs(double(h.phi) - sign * b.dist);
    if (e > s.phi_err) { s.phi_err = e; s.wx = x; s.wy = y; s.wz = z; }
    s.unit_err = std::max(s.unit_err, std::abs(std::sqrt(double(dot(h.n, h.n))) - 1.0));
    if (!(b.gap > st.margin) || !(b.dist > st.n_min_dist) || r < st.delta) continue;
    ++s.safe;
    // exact gradient from the nearest point, mapped from (r, z) to 3-D
    const double gr = sign * (r - b.rn) / b.dist, gz = sign * (z - b.zn) / b.dist;
    const double gx = gr * x / r, gy = gr * y / r;
    s.n_err = std::max(s.n_err, std::hypot(std::hypot(double(h.n.x) - gx, double(h.n.y) - gy), double(h.n.z) - gz));
    if (b.label >= 0) {
      ++s.labelled;
      if (h.face != b.label) ++s.face_errors;
    }
    if (st.fd_h > 0) {
      const Real hh = Real(st.fd_h);
      const auto phi = [&](Real dx, Real dy, Real dz) { return double(query(Vec3<Real>{p.x + dx, p.y + dy, p.z + dz}).phi); };
      const double fx = (phi(hh, 0, 0) - phi(-hh, 0, 0)) / (2 * st.fd_h);
      const double fy = (phi(0, hh, 0) - phi(0, -hh, 0)) / (2 * st.fd_h);
      const double fz = (phi(0, 0, hh) - phi(0, 0, -hh)) / (2 * st.fd_h);
      s.fd_norm_err = std::max(s.fd_norm_err, std::abs(std::sqrt(fx * fx + fy * fy + fz * fz) - 1.0));
      s.fd_n_err = std::max(s.fd_n_err, std::hypot(std::hypot(double(h.n.x) - fx, double(h.n.y) - fy), double(h.n.z) - fz));
    }
  }
  return s;
}

void require_stats(const Stats& s, const Settings& st, double min_safe_fraction, double min_checked_fraction = 0.25) {
  INFO("points " << s.points << ", checked exactly " << s.checked << ", safe " << s.safe << ", labelled "
                 << s.labelled << "; worst phi at (" << s.wx << ", " << s.wy << ", " << s.wz << ")");
  CHECK(s.sign_errors == 0);
  CHECK(s.bound_errors == 0);
  CHECK(s.phi_err <= st.phi_tol);
  CHECK(s.unit_err <= st.n_tol);
  CHECK(s.n_err <= st.n_tol);
  CHECK(s.face_errors == 0);
  CHECK(s.checked >= min_checked_fraction * s.points);
  CHECK(s.safe >= min_safe_fraction * s.checked);
  if (st.fd_h > 0) {
    CHECK(s.fd_norm_err <= st.fd_tol);
    CHECK(s.fd_n_err <= st.fd_tol);
  }
}

// Double: exact to 1e-10, FD (h = 1e-6 on O(1) shapes) to 1e-6. Float: phi to 2e-5, normals
// to 1e-4 where the distance exceeds 1e-2 (the gradient divides by it), no FD.
template <class Real> Settings primitive_settings();
template <> Settings primitive_settings<double>() { return {1e-10, 1e-9, 1e-4, 1e-4, 1e-6, 1e-6, 0.0, 0}; }
template <> Settings primitive_settings<float>() { return {2e-5, 1e-4, 1e-4, 1e-4, 0.0, 0.0, 1e-2, 0}; }

// The spout bed in its meridian plane, from SpoutBedParams (not from SpoutBed's members).
std::vector<Seg> bed_polygon(const SpoutBedParams& g) {
  const double Rv = 0.5 * g.vessel_diameter, H = g.vessel_height;
  const double ri = 0.5 * g.tube_inner_diameter, ro = ri + g.tube_wall_thickness;
  const double t0 = g.tube_gap, t1 = g.tube_gap + g.tube_length;
  std::vector<Seg> s;
  if (g.cone_bottom_diameter > 0 && g.cone_height > 0) {
    const double Rb = 0.5 * g.cone_bottom_diameter, hc = g.cone_height;
    s.push_back({0, 0, Rb, 0, wall_distributor, wall_distributor, -1});
    s.push_back({Rb, 0, Rv, hc, wall_vessel, -1, wall_vessel});
    s.push_back({Rv, hc, Rv, H, wall_vessel, wall_vessel, -1});
  } else {
    s.push_back({0, 0, Rv, 0, wall_distributor, wall_distributor, -1});
    s.push_back({Rv, 0, Rv, H, wall_vessel, -1, -1});
  }
  s.push_back({Rv, H, 0, H, wall_top, -1, wall_top});
  s.push_back({ri, t0, ri, t1, wall_tube_inner, wall_tube_rims, wall_tube_rims});
  s.push_back({ro, t0, ro, t1, wall_tube_outer, wall_tube_rims, wall_tube_rims});
  s.push_back({ri, t0, ro, t0, wall_tube_rims, wall_tube_rims, wall_tube_rims});
  s.push_back({ri, t1, ro, t1, wall_tube_rims, wall_tube_rims, wall_tube_rims});
  return s;
}
// Outside the gas: outside the vessel (with its cone) or inside the tube wall.
auto bed_not_gas(const SpoutBedParams& g) {
  return [g](double r, double z) {
    const double Rv = 0.5 * g.vessel_diameter;
    double R = Rv;
    if (g.cone_bottom_diameter > 0 && g.cone_height > 0 && z < g.cone_height)
      R = 0.5 * g.cone_bottom_diameter + (Rv - 0.5 * g.cone_bottom_diameter) * z / g.cone_height;
    const bool in_vessel = z >= 0 && z <= g.vessel_height && r <= R;
    const double ri = 0.5 * g.tube_inner_diameter;
    const bool in_tube_wall = r >= ri && r <= ri + g.tube_wall_thickness && z >= g.tube_gap &&
                              z <= g.tube_gap + g.tube_length;
    return !in_vessel || in_tube_wall;
  };
}

}  // namespace

// =============================================================================================
// 1. Primitives at hand-computed points

TEMPLATE_TEST_CASE("sdf: HalfSpace at hand-computed points", "[sdf]", double, float) {
  const double tol = SdfTol<TestType>::value;
  const HalfSpace<TestType> hs{pt<TestType>(1, 2, 3), pt<TestType>(0, 0.6, 0.8)};
  // (5,3,4) - (1,2,3) = (4,1,1); . (0,0.6,0.8) = 0.6 + 0.8 = 1.4 (outside, in front)
  check_hit(hs.query(pt<TestType>(5, 3, 4)), 1.4, 0, 0.6, 0.8, 0, tol);
  // (0,0,0) - p0 = (-1,-2,-3); . n = -1.2 - 2.4 = -3.6 (inside)
  check_hit(hs.query(pt<TestType>(0, 0, 0)), -3.6, 0, 0.6, 0.8, 0, tol);
  // p0 + 5.6 (1,0,0) lies on the plane: (5.6,0,0) . n = 0
  check_hit(hs.query(pt<TestType>(1 + 5.6, 2, 3)), 0.0, 0, 0.6, 0.8, 0, tol);
  // p0 + (0,0.8,-0.6) is on the plane (0.48 - 0.48 = 0); + 0.5 n = (0,0.3,0.4) gives phi = 0.5
  check_hit(hs.query(pt<TestType>(1, 2 + 0.8 + 0.3, 3 - 0.6 + 0.4)), 0.5, 0, 0.6, 0.8, 0, tol);
}

TEMPLATE_TEST_CASE("sdf: SolidCylinder at hand-computed points", "[sdf]", double, float) {
  using C = SolidCylinder<TestType>;
  const double tol = SdfTol<TestType>::value;
  const C c{TestType(1), TestType(0), TestType(2)};   // r <= 1, 0 <= z <= 2
  // inside, nearest the side: side 1 - 0.5 = 0.5, caps 1 each -> -0.5, n = +x
  check_hit(c.query(pt<TestType>(0.5, 0, 1)), -0.5, 1, 0, 0, C::side, tol);
  // inside near the top: r = 0.2 -> side 0.8; top 2 - 1.9 = 0.1 -> -0.1
  check_hit(c.query(pt<TestType>(0, 0.2, 1.9)), -0.1, 0, 0, 1, C::top, tol);
  // inside near the bottom: r = 0.5 -> side 0.5; bottom 0.2 -> -0.2, n = -z
  check_hit(c.query(pt<TestType>(0.3, 0.4, 0.2)), -0.2, 0, 0, -1, C::bottom, tol);
  // on the axis, inside: side 1, bottom 0.5, top 1.5 -> -0.5
  check_hit(c.query(pt<TestType>(0, 0, 0.5)), -0.5, 0, 0, -1, C::bottom, tol);
  // on the axis above the top (3 - 2 = 1) and below the bottom (0.25)
  check_hit(c.query(pt<TestType>(0, 0, 3)), 1.0, 0, 0, 1, C::top, tol);
  check_hit(c.query(pt<TestType>(0, 0, -0.25)), 0.25, 0, 0, -1, C::bottom, tol);
  // in front of the side: r = 5 -> 5 - 1 = 4, n = (3,4,0)/5
  check_hit(c.query(pt<TestType>(3, 4, 1)), 4.0, 0.6, 0.8, 0, C::side, tol);
  // in front of the top: r = 0.5 < 1, 2.5 - 2 = 0.5
  check_hit(c.query(pt<TestType>(0.3, 0.4, 2.5)), 0.5, 0, 0, 1, C::top, tol);
  // in front of the bottom: 0 - (-0.7) = 0.7
  check_hit(c.query(pt<TestType>(0, 0.5, -0.7)), 0.7, 0, 0, -1, C::bottom, tol);
  // edge regions (distance to an edge circle; edges count as caps):
  // (2,0,3): dr = 2 - 1 = 1, dz = 3 - 2 = 1 -> sqrt(1 + 1), n = (1,0,1)/sqrt2
  check_hit(c.query(pt<TestType>(2, 0, 3)), s2, 1 / s2, 0, 1 / s2, C::top, tol);
  // (0,-3,-2): dr = 3 - 1 = 2, dz = 0 - (-2) = 2 -> 2 sqrt2, n = (0,-1,-1)/sqrt2
  check_hit(c.query(pt<TestType>(0, -3, -2)), 2 * s2, 0, -1 / s2, -1 / s2, C::bottom, tol);
  // (3,4,-3): dr = 5 - 1 = 4, dz = 3 -> 5; n = (4/5 (3/5, 4/5), -3/5) = (0.48, 0.64, -0.6)
  check_hit(c.query(pt<TestType>(3, 4, -3)), 5.0, 0.48, 0.64, -0.6, C::bottom, tol);
  // on the surface: the side at mid-height
  check_hit(c.query(pt<TestType>(0, 1, 1)), 0.0, 0, 1, 0, C::side, tol);

  // an off-origin cylinder: r <= 0.5, -3 <= z <= -1; (0,0.2,-1.2): side 0.3, top 0.2 -> -0.2
  const C d{TestType(0.5), TestType(-3), TestType(-1)};
  check_hit(d.query(pt<TestType>(0, 0.2, -1.2)), -0.2, 0, 0, 1, C::top, tol);
  // (0.6,0.8,-2.9): r = 1 -> side 0.5, inside z -> 0.5
  check_hit(d.query(pt<TestType>(0.6, 0.8, -2.9)), 0.5, 0.6, 0.8, 0, C::side, tol);
}

TEMPLATE_TEST_CASE("sdf: TubeWall at hand-computed points", "[sdf]", double, float) {
  using T = TubeWall<TestType>;
  const double tol = SdfTol<TestType>::value;
  const T t{TestType(1), TestType(2), TestType(0), TestType(4)};   // 1 <= r <= 2, 0 <= z <= 4
  // in the wall: inner 1.2 - 1 = 0.2, outer 0.8, rims 2 -> -0.2, n points to the axis
  check_hit(t.query(pt<TestType>(1.2, 0, 2)), -0.2, -1, 0, 0, T::inner, tol);
  // in the wall: outer 2 - 1.9 = 0.1, rims >= 1 -> -0.1
  check_hit(t.query(pt<TestType>(0, 1.9, 1)), -0.1, 0, 1, 0, T::outer, tol);
  // in the wall near the top rim: 4 - 3.9 = 0.1, inner/outer 0.5 -> -0.1
  check_hit(t.query(pt<TestType>(1.5, 0, 3.9)), -0.1, 0, 0, 1, T::top_rim, tol);
  // in the wall near the bottom rim: r = 1.6 -> faces 0.6, 0.4; bottom 0.05 -> -0.05
  check_hit(t.query(pt<TestType>(0, -1.6, 0.05)), -0.05, 0, 0, -1, T::bottom_rim, tol);
  // in the bore: r = 0.5 -> 1 - 0.5 = 0.5, n = -(0.3,0.4)/0.5
  check_hit(t.query(pt<TestType>(0.3, 0.4, 2)), 0.5, -0.6, -0.8, 0, T::inner, tol);
  // on the axis: 1 - 0 = 1 (the radial direction is arbitrary there: check |n| only)
  {
    const auto h = t.query(pt<TestType>(0, 0, 1));
    CHECK(double(h.phi) == Approx(1.0).margin(tol));
    CHECK(h.face == T::inner);
    CHECK(double(norm(h.n)) == Approx(1.0).margin(tol));
    CHECK(double(h.n.z) == Approx(0.0).margin(tol));
  }
  // outside: r = 5 -> 5 - 2 = 3
  check_hit(t.query(pt<TestType>(3, 4, 2)), 3.0, 0.6, 0.8, 0, T::outer, tol);
  // above the top rim: 4.7 - 4 = 0.7; below the bottom rim: 0 - (-0.3) = 0.3
  check_hit(t.query(pt<TestType>(1.5, 0, 4.7)), 0.7, 0, 0, 1, T::top_rim, tol);
  check_hit(t.query(pt<TestType>(0, 1.25, -0.3)), 0.3, 0, 0, -1, T::bottom_rim, tol);
  // edge regions (rim edges count as rims):
  // outer-top (3,0,5): dr = 3 - 2 = 1, dz = 5 - 4 = 1 -> sqrt2
  check_hit(t.query(pt<TestType>(3, 0, 5)), s2, 1 / s2, 0, 1 / s2, T::top_rim, tol);
  // inner-top (0.5,0,5): dr = 1 - 0.5 = 0.5 (towards the axis), dz = 1 -> sqrt(1.25)
  const double s125 = std::sqrt(1.25);
  check_hit(t.query(pt<TestType>(0.5, 0, 5)), s125, -0.5 / s125, 0, 1 / s125, T::top_rim, tol);
  // inner-bottom (0,0.7,-0.4): dr = 0.3, dz = 0.4 -> 0.5, n = (0, -0.6, -0.8)
  check_hit(t.query(pt<TestType>(0, 0.7, -0.4)), 0.5, 0, -0.6, -0.8, T::bottom_rim, tol);
  // outer-bottom (2.6,0,-0.8): dr = 0.6, dz = 0.8 -> 1, n = (0.6, 0, -0.8)
  check_hit(t.query(pt<TestType>(2.6, 0, -0.8)), 1.0, 0.6, 0, -0.8, T::bottom_rim, tol);
}

TEMPLATE_TEST_CASE("sdf: CappedCone at hand-computed points", "[sdf]", double, float) {
  using K = CappedCone<TestType>;
  const double tol = SdfTol<TestType>::value;
  SECTION("widening upwards: r = 1 at z = 0 to r = 2 at z = 2") {
    // side line r = 1 + z/2, direction (1,2)/sqrt5, outward normal (2,-1)/sqrt5;
    // signed distance to the line: (r - 1 - z/2) * 2/sqrt5
    const K k{TestType(1), TestType(0), TestType(2), TestType(2)};
    // axis (0,0,0.8): bottom 0.8, top 1.2, side (1 + 0.4) * 2/sqrt5 = 1.25 -> -0.8
    check_hit(k.query(pt<TestType>(0, 0, 0.8)), -0.8, 0, 0, -1, K::bottom, tol);
    // (1.4,0,1): side (1.4 - 1.5) * 2/sqrt5 = -0.2/sqrt5 (foot (1.48, 0.96) on the side); caps 1
    check_hit(k.query(pt<TestType>(1.4, 0, 1)), -0.2 / s5, 2 / s5, 0, -1 / s5, K::side, tol);
    // (0.5,0,1.9): top 0.1, side (0.5 - 1.95) * 2/sqrt5 = -1.30 -> -0.1
    check_hit(k.query(pt<TestType>(0.5, 0, 1.9)), -0.1, 0, 0, 1, K::top, tol);
    // in front of the side: foot (1.5,1) + (sqrt5/2)(2,-1)/sqrt5 = (2.5, 0.5); point
    // (1.5,2,0.5) has r = 2.5: phi = sqrt5/2, n = (2 (0.6,0.8), -1)/sqrt5;
    // the edges are farther: (1,0) at sqrt(2.25 + 0.25), (2,2) at sqrt(0.25 + 2.25)
    check_hit(k.query(pt<TestType>(1.5, 2, 0.5)), s5 / 2, 1.2 / s5, 1.6 / s5, -1 / s5, K::side, tol);
    // above the top cap: r = sqrt2 < 2, 3 - 2 = 1
    check_hit(k.query(pt<TestType>(1, 1, 3)), 1.0, 0, 0, 1, K::top, tol);
    // below the bottom cap: r = 0.6 < 1, 0.5
    check_hit(k.query(pt<TestType>(0.6, 0, -0.5)), 0.5, 0, 0, -1, K::bottom, tol);
    // top edge region: (3,0,3) - (2,0,2) = (1,0,1), between the normals (0,1) and (2,-1):
    // (1,1) = 1.5 (0,1) + 0.5 (2,-1) -> phi = sqrt2; the edge is shared: side or top
    {
      const auto h = k.query(pt<TestType>(3, 0, 3));
      check_hit(h, s2, 1 / s2, 0, 1 / s2, -1, tol);
      CHECK((h.face == K::side || h.face == K::top));
    }
    // bottom edge region: r = 1.5, z = -0.5: (0.5,-0.5) from (1,0) = 0.5 (0,-1) + 0.25 (2,-1)
    // -> sqrt(0.5); n = (0, -1, -1)/sqrt2 (the point has y < 0)
    {
      const auto h = k.query(pt<TestType>(0, -1.5, -0.5));
      check_hit(h, std::sqrt(0.5), 0, -1 / s2, -1 / s2, -1, tol);
      CHECK((h.face == K::side || h.face == K::bottom));
    }
  }
  SECTION("narrowing upwards: r = 2 at z = -1 to r = 0.5 at z = 1") {
    // side from (2,-1) to (0.5,1): direction (-1.5,2)/2.5 = (-0.6,0.8), outward normal (0.8,0.6);
    // radius at z: 2 - 0.75 (z + 1); signed distance (r - R(z)) * 0.8
    const K k{TestType(2), TestType(-1), TestType(0.5), TestType(1)};
    // outside: foot = midpoint (1.25,0) + 1 (0.8,0.6) = (2.05,0.6) -> phi 1;
    // edges farther: (0.5,1) at sqrt(1.55^2 + 0.4^2) = 1.6, (2,-1) at 1.6
    check_hit(k.query(pt<TestType>(2.05, 0, 0.6)), 1.0, 0.8, 0, 0.6, K::side, tol);
    // inside: (0,1.2,-0.4): R = 2 - 0.45 = 1.55 -> side (1.2 - 1.55) 0.8 = -0.28
    // (foot (1.424, -0.232)); bottom 0.6, top 1.4
    check_hit(k.query(pt<TestType>(0, 1.2, -0.4)), -0.28, 0, 0.8, 0.6, K::side, tol);
    // axis near the bottom: 0.1; side R(-0.9) 0.8 = 1.925 * 0.8 = 1.54 -> -0.1
    check_hit(k.query(pt<TestType>(0, 0, -0.9)), -0.1, 0, 0, -1, K::bottom, tol);
    // above the small top cap: r = 0.3 < 0.5, 1.5 - 1 = 0.5; edge (0.5,1) at sqrt(0.29)
    check_hit(k.query(pt<TestType>(0.3, 0, 1.5)), 0.5, 0, 0, 1, K::top, tol);
    // bottom edge region: (2.5,-1.5) - (2,-1) = (0.5,-0.5) = 0.875 (0,-1) + 0.625 (0.8,0.6)
    {
      const auto h = k.query(pt<TestType>(2.5, 0, -1.5));
      check_hit(h, std::sqrt(0.5), 1 / s2, 0, -1 / s2, -1, tol);
      CHECK((h.face == K::side || h.face == K::bottom));
    }
  }
}

// =============================================================================================
// 2-3. Normals against finite differences, exactness against the brute-force distance

TEMPLATE_TEST_CASE("sdf: primitives are exact distances (brute force in the meridian plane)", "[sdf]", double,
                   float) {
  using R = TestType;
  const Settings st = primitive_settings<R>();
  const int n = 1500;
  SECTION("SolidCylinder") {
    const SolidCylinder<R> c{R(1), R(0), R(2)};
    const auto q = [&](const Vec3<R>& p) { return c.query(p); };
    const auto inside = [](double r, double z) { return r < 1 && z > 0 && z < 2; };
    require_stats(compare_with_brute_force<R>(q, cylinder_polygon(1, 0, 2), inside, {2.5, -1.5, 3.5}, 11, n, st), st,
                  0.8);
  }
  SECTION("TubeWall") {
    const TubeWall<R> t{R(1), R(1.5), R(-1), R(2)};
    const auto q = [&](const Vec3<R>& p) { return t.query(p); };
    const auto inside = [](double r, double z) { return r > 1 && r < 1.5 && z > -1 && z < 2; };
    require_stats(compare_with_brute_force<R>(q, tube_polygon(1, 1.5, -1, 2), inside, {2.5, -2.5, 3}, 12, n, st), st,
                  0.8);
  }
  SECTION("CappedCone, widening") {
    const CappedCone<R> k{R(0.5), R(0), R(2), R(1.5)};
    const auto q = [&](const Vec3<R>& p) { return k.query(p); };
    const auto inside = [](double r, double z) { return z > 0 && z < 1.5 && r < 0.5 + 1.5 * z / 1.5; };
    require_stats(compare_with_brute_force<R>(q, cone_polygon(0.5, 0, 2, 1.5), inside, {3, -1.5, 3}, 13, n, st), st,
                  0.8);
  }
  SECTION("CappedCone, narrowing to a point") {
    const CappedCone<R> k{R(1.5), R(-1), R(0), R(1)};
    const auto q = [&](const Vec3<R>& p) { return k.query(p); };
    const auto inside = [](double r, double z) { return z > -1 && z < 1 && r < 1.5 - 0.75 * (z + 1); };
    require_stats(compare_with_brute_force<R>(q, cone_polygon(1.5, -1, 0, 1), inside, {2.5, -2.5, 2.5}, 14, n, st), st,
                  0.7);
  }
  SECTION("CappedCone, a cylinder (r0 = r1)") {
    const CappedCone<R> k{R(1), R(0), R(1), R(2)};
    const auto q = [&](const Vec3<R>& p) { return k.query(p); };
    const auto inside = [](double r, double z) { return r < 1 && z > 0 && z < 2; };
    require_stats(compare_with_brute_force<R>(q, cone_polygon(1, 0, 1, 2), inside, {2.5, -1.5, 3.5}, 15, n, st), st,
                  0.8);
  }
}

TEST_CASE("sdf: HalfSpace is exact (distance by the tetrahedron volume)", "[sdf]") {
  // a plane through a, b, c; distance of p = |det(a - p, b - p, c - p)| / |(b - a) x (c - a)|,
  // with the sign of the orientation of the triangle (counter-clockwise seen from +n)
  const Vec3<double> a{1, 2, 3}, b{3, 1, 4}, c{0, 4, 2};
  const Vec3<double> ncr = cross(b - a, c - a);
  const double area2 = norm(ncr);
  const HalfSpace<double> hs{a, ncr * (1.0 / area2)};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-5, 5);
  double err = 0, n_err = 0, fd_err = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3<double> p{u(rng), u(rng), u(rng)};
    const double det = dot(a - p, cross(b - p, c - p));
    const double ref = -det / area2;   // det > 0 when p is below (on the -n side of) the triangle
    const auto h = hs.query(p);
    err = std::max(err, std::abs(h.phi - ref));
    n_err = std::max(n_err, norm(h.n - ncr * (1.0 / area2)));
    const double e = 1e-6;
    const Vec3<double> fd{(hs.query(p + Vec3<double>{e, 0, 0}).phi - hs.query(p - Vec3<double>{e, 0, 0}).phi) / (2 * e),
                          (hs.query(p + Vec3<double>{0, e, 0}).phi - hs.query(p - Vec3<double>{0, e, 0}).phi) / (2 * e),
                          (hs.query(p + Vec3<double>{0, 0, e}).phi - hs.query(p - Vec3<double>{0, 0, e}).phi) / (2 * e)};
    fd_err = std::max(fd_err, norm(fd - h.n));
  }
  CHECK(err <= 1e-12);
  CHECK(n_err <= 1e-15);
  CHECK(fd_err <= 1e-8);
  // sanity of the reference's sign: a + n is 1 above the plane
  CHECK(-dot(a - (a + hs.n), cross(b - (a + hs.n), c - (a + hs.n))) / area2 == Approx(1.0));
}

TEST_CASE("sdf: analytic normals equal the central-difference gradient, |grad phi| = 1", "[sdf]") {
  // compare_with_brute_force with fd_h > 0: at points whose nearest boundary point is unique by
  // a margin (away from the medial axes and from the axis of revolution), the central
  // difference (h = 1e-6) of phi has norm 1 within 1e-6 and equals n within 1e-6.
  const Settings st = primitive_settings<double>();
  REQUIRE(st.fd_h > 0);
  const int n = 1500;
  {
    INFO("SolidCylinder");
    const SolidCylinder<double> c{0.8, -0.5, 1.0};
    const auto q = [&](const Vec3<double>& p) { return c.query(p); };
    const auto inside = [](double r, double z) { return r < 0.8 && z > -0.5 && z < 1.0; };
    require_stats(compare_with_brute_force<double>(q, cylinder_polygon(0.8, -0.5, 1.0), inside, {2, -2, 2.5}, 31, n, st),
                  st, 0.8);
  }
  {
    INFO("TubeWall");
    const TubeWall<double> t{0.4, 0.9, 0.0, 1.2};
    const auto q = [&](const Vec3<double>& p) { return t.query(p); };
    const auto inside = [](double r, double z) { return r > 0.4 && r < 0.9 && z > 0 && z < 1.2; };
    require_stats(compare_with_brute_force<double>(q, tube_polygon(0.4, 0.9, 0, 1.2), inside, {1.5, -0.8, 2}, 32, n, st),
                  st, 0.8);
  }
  {
    INFO("CappedCone");
    const CappedCone<double> k{1.2, 0.0, 0.3, 1.0};
    const auto q = [&](const Vec3<double>& p) { return k.query(p); };
    const auto inside = [](double r, double z) { return z > 0 && z < 1 && r < 1.2 - 0.9 * z; };
    require_stats(compare_with_brute_force<double>(q, cone_polygon(1.2, 0, 0.3, 1), inside, {2, -1, 2}, 33, n, st), st,
                  0.7);
  }
}

// =============================================================================================
// 4. CSG

TEMPLATE_TEST_CASE("sdf: CSG operators pick the right operand, relabel faces, flip for subtraction", "[sdf]",
                   double, float) {
  using R = TestType;
  const double tol = SdfTol<R>::value;
  // A = {z < 0}, B = {x < 1}
  const HalfSpace<R> A{pt<R>(0, 0, 0), pt<R>(0, 0, 1)};
  const HalfSpace<R> B{pt<R>(1, 0, 0), pt<R>(1, 0, 0)};
  const int wa[1] = {7}, wb[1] = {9};
  const auto ha = [&](const Vec3<R>& p) { return with_wall(A.query(p), wa); };
  const auto hb = [&](const Vec3<R>& p) { return with_wall(B.query(p), wb); };
  {
    const Vec3<R> p = pt<R>(0.5, 0, -2);   // phi_A = -2, phi_B = 0.5 - 1 = -0.5
    check_hit(csg_union(ha(p), hb(p)), -2.0, 0, 0, 1, 7, tol);          // min: A
    check_hit(csg_union(hb(p), ha(p)), -2.0, 0, 0, 1, 7, tol);          // symmetric
    check_hit(csg_intersection(ha(p), hb(p)), -0.5, 1, 0, 0, 9, tol);   // max: B
    check_hit(csg_intersection(hb(p), ha(p)), -0.5, 1, 0, 0, 9, tol);
    // A - B: max(phi_A, -phi_B) = max(-2, 0.5) = 0.5 from the complement of B: n = -x, face 9
    check_hit(csg_subtraction(ha(p), hb(p)), 0.5, -1, 0, 0, 9, tol);
    // B - A: max(-0.5, 2) = 2 from the complement of A: n = -z, face 7
    check_hit(csg_subtraction(hb(p), ha(p)), 2.0, 0, 0, -1, 7, tol);
    check_hit(csg_complement(ha(p)), 2.0, 0, 0, -1, 7, tol);
  }
  {
    const Vec3<R> p = pt<R>(3, 0, -0.5);   // phi_A = -0.5, phi_B = 2
    check_hit(csg_union(ha(p), hb(p)), -0.5, 0, 0, 1, 7, tol);
    check_hit(csg_intersection(ha(p), hb(p)), 2.0, 1, 0, 0, 9, tol);
    // A - B: max(-0.5, -2) = -0.5: inside A - B, from A
    check_hit(csg_subtraction(ha(p), hb(p)), -0.5, 0, 0, 1, 7, tol);
  }
  // with_wall maps every face of a multi-face primitive through its table
  {
    const SolidCylinder<R> c{R(1), R(0), R(2)};
    const int table[3] = {10, 11, 12};   // side, bottom, top
    CHECK(with_wall(c.query(pt<R>(0.9, 0, 1)), table).face == 10);
    CHECK(with_wall(c.query(pt<R>(0, 0, 0.1)), table).face == 11);
    CHECK(with_wall(c.query(pt<R>(0, 0, 1.9)), table).face == 12);
    const TubeWall<R> t{R(1), R(2), R(0), R(4)};
    const int ttable[4] = {20, 21, 22, 23};   // inner, outer, bottom rim, top rim
    CHECK(with_wall(t.query(pt<R>(0.5, 0, 2)), ttable).face == 20);
    CHECK(with_wall(t.query(pt<R>(2.5, 0, 2)), ttable).face == 21);
    CHECK(with_wall(t.query(pt<R>(1.5, 0, -1)), ttable).face == 22);
    CHECK(with_wall(t.query(pt<R>(1.5, 0, 5)), ttable).face == 23);
    // relabelling keeps phi and n
    const auto h0 = t.query(pt<R>(0.5, 0, 2)), h1 = with_wall(h0, ttable);
    CHECK(h1.phi == h0.phi);
    CHECK(h1.n.x == h0.n.x);
  }
}

TEST_CASE("sdf: cylinder minus cylinder is the tube wall: exact inside, a lower bound outside", "[sdf]") {
  // A = {r <= 2, 0 <= z <= 2}, B = {r <= 1, -1 <= z <= 3}: A - B = {1 <= r <= 2, 0 <= z <= 2}.
  // Inside, max(phi_A, -phi_B) is exact (phi, n, face against the tube's polygon, and FD);
  // outside it is a lower bound. B's caps never bound A - B: label them 99 to catch their use.
  using T = TubeWall<double>;
  const SolidCylinder<double> A{2, 0, 2}, B{1, -1, 3};
  const int wa[3] = {T::outer, T::bottom_rim, T::top_rim}, wb[3] = {T::inner, 99, 99};
  const auto q = [&](const Vec3<double>& p) { return csg_subtraction(with_wall(A.query(p), wa), with_wall(B.query(p), wb)); };
  const auto inside = [](double r, double z) { return r > 1 && r < 2 && z > 0 && z < 2; };
  Settings st = primitive_settings<double>();
  st.bound_side = +1;
  require_stats(compare_with_brute_force<double>(q, tube_polygon(1, 2, 0, 2), inside, {3, -1.5, 3.5}, 41, 2000, st), st,
                0.5, 0.05);
  // and with the points inside the wall only (its bounding box, most samples inside)
  require_stats(compare_with_brute_force<double>(q, tube_polygon(1, 2, 0, 2), inside, {2, 0, 2}, 42, 1500, st), st, 0.3);
  // hand-computed: (1.2,0,1): phi_A = -0.8, phi_B = 0.2 -> max(-0.8, -0.2) = -0.2 from B's
  // complement: n = -(+x) = -x, face inner
  check_hit(q(Vec3<double>{1.2, 0, 1}), -0.2, -1, 0, 0, T::inner, 1e-12);
  // (0.5,0,1) in the hole: phi_A = -1.5, -phi_B = 0.5 -> 0.5 (exact here), n = -x
  check_hit(q(Vec3<double>{0.5, 0, 1}), 0.5, -1, 0, 0, T::inner, 1e-12);
}

// =============================================================================================
// 5. The spout-fluid bed

TEMPLATE_TEST_CASE("sdf: SpoutBed (defaults) at hand-computed points", "[sdf]", double, float) {
  // Rv = 0.075, H = 0.6, tube r_in = 0.025, r_out = 0.028, z from 0.015 to 0.215.
  using R = TestType;
  const double tol = std::is_same<R, float>::value ? 2e-6 : 1e-12;
  const SpoutBed<R> bed{SpoutBedParams{}};
  // annulus near the vessel wall: 0.075 - 0.07 = 0.005; tube outer 0.042; caps 0.3
  check_hit(bed.query(pt<R>(0.07, 0, 0.3)), 0.005, -1, 0, 0, wall_vessel, tol);
  // inside the tube near its inner face: 0.025 - 0.021 = 0.004 (n towards the axis); caps >= 0.1
  check_hit(bed.query(pt<R>(0, 0.021, 0.1)), 0.004, 0, -1, 0, wall_tube_inner, tol);
  // annulus near the tube outer face: 0.03 - 0.028 = 0.002; vessel 0.045
  check_hit(bed.query(pt<R>(0.03, 0, 0.1)), 0.002, 1, 0, 0, wall_tube_outer, tol);
  // just above the top rim: 0.22 - 0.215 = 0.005 (r = 0.0265 within the wall)
  check_hit(bed.query(pt<R>(0.0265, 0, 0.22)), 0.005, 0, 0, 1, wall_tube_rims, tol);
  // just below the bottom rim: 0.015 - 0.012 = 0.003; distributor 0.012
  check_hit(bed.query(pt<R>(0, 0.027, 0.012)), 0.003, 0, 0, -1, wall_tube_rims, tol);
  // above the distributor far from the tube: 0.004; vessel 0.025; tube bottom-outer edge
  // sqrt(0.022^2 + 0.011^2) = 0.0246
  check_hit(bed.query(pt<R>(0.05, 0, 0.004)), 0.004, 0, 0, 1, wall_distributor, tol);
  // just below the lid: 0.6 - 0.59 = 0.01; vessel 0.075 - 0.01414 = 0.061
  check_hit(bed.query(pt<R>(0.01, 0.01, 0.59)), 0.01, 0, 0, -1, wall_top, tol);
  // tube outer-top edge from the annulus: (0.031, 0.219) - (0.028, 0.215) = (0.003, 0.004) -> 0.005
  check_hit(bed.query(pt<R>(0.031, 0, 0.219)), 0.005, 0.6, 0, 0.8, wall_tube_rims, tol);
  // on the axis in the gap: distributor 0.005, rim edge (0.025, 0.015) at 0.0269
  check_hit(bed.query(pt<R>(0, 0, 0.005)), 0.005, 0, 0, 1, wall_distributor, tol);
  // outside the gas: in the tube wall (inner 0.001, outer 0.002) -> -0.001, and outside the vessel
  check_hit(bed.query(pt<R>(0.026, 0, 0.1)), -0.001, -1, 0, 0, wall_tube_inner, tol);
  check_hit(bed.query(pt<R>(0, 0.0275, 0.2)), -0.0005, 0, 1, 0, wall_tube_outer, tol);
  check_hit(bed.query(pt<R>(0.08, 0, 0.3)), -0.005, -1, 0, 0, wall_vessel, tol);
  check_hit(bed.query(pt<R>(0, 0, 0.65)), -0.05, 0, 0, -1, wall_top, tol);
  check_hit(bed.query(pt<R>(0.01, 0, -0.01)), -0.01, 0, 0, 1, wall_distributor, tol);
  CHECK(double(bed.phi(pt<R>(0.07, 0, 0.3))) == Approx(0.005).margin(tol));
}

TEMPLATE_TEST_CASE("sdf: SpoutBed with a conical bottom at hand-computed points", "[sdf]", double, float) {
  // Rb = 0.05 at z = 0 widening to Rv = 0.075 at z = 0.1: slope 0.025/0.1 = 0.25,
  // the slanted line r = 0.05 + 0.25 z; distance to it |0.05 + 0.25 z - r| / sqrt(1 + 0.0625)
  // = |...| * 4/sqrt17; its outward normal (4, -1)/sqrt17, into the gas (-4, 1)/sqrt17.
  using R = TestType;
  // float: the slanted-side normal divides float rounding of the coordinates (~5e-9) by phi
  const double tol = std::is_same<R, float>::value ? 2e-6 : 1e-12;
  const double ntol = std::is_same<R, float>::value ? 2e-5 : 1e-12;
  SpoutBedParams g;
  g.cone_bottom_diameter = 0.1;
  g.cone_height = 0.1;
  const SpoutBed<R> bed{g};
  const double s17 = std::sqrt(17.0);
  // (0.06,0,0.05): R(0.05) = 0.0625 -> (0.0625 - 0.06) 4/sqrt17 = 0.01/sqrt17 = 0.002425;
  // foot (0.06235, 0.04941) within the cone; tube outer 0.032, distributor 0.05
  check_hit(bed.query(pt<R>(0.06, 0, 0.05)), 0.01 / s17, -4 / s17, 0, 1 / s17, wall_vessel, tol, ntol);
  // the same in another azimuth: (0, -0.06, 0.05): n = (0, +4, 1)/sqrt17
  check_hit(bed.query(pt<R>(0, -0.06, 0.05)), 0.01 / s17, 0, 4 / s17, 1 / s17, wall_vessel, tol, ntol);
  // above cone_height the cylinder is nearer: (0.072,0,0.15): cylinder 0.003; the extended cone
  // R(0.15) = 0.0875 at (0.0875 - 0.072) 4/sqrt17 = 0.0150
  check_hit(bed.query(pt<R>(0.072, 0, 0.15)), 0.003, -1, 0, 0, wall_vessel, tol, ntol);
  // just above the junction (0.074, 0, 0.101): cylinder 0.001, cone (0.07525 - 0.074) 4/sqrt17 = 0.00121
  check_hit(bed.query(pt<R>(0.074, 0, 0.101)), 0.001, -1, 0, 0, wall_vessel, tol, ntol);
  // near the distributor inside the cone: (0.045,0,0.002): 0.002; cone (0.0505 - 0.045) 4/sqrt17 = 0.0053
  check_hit(bed.query(pt<R>(0.045, 0, 0.002)), 0.002, 0, 0, 1, wall_distributor, tol, ntol);
  // outside the cone but inside the cylinder: (0.07,0,0.02): R = 0.055, (0.07 - 0.055) 4/sqrt17
  // = 0.06/sqrt17, foot (0.05588, 0.02353) within the cone -> phi = -0.06/sqrt17, n into the gas
  check_hit(bed.query(pt<R>(0.07, 0, 0.02)), -0.06 / s17, -4 / s17, 0, 1 / s17, wall_vessel, tol, ntol);
  // the tube still works: annulus near its outer face, 0.03 - 0.028
  check_hit(bed.query(pt<R>(0.03, 0, 0.1)), 0.002, 1, 0, 0, wall_tube_outer, tol, ntol);
}

TEST_CASE("sdf: SpoutBed is the exact distance over the gas (brute force), flat and conical", "[sdf]") {
  // double: phi to 1e-12 in the gas and in the tube wall / outside the flat vessel; outside the
  // conical vessel a lower bound. Wall ids, normals against the nearest-point gradient and
  // against central differences (h = 1e-7) at points clear of kinks by 1e-5.
  const Settings st{1e-12, 1e-9, 1e-5, 1e-5, 1e-7, 1e-6, 0.0, 0};
  SECTION("flat bottom (defaults)") {
    const SpoutBedParams g;
    const SpoutBed<double> bed{g};
    const auto q = [&](const Vec3<double>& p) { return bed.query(p); };
    require_stats(compare_with_brute_force<double>(q, bed_polygon(g), bed_not_gas(g), {0.09, -0.03, 0.63}, 51, 2000, st),
                  st, 0.8);
    // around the tube, where its faces, rims and edges are nearest
    require_stats(compare_with_brute_force<double>(q, bed_polygon(g), bed_not_gas(g), {0.035, 0.0, 0.23}, 52, 2000, st),
                  st, 0.7);
  }
  SECTION("conical bottom") {
    SpoutBedParams g;
    g.cone_bottom_diameter = 0.1;
    g.cone_height = 0.1;
    const SpoutBed<double> bed{g};
    const auto q = [&](const Vec3<double>& p) { return bed.query(p); };
    Settings sc = st;
    sc.bound_side = -1;
    require_stats(compare_with_brute_force<double>(q, bed_polygon(g), bed_not_gas(g), {0.09, -0.03, 0.63}, 53, 2000, sc),
                  sc, 0.7);
    require_stats(compare_with_brute_force<double>(q, bed_polygon(g), bed_not_gas(g), {0.08, 0.0, 0.15}, 54, 2000, sc),
                  sc, 0.7);
  }
  SECTION("float, flat bottom: phi to 1e-6") {
    const SpoutBedParams g;
    const SpoutBed<float> bed{g};
    const auto q = [&](const Vec3<float>& p) { return bed.query(p); };
    const Settings sf{1e-6, 1e-4, 1e-5, 1e-5, 0.0, 0.0, 2e-3, 0};
    require_stats(compare_with_brute_force<float>(q, bed_polygon(g), bed_not_gas(g), {0.09, -0.03, 0.63}, 55, 2000, sf),
                  sf, 0.3);
  }
}

// =============================================================================================
// 6. Zones

TEMPLATE_TEST_CASE("sdf: SpoutBed::zone", "[sdf]", double, float) {
  using R = TestType;
  const SpoutBed<R> bed{SpoutBedParams{}};   // tube 0.015 <= z <= 0.215, r_in 0.025
  CHECK(bed.zone(pt<R>(0, 0, 0.1)) == zone_tube);
  CHECK(bed.zone(pt<R>(0.015, 0.015, 0.2)) == zone_tube);     // r = 0.0212 < 0.025
  CHECK(bed.zone(pt<R>(0.05, 0, 0.1)) == zone_annulus);
  CHECK(bed.zone(pt<R>(0, -0.07, 0.02)) == zone_annulus);
  CHECK(bed.zone(pt<R>(0.0265, 0, 0.1)) == zone_annulus);      // in the tube wall: annulus side
  CHECK(bed.zone(pt<R>(0, 0, 0.01)) == zone_gap);
  CHECK(bed.zone(pt<R>(0.06, 0, 0.005)) == zone_gap);
  CHECK(bed.zone(pt<R>(0, 0, 0.3)) == zone_fountain);
  CHECK(bed.zone(pt<R>(0.07, 0, 0.5)) == zone_fountain);
  CHECK(zone_name(zone_tube) == std::string("draft_tube"));
  CHECK(zone_name(zone_fountain) == std::string("fountain"));
  CHECK(wall_name(wall_tube_rims) == std::string("tube_rims"));
  CHECK(wall_name(num_walls) == std::string("none"));
}
