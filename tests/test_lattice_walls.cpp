// test_lattice_walls.cpp: the lattice next to the flagship's thin draft-tube wall and at its
// inlets. The sampler and the two-way deposit never reach across the tube wall (a step field
// read on both sides; the segment test against the SDF sampled densely; momentum balance), and
// the inlets deliver the specified flow (mass growth of a closed vessel; flux through a plane
// above the distributor of the running lattice), on the flagship lattice and a coarser one.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gas_lattice.hpp"
#include "lattice_coupling.hpp"
#include "lattice_solver.hpp"
#include "spout_bed.hpp"

// Host-side geometry and lattices driven on the host backends, as in test_lattice.cpp.
#if !defined(KOKKOS_ENABLE_CUDA)

using namespace spoutflow;

namespace {

using Mem = Kokkos::DefaultExecutionSpace::memory_space;
constexpr double pi = 3.14159265358979323846;

SpoutBedParams wurster_geometry() {   // scenes/wurster.toml [geometry]
  SpoutBedParams g;
  g.vessel_diameter = 0.15;
  g.vessel_height = 0.60;
  g.tube_inner_diameter = 0.050;
  g.tube_wall_thickness = 0.003;
  g.tube_length = 0.20;
  g.tube_gap = 0.015;
  g.nozzle_diameter = 0.030;
  return g;
}

// Cell-centre coordinates of cell c.
Vec3<double> centre_of(const LatticeDims& d, const double (&o)[3], double dx, int c) {
  const int i = c % d.nx, j = (c / d.nx) % d.ny, k = c / (d.nx * d.ny);
  return {o[0] + (i + 0.5) * dx, o[1] + (j + 0.5) * dx, o[2] + (k + 0.5) * dx};
}

// Points in the gas: outside the tube (r_out < r, beside it), inside (r < r_in, away from its
// ends), at every azimuth and at distances from 1e-4 m to 2 cells from the wall.
struct SidePoints {
  std::vector<Vec3<double>> outside, inside;
};
SidePoints side_points(const SpoutBed<double>& bed, double dx) {
  SidePoints s;
  const double ri = bed.tube.r_in, ro = bed.tube.r_out, z0 = bed.tube.z0, z1 = bed.tube.z1;
  for (int a = 0; a < 97; ++a) {
    const double th = 2.0 * pi * (a + 0.37) / 97.0;
    for (int n = 0; n < 12; ++n) {
      const double gap = 1e-4 + (2.0 * dx - 1e-4) * n / 11.0;
      for (int m = 0; m < 9; ++m) {
        const double zo = z0 + (z1 - z0) * (m + 0.5) / 9.0;          // beside the tube, end to end
        const double zi = z0 + 2.0 * dx + (z1 - z0 - 4.0 * dx) * m / 8.0;   // inside, >= 2 cells from the ends
        s.outside.push_back({(ro + gap) * std::cos(th), (ro + gap) * std::sin(th), zo});
        if (ri - gap > 0) s.inside.push_back({(ri - gap) * std::cos(th), (ri - gap) * std::sin(th), zi});
      }
    }
  }
  return s;
}

template <class Gas>
std::vector<double> sample_uz(const Gas& g, const std::vector<Vec3<double>>& pts) {
  const int n = int(pts.size());
  Kokkos::View<double* [3], Mem> x("x", n);
  Kokkos::View<double*, Mem> v("v", n);
  auto xh = Kokkos::create_mirror_view(x);
  for (int p = 0; p < n; ++p) { xh(p, 0) = pts[p].x; xh(p, 1) = pts[p].y; xh(p, 2) = pts[p].z; }
  Kokkos::deep_copy(x, xh);
  Kokkos::parallel_for("test::sample_uz", n, KOKKOS_LAMBDA(const int p) { v(p) = g.velocity({x(p, 0), x(p, 1), x(p, 2)}).z; });
  auto vh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<double>(vh.data(), vh.data() + n);
}

}  // namespace

TEST_CASE("lattice: the sampler reads no gas across the draft-tube wall", "[lattice]") {
  const SpoutBedParams gp = wurster_geometry();
  const double dx = 0.15 / 24;   // the flagship lattice: the 3 mm wall is 0.48 cells
  const SpoutBed<double> bed(gp);
  const auto geom = build_lattice_geometry<double, Mem>(bed, LatticeBox::around(gp, dx), LatticeInlet{}, 1.0);
  const double ri = bed.tube.r_in, ro = bed.tube.r_out, z0 = bed.tube.z0, z1 = bed.tube.z1;
  // Two step fields (lattice units, physical = lattice here): u_z = 1 in the tube's cells, or
  // in the annulus's cells beside the tube; 0 elsewhere.
  CellVectorView<double, Mem> tube("tube", geom.dims.ncell(), 3), annulus("annulus", geom.dims.ncell(), 3);
  {
    auto th = Kokkos::create_mirror_view(tube), ah = Kokkos::create_mirror_view(annulus);
    for (int c = 0; c < int(geom.dims.ncell()); ++c) {
      const Vec3<double> p = centre_of(geom.dims, geom.origin, dx, c);
      const double r = std::sqrt(p.x * p.x + p.y * p.y);
      const bool beside = p.z > z0 && p.z < z1;
      for (int d = 0; d < 3; ++d) th(c, d) = ah(c, d) = 0.0;
      th(c, 2) = beside && r < ri ? 1.0 : 0.0;
      ah(c, 2) = beside && r > ro ? 1.0 : 0.0;
    }
    Kokkos::deep_copy(tube, th);
    Kokkos::deep_copy(annulus, ah);
  }
  const auto occ = TubeOcclusion<double>::of(bed, dx);
  const auto exec = Kokkos::DefaultExecutionSpace();
  auto gt = make_gas_lattice<LatticeTrilinear>(exec, geom.dims, geom.origin, dx, geom.flags, tube, 1.0, occ);
  auto ga = make_gas_lattice<LatticeTrilinear>(exec, geom.dims, geom.origin, dx, geom.flags, annulus, 1.0, occ);
  auto gtn = make_gas_lattice<LatticeNearest>(exec, geom.dims, geom.origin, dx, geom.flags, tube, 1.0, occ);
  auto gan = make_gas_lattice<LatticeNearest>(exec, geom.dims, geom.origin, dx, geom.flags, annulus, 1.0, occ);
  const SidePoints pts = side_points(bed, dx);

  // The tube's gas seen from outside, and the annulus's from inside: nothing, to round-off.
  const std::vector<double> out_t = sample_uz(gt, pts.outside), in_a = sample_uz(ga, pts.inside);
  const std::vector<double> out_tn = sample_uz(gtn, pts.outside), in_an = sample_uz(gan, pts.inside);
  double leak_out = 0, leak_in = 0;
  for (std::size_t p = 0; p < out_t.size(); ++p) leak_out = std::fmax(leak_out, std::fabs(out_t[p]) + std::fabs(out_tn[p]));
  for (std::size_t p = 0; p < in_a.size(); ++p) leak_in = std::fmax(leak_in, std::fabs(in_a[p]) + std::fabs(in_an[p]));
  {   // for reference, the stencil without the wall test (the sampler before it had one)
    const auto none = TubeOcclusion<double>::none();
    const auto o = sample_uz(make_gas_lattice<LatticeTrilinear>(exec, geom.dims, geom.origin, dx, geom.flags, tube, 1.0, none), pts.outside);
    const auto i = sample_uz(make_gas_lattice<LatticeTrilinear>(exec, geom.dims, geom.origin, dx, geom.flags, annulus, 1.0, none), pts.inside);
    double mo = 0, xo = 0, mi = 0, xi = 0;
    for (double v : o) { mo += v / o.size(); xo = std::fmax(xo, v); }
    for (double v : i) { mi += v / i.size(); xi = std::fmax(xi, v); }
    std::printf("[lattice] tube wall, without the wall test: outside reads %.3f of the tube's gas on average (max %.3f), "
                "inside %.3f of the annulus's (max %.3f)\n", mo, xo, mi, xi);
  }
  INFO(out_t.size() << " points outside, " << in_a.size() << " inside");
  CHECK(leak_out < 1e-12);
  CHECK(leak_in < 1e-12);
  // Its own side's gas: the full 1 wherever the point is a particle radius (0.5 mm) or more
  // from the wall (closer, a point may see no centre at all and read 0, the wall's velocity).
  const std::vector<double> out_a = sample_uz(ga, pts.outside), in_t = sample_uz(gt, pts.inside);
  int own = 0, none = 0;
  for (int side = 0; side < 2; ++side) {
    const auto& P = side ? pts.inside : pts.outside;
    const auto& v = side ? in_t : out_a;
    for (std::size_t p = 0; p < P.size(); ++p) {
      const double phi = bed.phi(P[p]);
      if (std::fabs(v[p]) < 1e-12) ++none;
      if (phi < 5e-4) continue;
      ++own;
      CHECK(v[p] == Approx(1.0).margin(1e-12));
    }
  }
  std::printf("[lattice] tube wall: %d points a particle radius or more from it read their own side's gas; "
              "%d of all %zu read 0 (none reachable)\n", own, none, pts.outside.size() + pts.inside.size());
  // Below the rim (the gap) the gas flows under the wall: points there reach both sides.
  std::vector<Vec3<double>> gap;
  for (int a = 0; a < 97; ++a)
    for (int n = 0; n < 5; ++n)
      for (int m = 0; m < 5; ++m) {
        const double th = 2.0 * pi * (a + 0.37) / 97.0, r = ri + (ro - ri) * (n + 0.5) / 5.0;
        gap.push_back({r * std::cos(th), r * std::sin(th), z0 - dx * (m + 0.5) / 5.0});
      }
  const std::vector<double> gt_gap = sample_uz(gt, gap), ga_gap = sample_uz(ga, gap);
  int both = 0;
  for (std::size_t p = 0; p < gap.size(); ++p) {
    CHECK(gt_gap[p] >= 0.0);
    CHECK(ga_gap[p] >= 0.0);
    CHECK(gt_gap[p] + ga_gap[p] <= 1.0 + 1e-12);
    both += gt_gap[p] > 0.05 && ga_gap[p] > 0.05;
  }
  std::printf("[lattice] tube wall: %d of %zu points in the gap under the wall read both sides\n", both, gap.size());
  CHECK(both > 0);
}

TEST_CASE("lattice: the stencil's wall test agrees with the bed's SDF sampled along the segment", "[lattice]") {
  const SpoutBedParams gp = wurster_geometry();
  const double dx = 0.15 / 24;
  const SpoutBed<double> bed(gp);
  const auto occ = TubeOcclusion<double>::of(bed, dx);
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double rmid = 0.5 * (bed.tube.r_in + bed.tube.r_out);
  int tested = 0, crossing = 0, grazing = 0;
  const int ns = 4000;   // samples per segment: 2.7 um apart at most
  while (tested < 6000) {
    // a gas point within 2 cells of the wall (ends and gap included), and a stencil corner offset
    const double th = 2.0 * pi * u01(rng), r = rmid + (u01(rng) - 0.5) * 2.5 * dx;
    const double z = bed.tube.z0 - 2.0 * dx + u01(rng) * (bed.tube.z1 - bed.tube.z0 + 4.0 * dx);
    const Vec3<double> a{r * std::cos(th), r * std::sin(th), z};
    const Vec3<double> d{(u01(rng) * 2.0 - 1.0) * dx, (u01(rng) * 2.0 - 1.0) * dx, (u01(rng) * 2.0 - 1.0) * dx};
    if (!(bed.phi(a) > 0.0) || !(bed.phi(a + d) > 0.0)) continue;
    ++tested;
    double phimin = 1e30;
    for (int s = 0; s <= ns; ++s) phimin = std::fmin(phimin, bed.phi(a + d * (double(s) / ns)));
    const bool sdf_cross = phimin <= 0.0, occ_cross = occ.crosses(a, d);
    crossing += occ_cross;
    if (occ_cross && !sdf_cross && phimin < norm(d) / ns) { ++grazing; continue; }   // chord shorter than the sampling
    INFO("a = (" << a.x << ", " << a.y << ", " << a.z << "), d = (" << d.x << ", " << d.y << ", " << d.z
                 << "), min phi along it " << phimin);
    CHECK(occ_cross == sdf_cross);
    if (sdf_cross) CHECK(occ.near(a));   // the cheap pre-test never skips a crossing
  }
  std::printf("[lattice] stencil wall test: %d segments, %d cross the tube wall, %d grazing\n", tested, crossing, grazing);
  CHECK(crossing > 300);   // the sample does test crossings
  CHECK(grazing < 5);
}

TEST_CASE("lattice: a two-way deposit lands on its own side of the tube wall and gives the whole force", "[lattice]") {
  const SpoutBedParams gp = wurster_geometry();
  const double dx = 0.15 / 24;
  const SpoutBed<double> bed(gp);
  const auto geom = build_lattice_geometry<double, Mem>(bed, LatticeBox::around(gp, dx), LatticeInlet{}, 1.0);
  const double ri = bed.tube.r_in, ro = bed.tube.r_out;
  const SidePoints pts = side_points(bed, dx);
  const double to_lattice = 2.5e6;   // any N -> lattice factor: the test sums forces
  const auto occ = TubeOcclusion<double>::of(bed, dx);
  for (int side = 0; side < 2; ++side) {
    std::vector<Vec3<double>> P;
    for (const auto& p : side ? pts.inside : pts.outside)
      if (bed.phi(p) >= 5e-4) P.push_back(p);   // particle centres, a radius from the wall
    const int np = int(P.size());
    Kokkos::View<double* [6], Mem> pf("pf", np);
    auto h = Kokkos::create_mirror_view(pf);
    std::mt19937 rng(3 + side);
    std::uniform_real_distribution<double> d(-1, 1);
    double Fsum[3] = {0, 0, 0};
    for (int p = 0; p < np; ++p) {
      h(p, 0) = P[p].x; h(p, 1) = P[p].y; h(p, 2) = P[p].z;
      for (int k = 0; k < 3; ++k) { h(p, 3 + k) = 1e-6 * d(rng); Fsum[k] += h(p, 3 + k); }
    }
    Kokkos::deep_copy(pf, h);
    auto dep = make_force_deposit<double>(geom.dims, geom.origin, dx, geom.flags, to_lattice, occ);
    Kokkos::parallel_for("test::deposit", np, KOKKOS_LAMBDA(const int p) {
      dep.deposit({pf(p, 0), pf(p, 1), pf(p, 2)}, {pf(p, 3), pf(p, 4), pf(p, 5)});
    });
    CellVectorView<double, Mem> force("force", geom.dims.ncell(), 3);
    finish_force_deposit(Kokkos::DefaultExecutionSpace(), dep, force);
    Kokkos::fence();
    auto fh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), force);
    double total[3] = {0, 0, 0}, across = 0;
    for (int c = 0; c < int(geom.dims.ncell()); ++c) {
      const Vec3<double> x = centre_of(geom.dims, geom.origin, dx, c);
      const double r = std::sqrt(x.x * x.x + x.y * x.y);
      const bool other = x.z > bed.tube.z0 && x.z < bed.tube.z1 && (side ? r > ro : r < ri);
      for (int k = 0; k < 3; ++k) {
        total[k] += fh(c, k) / to_lattice;
        if (other) across += std::fabs(fh(c, k));
      }
    }
    auto lost = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dep.lost);
    INFO((side ? "inside" : "outside") << ": " << np << " deposits");
    CHECK(lost(0) == 0);
    CHECK(across == 0.0);
    // momentum balance: the gas gets the particles' whole drag (fixed point: 2^-50 per corner)
    for (int k = 0; k < 3; ++k) CHECK(total[k] == Approx(Fsum[k]).margin(8.0 * np * 0x1p-50 / to_lattice + 1e-15));
  }
}

namespace {

struct InletCase {
  LatticeUnits units;
  LatticeGeometry<double, Mem> geom;
  double specified;   // m^3/s, the scene's velocities x nominal areas, computed here
};

// The flagship's inlets (nozzle 30 m/s through 30 mm, 0.5 m/s through the rest of the 150 mm
// distributor) on a lattice of `cells` across; the top closed (no-slip) when `closed`; the
// vessel `height` (m) when > 0.
InletCase inlet_case(int cells, bool closed, double height = 0.0) {
  SpoutBedParams gp = wurster_geometry();
  if (height > 0.0) {   // a shorter vessel: the tube ends halfway between its bottom rim and the lid
    gp.vessel_height = height;
    gp.tube_length = 0.5 * (height - gp.tube_gap);
  }
  LatticeUnitsInput in;
  in.cells_across = cells;
  in.length_across = gp.vessel_diameter;
  in.u_max = 30.0;
  in.u_lb_max = 0.08;
  in.smagorinsky = 0.18;
  InletCase ic;
  ic.units = make_lattice_units(in);
  LatticeInlet inlet;
  inlet.nozzle_radius = 0.5 * gp.nozzle_diameter;
  inlet.nozzle_velocity = 30.0;
  inlet.fluidizing_velocity = 0.5;
  inlet.distributor_radius = 0.5 * gp.vessel_diameter;
  LatticeWallKinds kinds;
  if (closed) kinds.kind[wall_top] = link_noslip;
  const SpoutBed<double> bed(gp);
  ic.geom = build_lattice_geometry<double, Mem>(bed, LatticeBox::around(gp, ic.units.dx), inlet,
                                                ic.units.velocity_to_lattice(), kinds);
  const double rn = 0.5 * gp.nozzle_diameter, R = 0.5 * gp.vessel_diameter;
  ic.specified = 30.0 * pi * rn * rn + 0.5 * pi * (R * R - rn * rn);
  return ic;
}

template <class Solver>
double fluid_mass(const Solver& s) {   // sum of rho over the fluid cells (lattice units)
  const auto fl = s.geom.flags;
  const auto r = s.rho;
  double m = 0;
  Kokkos::parallel_reduce("test::mass", Kokkos::RangePolicy<typename Solver::execution_space>(0, int(fl.extent(0))),
                          KOKKOS_LAMBDA(const int c, double& a) { if (fl(c) != lattice_solid) a += r(c); }, m);
  return m;
}

}  // namespace

TEST_CASE("lattice: the inlets deliver the specified flow into a closed vessel (its mass grows by it)", "[lattice]") {
  for (const int cells : {24, 16}) {
    InletCase ic = inlet_case(cells, true);
    const auto& f = ic.geom.inflow;
    std::printf("[lattice] %d cells across: nozzle %.5f m^3/s (x %.4f), distributor %.5f m^3/s (x %.4f), "
                "specified %.5f in all\n", cells, f.nozzle_delivered, f.nozzle_scale, f.distributor_delivered,
                f.distributor_scale, ic.specified);
    LatticeSolver<double> s(ic.geom, ic.units);
    s.step(1);   // rho is computed by a step
    const double m0 = fluid_mass(s);
    const int n = 20;
    s.step(n);
    // sum of rho = lattice mass in units of rho0 dx^3: its growth per step is the inflow
    const double q = (fluid_mass(s) - m0) / n * std::pow(ic.units.dx, 3) / ic.units.dt;
    INFO(cells << " cells across: delivered " << q << " m^3/s");
    CHECK(q == Approx(ic.specified).epsilon(1e-9));
    CHECK(f.nozzle_delivered + f.distributor_delivered == Approx(ic.specified).epsilon(1e-12));
  }
}

TEST_CASE("lattice: the flux through a plane above the distributor is the specified inflow", "[lattice]") {
  // The flagship's inlets, gap and tube wall under a vessel cut to 6 cm (tube 3 cm long): the
  // inlets' discretisation is the flagship's, and the short column settles in a few hundred
  // steps (sound crosses it in ~20). The flux of rho u_z through the first cell layer above the
  // distributor (centres dx/2 above it), averaged over 600 steps: it swings by +-10 % with the
  // column's pressure waves, and the mean differs from the inflow by the change of the mass
  // below the plane (half a layer) over the window. Without the flow scaling the 24-cell lattice
  // gets 0.0271 m^3/s, 9 % short.
  for (const int cells : {24, 16}) {
    InletCase ic = inlet_case(cells, false, 0.06);
    LatticeOptions opt;
    opt.inlet_ramp_steps = 50;
    LatticeSolver<double> s(ic.geom, ic.units, opt);
    const auto d = ic.geom.dims;
    const int k = int((0.5 * ic.units.dx - ic.geom.origin[2]) / ic.units.dx);   // the first layer of gas
    // and a layer in the fountain, halfway between the tube's top (4.5 cm) and the lid (6 cm)
    const int kf = int((0.0525 - ic.geom.origin[2]) / ic.units.dx);
    const auto fl = ic.geom.flags;
    const auto rho = s.rho;
    const auto u = s.u;
    auto layer_sum = [&](int kk, bool momentum) {   // sum over the layer's gas cells of rho u_z, or of u_z
      double sum = 0;
      Kokkos::parallel_reduce("test::plane_flux", d.nx * d.ny, KOKKOS_LAMBDA(const int c2, double& a) {
        const int c = d.index(c2 % d.nx, c2 / d.nx, kk);
        if (fl(c) != lattice_solid) a += momentum ? rho(c) * u(c, 2) : u(c, 2);
      }, sum);
      return sum * ic.units.velocity_to_physical();
    };
    const auto fk = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fl);
    int gas_cells = 0;   // in the fountain layer
    for (int c2 = 0; c2 < d.nx * d.ny; ++c2) gas_cells += fk(d.index(c2 % d.nx, c2 / d.nx, kf)) != lattice_solid;
    s.step(300);
    double mean = 0, lo = 1e30, hi = -1e30, fountain_uz = 0;
    const int n = 600;
    for (int st = 0; st < n; ++st) {
      s.step(1);
      const double q = layer_sum(k, true) * ic.units.dx * ic.units.dx;   // m^3/s at rho0
      mean += q / n;
      lo = std::fmin(lo, q);
      hi = std::fmax(hi, q);
      fountain_uz += layer_sum(kf, false) / gas_cells / n;
    }
    CHECK(s.check().nonfinite == 0);
    std::printf("[lattice] %d cells across: flux through z = %.4f m %.5f m^3/s (steps %lld-%lld: %.5f to %.5f), "
                "specified %.5f\n", cells, ic.geom.origin[2] + (k + 0.5) * ic.units.dx, mean, s.steps() - n + 1,
                s.steps(), lo, hi, ic.specified);
    CHECK(mean == Approx(ic.specified).epsilon(0.01));
    // The fountain's gas mean u_z (a plain mean over gas cells, as the zone means are) is the
    // inflow over the layer's gas area (its gas cells x dx^2), to the pressure waves' 1 %; on the
    // flagship's 24 cells that area is pi R^2 to 1 % (16 cells: +3.5 %, a staircase of 208
    // cells), so there it is the inflow over the vessel's cross-section, 0.02969 / (pi 0.075^2)
    // = 1.680 m/s.
    const double R = 0.075, expected = ic.specified / (pi * R * R);
    const double area = gas_cells * ic.units.dx * ic.units.dx;
    CHECK(fountain_uz == Approx(ic.specified / area).epsilon(0.01));
    if (cells == 24) CHECK(fountain_uz == Approx(expected).epsilon(0.01));
    std::printf("[lattice] %d cells across: fountain layer z = %.4f m: mean u_z %.4f m/s over %d gas cells "
                "(area %.5f m^2, pi R^2 %.5f), inflow / pi R^2 = %.4f m/s\n", cells,
                ic.geom.origin[2] + (kf + 0.5) * ic.units.dx, fountain_uz, gas_cells,
                area, pi * R * R, expected);
  }
}

#endif  // !KOKKOS_ENABLE_CUDA
