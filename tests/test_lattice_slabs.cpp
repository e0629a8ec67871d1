// test_lattice_slabs.cpp: a lattice split into z slabs (kernels/lattice/lattice_slab.hpp) computes the
// whole lattice's field bit for bit. The slabs run in one process here, their halos exchanged by
// copying the packed faces (what the MPI exchange moves); mpi.identity_* checks the same through
// MPI on 2 and 3 ranks. Cases: the flagship bed (inlets, outlet, the draft tube thinner than a
// cell, interpolated bounce-back, Smagorinsky, TRT) closed in z, and a z-periodic pipe driven by
// a body force (the seam, the halo across it, Guo forcing, the regularised collision).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "lattice_harness.hpp"
#include "lattice_slab.hpp"
#include "lattice_solver.hpp"
#include "spout_bed.hpp"

#if !defined(KOKKOS_ENABLE_CUDA)

using namespace spoutflow;

namespace {

using Exec = Kokkos::DefaultExecutionSpace;
using Mem = Exec::memory_space;
using Solver = LatticeSolver<double, Exec>;

struct Pipe {   // gas inside a circular pipe along z, its axis off the cell centres
  double R, cx, cy;
  KOKKOS_INLINE_FUNCTION SdfHit<double> query(const Vec3<double>& p) const {
    const double x = p.x - cx, y = p.y - cy, r = std::sqrt(x * x + y * y);
    return {R - r, r > 0 ? Vec3<double>{-x / r, -y / r, 0} : Vec3<double>{1, 0, 0}, wall_vessel};
  }
};

// Each slab's faces into its neighbours' halos, as the MPI exchange does before every step.
void exchange_in_process(std::vector<Solver>& s) {
  const int R = int(s.size());
  for (int r = 0; r < R; ++r) {
    const LatticeSlab& sl = s[r].geom.slab;
    Kokkos::View<double*, Mem> buf("face", slab_face_values(s[r].geom.dims));
    for (int dir : {+1, -1}) {
      const bool has = dir > 0 ? sl.halo_hi > 0 : sl.halo_lo > 0;
      if (!has) continue;
      const int nb = (r + dir + R) % R;
      pack_slab_face(Exec(), s[r].geom.dims, sl, s[r].f, dir, buf);
      unpack_slab_halo(Exec(), s[nb].geom.dims, s[nb].geom.slab, s[nb].f, -dir, buf);
    }
  }
  Kokkos::fence();
}

// Owned cells of every slab against the whole lattice: populations, density and velocity, bitwise.
void require_same_field(const Solver& whole, const std::vector<Solver>& slabs) {
  const auto wf = whole.host_populations();
  const auto wu = whole.host_velocity();
  const auto wr = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), whole.rho);
  const std::int64_t plane = std::int64_t(whole.geom.dims.nx) * whole.geom.dims.ny;
  std::int64_t covered = 0, differ = 0;
  for (const Solver& s : slabs) {
    const auto f = s.host_populations();
    const auto u = s.host_velocity();
    const auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.rho);
    const std::int64_t shift = s.geom.slab.global_shift(plane);
    for (int c = s.owned_begin(); c < s.owned_end(); ++c, ++covered) {
      const std::int64_t g = c + shift;
      bool same = std::memcmp(&r(c), &wr(g), sizeof(double)) == 0;
      for (int d = 0; d < 3; ++d) same = same && std::memcmp(&u(c, d), &wu(g, d), sizeof(double)) == 0;
      for (int q = 0; q < d3q19::Q; ++q) same = same && std::memcmp(&f(c, q), &wf(g, q), sizeof(double)) == 0;
      differ += !same;
    }
  }
  CHECK(covered == whole.geom.dims.ncell());
  CHECK(differ == 0);
}

// The whole lattice of a box and `ranks` slabs of it, built by `build(slab)`, stepped `steps` steps.
template <class Build, class Setup>
void check_slabs(const LatticeBox& box, int ranks, int steps, const Build& build, const Setup& setup) {
  auto wg = build(LatticeSlab::whole(box.n[2], box.periodic[2]));
  Solver whole = setup(wg);
  std::vector<Solver> slabs;
  long long fluid = 0, links[4] = {0, 0, 0, 0};
  for (int r = 0; r < ranks; ++r) {
    auto g = build(LatticeSlab::of(box.n[2], box.periodic[2], r, ranks));
    fluid += g.n_fluid;
    for (int k = 0; k < 4; ++k) links[k] += g.n_links[k];
    if (r == 0) {   // the distributor (z = 0) lies in the first slab: its flows are the whole lattice's
      CHECK(g.inflow.nozzle_delivered == wg.inflow.nozzle_delivered);
      CHECK(g.inflow.distributor_delivered == wg.inflow.distributor_delivered);
    }
    slabs.push_back(setup(g));
  }
  CHECK(fluid == wg.n_fluid);
  for (int k = 0; k < 4; ++k) CHECK(links[k] == wg.n_links[k]);
  whole.step(steps);
  for (int n = 0; n < steps; ++n) {
    exchange_in_process(slabs);
    for (Solver& s : slabs) s.step(1);
  }
  INFO(ranks << " slabs, " << steps << " steps");
  CHECK(whole.check().nonfinite == 0);
  require_same_field(whole, slabs);
}

}  // namespace

TEST_CASE("lattice slabs: the planes split like ids, with a halo plane wherever a neighbour is", "[lattice][slabs]") {
  const LatticeSlab a = LatticeSlab::of(10, false, 0, 3), b = LatticeSlab::of(10, false, 1, 3),
                    c = LatticeSlab::of(10, false, 2, 3);
  CHECK((a.first == 0 && a.count == 4 && a.halo_lo == 0 && a.halo_hi == 1));
  CHECK((b.first == 4 && b.count == 3 && b.halo_lo == 1 && b.halo_hi == 1));
  CHECK((c.first == 7 && c.count == 3 && c.halo_lo == 1 && c.halo_hi == 0));
  const LatticeSlab p = LatticeSlab::of(10, true, 0, 3);
  CHECK((p.halo_lo == 1 && p.halo_hi == 1 && p.global_plane(0) == 9 && p.local_nz() == 6));
  CHECK(!LatticeSlab::of(10, false, 0, 1).split());
  CHECK_THROWS_WITH(LatticeSlab::of(2, false, 0, 3), Catch::Contains("2 planes cannot be split over 3 ranks"));
}

TEST_CASE("lattice slabs: the flagship bed on 2, 3 and 5 slabs is the whole lattice bit for bit", "[lattice][slabs]") {
  LatticeUnitsInput in;
  in.cells_across = 16;
  in.length_across = 0.15;
  in.rho = 1.205;
  in.mu = 1.81e-5;
  in.u_max = 30.0;
  in.smagorinsky = 0.2;
  in.ref_length = 0.02;
  const LatticeUnits units = make_lattice_units(in);
  const SpoutBedParams gp{};
  const SpoutBed<double> bed(gp);
  const LatticeBox box = LatticeBox::around(gp, units.dx);
  // Slabs of one process cannot sum their inlet areas between them (that is the ranks' reduce,
  // checked by mpi.identity_*): scaled to the nominal areas each would scale alone, so the
  // inlets here are used as given (distributor_radius 0).
  const LatticeInlet inlet{0.01, 30.0, 0.5, 0.0};
  auto build = [&](const LatticeSlab& sl) {
    return build_lattice_slab<double, Mem>(bed, box, inlet, units.velocity_to_lattice(), sl, SlabReduce{});
  };
  auto setup = [&](const LatticeGeometry<double, Mem>& g) {
    LatticeOptions opt;
    opt.inlet_ramp_steps = 40;
    return Solver(g, units, opt);
  };
  for (int ranks : {2, 3, 5}) check_slabs(box, ranks, 80, build, setup);
}

TEST_CASE("lattice slabs: a forced z-periodic pipe (seam, regularised collision) on 2 and 4 slabs is the whole lattice bit for bit",
          "[lattice][slabs]") {
  const int n = 11, nz = 9;
  const Pipe pipe{4.3, 0.5 * n + 0.3, 0.5 * n + 0.2};
  const LatticeBox box = test::cube(n, n, nz, true);
  auto build = [&](const LatticeSlab& sl) {
    return build_lattice_slab<double, Mem>(pipe, box, LatticeInlet{}, 1.0, sl, SlabReduce{});
  };
  auto setup = [&](const LatticeGeometry<double, Mem>& g) {
    LatticeOptions opt;
    opt.collision = LatticeCollision::regularized;
    Solver s(g, test::unit_lattice(0.8), opt);
    s.set_forcing(true);
    Kokkos::deep_copy(Kokkos::subview(s.force, Kokkos::ALL, 2), 1e-5);
    return s;
  };
  for (int ranks : {2, 4}) check_slabs(box, ranks, 120, build, setup);
}

#endif
