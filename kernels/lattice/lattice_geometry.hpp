// lattice_geometry.hpp: the lattice's view of the geometry — cell flags and wall links built
// from a signed-distance field (SpoutBed or any functor with `SdfHit<double> query(Vec3<double>)`,
// phi > 0 in the gas), and the sparse boundary pass that streams and collides every cell with a
// wall link or a periodic seam (bounce-back rules below).
//
// Links: cell x pulls f_q from x - c_q. The link (x, q) is a WALL link when the segment from x to
// x - c_q crosses solid, found by marching along it with the SDF (steps of max(phi, L/64): phi is
// the exact distance in the gas, so no wall thicker than L/64 is skipped) and bisecting the first
// sign change. Testing only the neighbour's centre is not enough: the flagship tube wall (3 mm)
// is thinner than a link (dx = 4.7 mm), so both ends of a link can lie in gas on either side of it.
// Per wall link: q_w = (distance from x to the wall along the link) / (link length) in (0, 1],
// and the kind of the wall hit, from its wall id (LatticeWallKinds):
//   no-slip  - interpolated bounce-back, Bouzidi, Firdaouss & Lallemand 2001 (Phys. Fluids 13),
//              linear; with the outgoing direction i = qbar (towards the wall), unknown f_q:
//                q_w <  1/2: f_q(x) = 2 q_w f*_i(x) + (1 - 2 q_w) f*_i(x + c_q)
//                q_w >= 1/2: f_q(x) = f*_i(x) / (2 q_w) + (2 q_w - 1)/(2 q_w) f*_q(x)
//              falling back to simple (halfway) bounce-back f_q(x) = f*_i(x) where x + c_q is not a
//              fluid node linked to x; or simple bounce-back everywhere (interpolated = false).
//              Bouzidi's rule does not conserve mass: per link it lets f_q(x) - f*_i(x) != 0 pass
//              the wall, and in a periodic pipe the density drifts steadily (measured: -3e-7 of
//              the mass per step at R = 4), so no steady state exists. The sum of these excesses
//              over the cell's no-slip links is taken back from the rest population f_0, which
//              carries no momentum: the wall then exchanges no mass, as with simple bounce-back,
//              and the momentum exchange (the accuracy) is Bouzidi's.
//   inlet    - moving-wall bounce-back (Ladd 1994): f_q(x) = f*_i(x) + 6 w_q rho0 (c_q . u_w),
//              rho0 = 1; u_w along +z: the nozzle velocity for r < r_nozzle, else the fluidizing
//              superficial velocity (the distributor is the plane z = 0 midway between cells).
//              A link injects exactly 6 w_q (c_q . u_w) lattice mass per step, so an inlet
//              delivers the flow  Q = sum over its links of 6 w_q c_qz u dx^2  (a cell with all
//              five upward links gives u dx^2): the nozzle's discrete area is that of the links
//              whose wall point has r < r_nozzle, which differs from pi r_nozzle^2 (0.884 of it at
//              4.8 cells across). With LatticeInlet::distributor_radius > 0 each inlet's velocity
//              is scaled so that its Q equals velocity x nominal area (LatticeInletFlows).
//   outlet   - anti-bounce-back pressure outlet (Krueger et al. 2017, §5.3.4):
//              f_q(x) = -f*_i(x) + 2 w_q rho_w (1 + 9/2 (c_q . u_w)^2 - 3/2 u_w^2), rho_w = 1.
//              Why: it is link-wise like the rest (same machinery, exact mass flux bookkeeping),
//              fixes the density at the wall midway and imposes no velocity profile, so the
//              fountain leaves freely. u_w is the cell's own velocity from the previous step
//              (first order): reading a neighbour's u would race with its update this step.
// f* are the post-collision populations of the previous step (array A); everything is read from
// A and written to B, so the pass is race-free and thread-count independent.
// A lattice face that is not periodic and not closed by the SDF acts as a halfway no-slip wall.
// On a slab of the lattice (lattice_slab.hpp) every owned cell is built exactly as in the whole
// lattice (its centre, classification and links from global plane numbers); the halo planes get
// flags only and are never computed.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lattice_d3q19.hpp"
#include "lattice_slab.hpp"
#include "lattice_units.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

enum LinkKind : std::uint8_t { link_fluid = 0, link_noslip = 1, link_inlet = 2, link_outlet = 3 };

// Box of the lattice: cell (i, j, k) has its centre at origin + (i + 0.5, j + 0.5, k + 0.5) dx.
struct LatticeBox {
  double origin[3] = {0, 0, 0};
  double dx = 1.0;
  int n[3] = {1, 1, 1};
  bool periodic[3] = {false, false, false};
  // The spout bed's bounding box plus `layer` cells on every side (solid beyond the walls).
  static LatticeBox around(const SpoutBedParams& g, double dx, int layer = 1) {
    LatticeBox b;
    b.dx = dx;
    const double R = 0.5 * g.vessel_diameter;
    const int nr = int(std::ceil(g.vessel_diameter / dx - 1e-9));
    const int nh = int(std::ceil(g.vessel_height / dx - 1e-9));
    b.n[0] = b.n[1] = nr + 2 * layer;
    b.n[2] = nh + 2 * layer;
    b.origin[0] = b.origin[1] = -R - (0.5 * (nr * dx - g.vessel_diameter)) - layer * dx;
    b.origin[2] = -layer * dx;
    return b;
  }
};

// Which boundary kind each wall id gets (ids >= 8: no-slip).
struct LatticeWallKinds {
  std::uint8_t kind[8] = {link_noslip, link_noslip, link_noslip, link_noslip, link_inlet, link_outlet,
                          link_noslip, link_noslip};   // SpoutBed: distributor inlet, top outlet
  std::uint8_t of(int wall) const { return (wall >= 0 && wall < 8) ? kind[wall] : std::uint8_t(link_noslip); }
};

// Inlet values in SI; converted with the units when the geometry is built.
struct LatticeInlet {
  double nozzle_radius = 0.0;        // m, nozzle at x = y = 0 in the distributor
  double nozzle_velocity = 0.0;      // m/s, +z
  double fluidizing_velocity = 0.0;  // m/s, +z, the rest of the distributor
  // m, the distributor disk's radius (the vessel bottom). > 0: the nozzle's and the
  // distributor's velocities are scaled, each, so that the flow its links deliver equals the
  // specified one, velocity x nominal area (pi r_nozzle^2; pi (R^2 - r_nozzle^2)). 0: as given.
  double distributor_radius = 0.0;
};

// The inlets' volumetric flows (m^3/s): specified (velocity x nominal area; 0 when not
// scaling), delivered (sum of 6 w_q c_qz u_w dx^2 over the inlet links as stored, after the
// scaling) and the velocity scale applied.
struct LatticeInletFlows {
  double nozzle_specified = 0, nozzle_delivered = 0, nozzle_scale = 1;
  double distributor_specified = 0, distributor_delivered = 0, distributor_scale = 1;
};

// Flags and wall links on the lattice. Shapes: flags (ncell); bnd_* (nb) or (nb, 19), indexed
// by boundary cell b and incoming direction q.
template <class Real, class Mem>
struct LatticeGeometry {
  LatticeDims dims;
  double origin[3] = {0, 0, 0};
  double dx = 1.0;
  bool periodic[3] = {false, false, false};
  Kokkos::View<std::uint8_t*, Mem> flags;                          // LatticeFlag per cell
  Kokkos::View<int*, Mem> bnd_cell;                                // cell index of boundary cell b
  Kokkos::View<int**, Kokkos::LayoutLeft, Mem> bnd_src;            // pull source of f_q (-1: wall link)
  Kokkos::View<std::uint8_t**, Kokkos::LayoutLeft, Mem> bnd_kind;  // LinkKind
  Kokkos::View<Real**, Kokkos::LayoutLeft, Mem> bnd_q;             // wall fraction q_w (0: fluid link)
  Kokkos::View<Real**, Kokkos::LayoutLeft, Mem> bnd_uw;            // c_q . u_wall, lattice units (inlet)
  int n_boundary = 0;
  long long n_fluid = 0, n_links[4] = {0, 0, 0, 0};                // owned cells': links per LinkKind
  LatticeSlab slab;                                                // the planes held (whole: all)
  LatticeInletFlows inflow;
  // Bytes of the boundary arrays (for the memory estimate).
  double link_bytes() const { return double(n_boundary) * (4.0 + d3q19::Q * (4.0 + 1.0 + 2.0 * sizeof(Real))); }
};

namespace lattice_detail {
// First solid point on the segment x -> x + d (phi > 0 at x): true and q = t/|d| and the wall id
// seen from the gas side if the segment enters solid.
template <class Sdf>
KOKKOS_INLINE_FUNCTION bool trace_link(const Sdf& sdf, const Vec3<double>& x, const Vec3<double>& d, double phi0,
                                       double& qfrac, int& wall) {
  const double L = norm(d);
  if (phi0 > L) return false;   // exact distance: no solid within reach
  const Vec3<double> e = d * (1.0 / L);
  const double hmin = L / 64.0;
  double t = 0.0, phi = phi0;
  for (int it = 0; it < 512; ++it) {
    const double tn = kmath::min(t + kmath::max(phi, hmin), L);
    const double pn = sdf.query(x + e * tn).phi;
    if (pn <= 0.0) {
      double lo = t, hi = tn;
      for (int b = 0; b < 60; ++b) {
        const double mid = 0.5 * (lo + hi);
        if (sdf.query(x + e * mid).phi > 0.0) lo = mid; else hi = mid;
      }
      qfrac = hi / L;
      wall = sdf.query(x + e * lo).face;
      return true;
    }
    if (tn >= L) return false;
    t = tn;
    phi = pn;
  }
  return false;
}

// The inlet links' c_q . u_w (lattice units) into uw, and the flows (see LatticeInlet): first the
// discrete areas a = sum of 6 w_q c_qz dx^2 per inlet (nozzle: nozzle(b, q) = 1), then the
// velocity scale nominal / a, then the flow delivered by the values as stored (Real). The areas
// are counted in exact units of dx^2 / 6 (6 w_q = 1/3 on an axis link, 1/6 on a diagonal), so
// that the slabs' counts, summed by `reduce`, give the one-domain areas to the bit.
template <class KindView, class NozView, class UwView>
LatticeInletFlows set_inlet_velocities(const LatticeInlet& in, double dx, double vel_to_lattice, const KindView& kind,
                                       const NozView& nozzle, const UwView& uw, const SlabReduce& reduce = {}) {
  using Real = typename UwView::value_type;
  const int nb = int(kind.extent(0));
  std::int64_t units[2] = {0, 0};   // distributor, nozzle: area in dx^2 / 6
  for (int b = 0; b < nb; ++b)
    for (int q = 1; q < d3q19::Q; ++q)
      if (kind(b, q) == link_inlet) units[nozzle(b, q)] += d3q19::cz(q) * (q <= 6 ? 2 : 1);
  reduce.sum_in_place(units, 2);
  const double area[2] = {double(units[0]) * dx * dx / 6.0, double(units[1]) * dx * dx / 6.0};
  LatticeInletFlows f;
  const double pi = 3.14159265358979323846, rn = in.nozzle_radius, Rd = in.distributor_radius;
  const double u[2] = {in.fluidizing_velocity, in.nozzle_velocity};
  double scale[2] = {1.0, 1.0};
  if (Rd > 0.0) {
    const double nominal[2] = {pi * (Rd * Rd - rn * rn), pi * rn * rn};
    const char* name[2] = {"distributor", "nozzle"};
    for (int n = 0; n < 2; ++n) {
      if (u[n] == 0.0) continue;
      if (!(area[n] > 0.0))
        throw LatticeSetupError(std::string("lattice setup: the ") + name[n] + " has no inlet link at dx = " +
                                std::to_string(dx) + " m (its velocity would not reach the gas): refine the lattice");
      scale[n] = nominal[n] / area[n];
    }
    f.distributor_specified = u[0] * nominal[0];
    f.nozzle_specified = u[1] * nominal[1];
  }
  // Every link of an inlet stores c_qz times the same Real, so the delivered flow is that value
  // times the inlet's area.
  double uw_of[2];
  for (int n = 0; n < 2; ++n) uw_of[n] = double(Real(u[n] * scale[n] * vel_to_lattice));
  for (int b = 0; b < nb; ++b)
    for (int q = 1; q < d3q19::Q; ++q) {
      if (kind(b, q) != link_inlet) continue;
      const int n = nozzle(b, q);
      uw(b, q) = Real(d3q19::cz(q) * u[n] * scale[n] * vel_to_lattice);
    }
  f.distributor_delivered = uw_of[0] / vel_to_lattice * area[0];
  f.nozzle_delivered = uw_of[1] / vel_to_lattice * area[1];
  f.distributor_scale = scale[0];
  f.nozzle_scale = scale[1];
  return f;
}
}  // namespace lattice_detail

// Builds flags and links of one slab of the box's z planes (lattice_slab.hpp) on the host (Kokkos
// host space, parallel, deterministic) and copies them to Mem; `reduce` sums the inlet areas
// over the slabs (every slab must call it: it is collective on several ranks).
template <class Real, class Mem = Kokkos::DefaultExecutionSpace::memory_space, class Sdf>
LatticeGeometry<Real, Mem> build_lattice_slab(const Sdf& sdf, const LatticeBox& box, const LatticeInlet& inlet,
                                              double vel_to_lattice, const LatticeSlab& slab, const SlabReduce& reduce,
                                              const LatticeWallKinds& kinds = {}) {
  using Host = Kokkos::DefaultHostExecutionSpace;
  using HMem = Kokkos::HostSpace;
  for (int a = 0; a < 3; ++a)
    if (box.n[a] < 1) throw LatticeSetupError("lattice setup: lattice dimension " + std::to_string(box.n[a]) + " must be >= 1");
  if ((double)box.n[0] * box.n[1] * box.n[2] >= 2147483647.0)
    throw LatticeSetupError("lattice setup: more than 2^31 - 1 cells; coarsen the lattice");
  if (slab.nz != box.n[2] || slab.periodic != box.periodic[2])
    throw LatticeSetupError("lattice setup: a slab of " + std::to_string(slab.nz) + " planes for a box of " +
                            std::to_string(box.n[2]));
  LatticeGeometry<Real, Mem> g;
  g.dims = {box.n[0], box.n[1], slab.local_nz()};
  g.dx = box.dx;
  for (int a = 0; a < 3; ++a) { g.origin[a] = box.origin[a]; g.periodic[a] = box.periodic[a]; }
  g.origin[2] = box.origin[2] + (slab.first - slab.halo_lo) * box.dx;
  g.slab = slab;
  const LatticeDims dims = g.dims;
  const int ncell = int(dims.ncell());
  const double dx = box.dx, ox = box.origin[0], oy = box.origin[1], oz = box.origin[2];
  const bool px = box.periodic[0], py = box.periodic[1], pz = box.periodic[2];
  const LatticeSlab sl = slab;
  const int plane = dims.nx * dims.ny;
  const int own_lo = int(sl.owned_begin(plane)), own_hi = int(sl.owned_end(plane));

  Kokkos::View<double*, HMem> phi("spoutflow::lattice::phi", ncell);
  Kokkos::View<std::uint8_t*, HMem> hflags("spoutflow::lattice::flags", ncell);
  // Centres from the global plane number, so a slab's cells are the whole lattice's to the bit.
  auto centre = [=](int c) {
    const int i = c % dims.nx, j = (c / dims.nx) % dims.ny, k = sl.global_plane(c / plane);
    return Vec3<double>{ox + (i + 0.5) * dx, oy + (j + 0.5) * dx, oz + (k + 0.5) * dx};
  };
  auto k_phi = [=](const int c) {
    phi(c) = sdf.query(centre(c)).phi;
    hflags(c) = phi(c) > 0.0 ? lattice_boundary : lattice_solid;
  };
  Kokkos::parallel_for("spoutflow::lattice::geometry_phi", Kokkos::RangePolicy<Host>(0, ncell), k_phi);

  // Source of f_q at local (i, j, k): -1 when outside a non-periodic face; `seam` when wrapped.
  // z is judged on the global planes; the source is then the local plane next to k, which a
  // slab holds for every owned cell (its halo), or, on the whole lattice, the wrapped plane.
  auto source = [=](int i, int j, int k, int q, bool& seam) {
    int a = i - d3q19::cx(q), b = j - d3q19::cy(q);
    seam = false;
    auto wrap = [&](int& v, int n, bool per) {
      if (v >= 0 && v < n) return true;
      if (!per) return false;
      v = (v + n) % n;
      seam = true;
      return true;
    };
    if (!wrap(a, dims.nx, px) || !wrap(b, dims.ny, py)) return -1;
    const int kg = sl.global_plane(k) - d3q19::cz(q);
    if (kg < 0 || kg >= sl.nz) {
      if (!pz) return -1;
      seam = true;
    }
    int c = k - d3q19::cz(q);
    if (!sl.split()) c = (c + dims.nz) % dims.nz;
    else if (c < 0 || c >= dims.nz) return -1;   // beyond a halo: asked by halo cells only
    return dims.index(a, b, c);
  };
  // Pass 2 (owned cells): bulk or boundary. A cell is bulk when every link leads to a fluid cell,
  // without a seam, and phi(x) exceeds the longest link (no wall crossing possible).
  auto k_class = [=](const int c) {
    if (hflags(c) == lattice_solid || c < own_lo || c >= own_hi) return;
    const int i = c % dims.nx, j = (c / dims.nx) % dims.ny, k = c / (dims.nx * dims.ny);
    bool bulk = true;
    for (int q = 1; q < d3q19::Q; ++q) {
      bool seam;
      const int s = source(i, j, k, q, seam);
      if (s < 0 || seam || phi(s) <= 0.0) { bulk = false; break; }
      const Vec3<double> d{-d3q19::cx(q) * dx, -d3q19::cy(q) * dx, -d3q19::cz(q) * dx};
      double qf;
      int w;
      if (lattice_detail::trace_link(sdf, centre(c), d, phi(c), qf, w)) { bulk = false; break; }
    }
    hflags(c) = bulk ? lattice_bulk : lattice_boundary;
  };
  Kokkos::parallel_for("spoutflow::lattice::geometry_classify", Kokkos::RangePolicy<Host>(0, ncell), k_class);

  // Compact the boundary cells in cell order (serial: cheap, and the order is fixed).
  std::vector<int> bcells;
  long long nfluid = 0;
  for (int c = own_lo; c < own_hi; ++c) {
    if (hflags(c) != lattice_solid) ++nfluid;
    if (hflags(c) == lattice_boundary) bcells.push_back(c);
  }
  const int nb = int(bcells.size());
  g.n_boundary = nb;
  g.n_fluid = nfluid;
  Kokkos::View<int*, HMem> hcell("spoutflow::lattice::bnd_cell_h", nb);
  for (int b = 0; b < nb; ++b) hcell(b) = bcells[b];
  Kokkos::View<int**, Kokkos::LayoutLeft, HMem> hsrc("spoutflow::lattice::bnd_src_h", nb, d3q19::Q);
  Kokkos::View<std::uint8_t**, Kokkos::LayoutLeft, HMem> hkind("spoutflow::lattice::bnd_kind_h", nb, d3q19::Q);
  Kokkos::View<Real**, Kokkos::LayoutLeft, HMem> hq("spoutflow::lattice::bnd_q_h", nb, d3q19::Q);
  Kokkos::View<Real**, Kokkos::LayoutLeft, HMem> huw("spoutflow::lattice::bnd_uw_h", nb, d3q19::Q);
  Kokkos::View<std::uint8_t**, Kokkos::LayoutLeft, HMem> hnoz("spoutflow::lattice::bnd_nozzle_h", nb, d3q19::Q);
  const LatticeWallKinds kk = kinds;
  const LatticeInlet in = inlet;
  auto k_links = [=](const int b) {
    const int c = hcell(b);
    const int i = c % dims.nx, j = (c / dims.nx) % dims.ny, k = c / (dims.nx * dims.ny);
    const Vec3<double> x = centre(c);
    hsrc(b, 0) = c;
    hkind(b, 0) = link_fluid;
    hq(b, 0) = Real(0);
    huw(b, 0) = Real(0);
    for (int q = 1; q < d3q19::Q; ++q) {
      bool seam;
      const int s = source(i, j, k, q, seam);
      const Vec3<double> d{-d3q19::cx(q) * dx, -d3q19::cy(q) * dx, -d3q19::cz(q) * dx};
      double qf = 0.5;
      int w = -1;
      const bool hit = lattice_detail::trace_link(sdf, x, d, phi(c), qf, w);
      hsrc(b, q) = -1;
      hq(b, q) = Real(0);
      huw(b, q) = Real(0);
      if (!hit && s >= 0) {            // open link (possibly across a periodic seam)
        hsrc(b, q) = s;
        hkind(b, q) = link_fluid;
        continue;
      }
      if (!hit) {                      // lattice face, not closed by the SDF: halfway wall
        qf = 0.5;
        hkind(b, q) = link_noslip;
      } else {
        hkind(b, q) = kk.of(w);
      }
      hq(b, q) = Real(qf);
      if (hkind(b, q) == link_inlet) {
        const Vec3<double> p = x + d * qf;
        const double r = std::sqrt(p.x * p.x + p.y * p.y);
        hnoz(b, q) = r < in.nozzle_radius ? 1 : 0;
      }
    }
  };
  Kokkos::parallel_for("spoutflow::lattice::geometry_links", Kokkos::RangePolicy<Host>(0, nb), k_links);
  for (int b = 0; b < nb; ++b)
    for (int q = 1; q < d3q19::Q; ++q) ++g.n_links[hkind(b, q)];
  g.inflow = lattice_detail::set_inlet_velocities(inlet, dx, vel_to_lattice, hkind, hnoz, huw, reduce);

  g.flags = Kokkos::View<std::uint8_t*, Mem>("spoutflow::lattice::flags", ncell);
  g.bnd_cell = Kokkos::View<int*, Mem>("spoutflow::lattice::bnd_cell", nb);
  g.bnd_src = Kokkos::View<int**, Kokkos::LayoutLeft, Mem>("spoutflow::lattice::bnd_src", nb, d3q19::Q);
  g.bnd_kind = Kokkos::View<std::uint8_t**, Kokkos::LayoutLeft, Mem>("spoutflow::lattice::bnd_kind", nb, d3q19::Q);
  g.bnd_q = Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>("spoutflow::lattice::bnd_q", nb, d3q19::Q);
  g.bnd_uw = Kokkos::View<Real**, Kokkos::LayoutLeft, Mem>("spoutflow::lattice::bnd_uw", nb, d3q19::Q);
  Kokkos::deep_copy(g.flags, hflags);
  Kokkos::deep_copy(g.bnd_cell, hcell);
  Kokkos::deep_copy(g.bnd_src, hsrc);
  Kokkos::deep_copy(g.bnd_kind, hkind);
  Kokkos::deep_copy(g.bnd_q, hq);
  Kokkos::deep_copy(g.bnd_uw, huw);
  return g;
}

// The whole lattice of a box (build_lattice_slab with one slab). `vel_to_lattice` = dt/dx
// (LatticeUnits::velocity_to_lattice()).
template <class Real, class Mem = Kokkos::DefaultExecutionSpace::memory_space, class Sdf>
LatticeGeometry<Real, Mem> build_lattice_geometry(const Sdf& sdf, const LatticeBox& box, const LatticeInlet& inlet,
                                                  double vel_to_lattice, const LatticeWallKinds& kinds = {}) {
  return build_lattice_slab<Real, Mem>(sdf, box, inlet, vel_to_lattice, LatticeSlab::whole(box.n[2], box.periodic[2]),
                                       SlabReduce{}, kinds);
}

// Stream + bounce-back + collide for the boundary cells (see the header comment).
// inlet_scale: multiplies the inlet velocities (ramp-up); rho_out: outlet density.
template <class Real, bool Force, bool Smag, class Op, class Exec, class Mem>
void stream_collide_boundary(const Exec& exec, const LatticeGeometry<Real, Mem>& g,
                             const PopulationView<Real, Mem>& fsrc, const PopulationView<Real, Mem>& fdst,
                             const Kokkos::View<Real*, Mem>& rho, const CellVectorView<Real, Mem>& u,
                             const CellVectorView<Real, Mem>& force, const TrtParams<Real>& p, bool interpolated,
                             Real inlet_scale, Real rho_out) {
  const auto cell = g.bnd_cell;
  const auto src = g.bnd_src;
  const auto kind = g.bnd_kind;
  const auto qw = g.bnd_q;
  const auto uw = g.bnd_uw;
  auto kernel = KOKKOS_LAMBDA(const int b) {
    using namespace d3q19;
    const int c = cell(b);
    const Real ux0 = u(c, 0), uy0 = u(c, 1), uz0 = u(c, 2);   // previous step (outlet)
    Real f[Q];
    Real leak = Real(0);   // mass the interpolated no-slip links add beyond simple bounce-back
    for (int q = 0; q < Q; ++q) {
      const int k = kind(b, q);
      const int qb = opp(q);
      if (k == link_fluid) {
        f[q] = fsrc(src(b, q), q);
      } else if (k == link_noslip) {
        const Real a = qw(b, q);
        if (!interpolated) {
          f[q] = fsrc(c, qb);
        } else if (a < Real(0.5)) {
          f[q] = kind(b, qb) == link_fluid ? Real(2) * a * fsrc(c, qb) + (Real(1) - Real(2) * a) * fsrc(src(b, qb), qb)
                                           : fsrc(c, qb);
        } else {
          const Real inv = Real(1) / (Real(2) * a);
          f[q] = inv * fsrc(c, qb) + (Real(1) - inv) * fsrc(c, q);
        }
        leak += f[q] - fsrc(c, qb);
      } else if (k == link_inlet) {
        f[q] = fsrc(c, qb) + Real(6) * w<Real>(q) * inlet_scale * uw(b, q);
      } else {   // outlet: anti-bounce-back at rho_out with the cell's own velocity
        const Real cu = Real(cx(q)) * ux0 + Real(cy(q)) * uy0 + Real(cz(q)) * uz0;
        const Real uu = ux0 * ux0 + uy0 * uy0 + uz0 * uz0;
        f[q] = -fsrc(c, qb) + Real(2) * w<Real>(q) * rho_out * (Real(1) + Real(4.5) * cu * cu - Real(1.5) * uu);
      }
    }
    f[0] -= leak;   // mass-conserving correction (see the header comment)
    Real Fx = Real(0), Fy = Real(0), Fz = Real(0);
    if (Force) { Fx = force(c, 0); Fy = force(c, 1); Fz = force(c, 2); }
    Real r, ux, uy, uz;
    Op::template apply<Real, Force, Smag>(f, p, Fx, Fy, Fz, r, ux, uy, uz);
    for (int q = 0; q < Q; ++q) fdst(c, q) = f[q];
    rho(c) = r;
    u(c, 0) = ux;
    u(c, 1) = uy;
    u(c, 2) = uz;
  };
  Kokkos::parallel_for("spoutflow::lattice::stream_collide_boundary", Kokkos::RangePolicy<Exec>(exec, 0, g.n_boundary),
                       kernel);
}

}  // namespace spoutflow
