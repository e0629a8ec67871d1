// lattice_zone_means.hpp: the gas u_z averaged over each zone's gas cells of a lattice field (the
// summary's "gas u_z", and every sample of the frozen field's averaging window), summed in fixed
// point so that the means are the same on any thread count and backend.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "int_sum_reducer.hpp"
#include "lattice_d3q19.hpp"
#include "lattice_geometry.hpp"
#include "lattice_slab.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

// The zone whose gas holds point p, or -1 in a wall: what "a zone's gas volume" is wherever gas
// is averaged over one (on lattice cell centres here, on a grid for the analytic gas).
inline int gas_zone(const SpoutBed<double>& bed, const Vec3<double>& p) { return bed.phi(p) > 0.0 ? bed.zone(p) : -1; }

template <class Mem>
struct LatticeZoneMeans {
  Kokkos::View<std::int8_t*, Mem> zone;               // per cell: gas_zone() of its centre
  Kokkos::View<const std::uint8_t*, Mem> flags;       // a solid cell inside a zone's gas counts as u = 0
  std::array<std::int64_t, num_zones> cells{};        // cells per zone (of every slab)
  SlabReduce reduce;                                  // a slab's sums over every slab

  // Mean u_z over each zone's cells of u (ncell, 3), in u's units. `bound` bounds |u| (values
  // beyond it are clamped; the solver's check() refuses such a field first): the fixed-point
  // unit is bound * 1e-10, so the sums stay exact below 9e8 cells.
  template <class Exec, class U>
  std::array<double, num_zones> operator()(const Exec& exec, const U& u, double bound) const {
    const auto zn = zone;
    const auto fl = flags;
    const double unit = bound * 1e-10;
    IntArray<num_zones> sum;
    Kokkos::parallel_reduce(
        "spoutflow::lattice::zone_means", Kokkos::RangePolicy<Exec>(exec, 0, int(zn.extent(0))),
        KOKKOS_LAMBDA(const int c, IntArray<num_zones>& s) {
          const int z = zn(c);
          if (z < 0 || fl(c) == lattice_solid) return;
          const double v = double(u(c, 2));
          s.v[z] += to_fixed(v > bound ? bound : (v < -bound ? -bound : v), unit);
        },
        IntArraySum<num_zones, Kokkos::HostSpace>(sum));
    reduce.sum_in_place(sum.v, num_zones);
    std::array<double, num_zones> mean{};
    for (int z = 0; z < num_zones; ++z) mean[z] = cells[z] > 0 ? double(sum.v[z]) * unit / double(cells[z]) : 0.0;
    return mean;
  }
};

// The zone map of a lattice over the bed it was built from (cell (i, j, k) has its centre at
// origin + (i + 0.5, j + 0.5, k + 0.5) dx; index x fastest). On a slab (`slab`, with `origin` the
// whole box's and `reduce` its sums over the slabs) k is the global plane and halo cells are in
// no zone, so that every cell of the whole lattice counts once.
template <class Mem>
LatticeZoneMeans<Mem> make_lattice_zone_means(const SpoutBed<double>& bed, const LatticeDims& dims,
                                              const double origin[3], double dx,
                                              const Kokkos::View<std::uint8_t*, Mem>& flags,
                                              const LatticeSlab* slab = nullptr, const SlabReduce& reduce = {}) {
  LatticeZoneMeans<Mem> m;
  m.zone = Kokkos::View<std::int8_t*, Mem>("spoutflow::lattice::zone_of_cell", std::size_t(dims.ncell()));
  m.flags = flags;
  m.reduce = reduce;
  const LatticeSlab sl = slab ? *slab : LatticeSlab::whole(dims.nz);
  auto h = Kokkos::create_mirror_view(m.zone);
  std::size_t c = 0;
  for (int k = 0; k < dims.nz; ++k)
    for (int j = 0; j < dims.ny; ++j)
      for (int i = 0; i < dims.nx; ++i, ++c) {
        const bool owned = k >= sl.halo_lo && k < sl.halo_lo + sl.count;
        const Vec3<double> p{origin[0] + (i + 0.5) * dx, origin[1] + (j + 0.5) * dx,
                             origin[2] + (sl.global_plane(k) + 0.5) * dx};
        const int z = owned ? gas_zone(bed, p) : -1;
        h(c) = std::int8_t(z);
        if (z >= 0) ++m.cells[std::size_t(z)];
      }
  reduce.sum_in_place(m.cells.data(), num_zones);
  Kokkos::deep_copy(m.zone, h);
  return m;
}

}  // namespace spoutflow
