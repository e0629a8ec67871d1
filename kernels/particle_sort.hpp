// particle_sort.hpp: reorders the particles by the cell of a grid (the gas lattice's) with
// Kokkos::BinSort, so that particles adjacent in memory gather from the same lattice cells and
// the sampler's cache lines are reused (STYLE.md 4; scene key run.sort_interval).
//
// A sort is a pure permutation: every per-particle array (ParticleStore::for_each_view and the
// statistics' tracking arrays) is permuted alike, and nothing a particle does depends on its
// index (the RNG is keyed by id, every statistic and the two-way deposit are integer sums), so a
// sorted run gives the same particles as an unsorted one, bit for bit, on any thread count.
// That needs a deterministic permutation: BinSort fills a bin in atomic (thread) order, so the
// key is unique (cell * n + id) and the bins are sorted within (sort_within_bins).
#pragma once
#include <algorithm>
#include <cstdint>

#include "kokkos_compat.hpp"
#include "particle_store.hpp"

namespace spoutflow {

// A box of nx * ny * nz cells of size 1 / inv_h from (x0, y0, z0); cell index i + nx (j + ny k)
// (x fastest, the lattice's own order).
struct SortGrid {
  double x0 = 0, y0 = 0, z0 = 0, inv_h = 1;
  int nx = 1, ny = 1, nz = 1;
  std::uint64_t cells() const { return std::uint64_t(nx) * std::uint64_t(ny) * std::uint64_t(nz); }
};

// Bytes per particle a sort holds while it runs (key 8, permutation 4, one scratch copy of the
// widest array 8, bin counts and offsets 2 per 4 particles); the memory check adds them.
constexpr std::size_t sort_bytes_per_particle = 8 + 4 + 8 + 2;

namespace sort_detail {
KOKKOS_INLINE_FUNCTION int cell_coord(double s, int n) {
  // clamped: a particle outside the box (escaped, or in a wall after an error) sorts to its edge
  if (!(s > 0.0)) return 0;   // NaN too
  return s >= double(n - 1) ? n - 1 : int(s);
}
}  // namespace sort_detail

// Sorts p (and, through extra(sorter), any other per-particle View) by grid cell, then id.
// extra is called with the BinSort after the particle arrays are permuted; it must call
// sorter.sort(v) on each View of extent p.size() it owns.
template <class Exec, class Real, class Mem, class Extra>
void sort_particles(const Exec&, const ParticleStore<Real, Mem>& p, const SortGrid& g, Extra&& extra) {
  const std::size_t n = p.size();
  if (n < 2) return;
  using KeyView = Kokkos::View<std::uint64_t*, Mem>;
  const KeyView key("spoutflow::sort::key", n);
  const auto x = p.x, y = p.y, z = p.z;
  const auto id = p.id;
  const std::uint64_t nn = n;
  Kokkos::parallel_for(
      "spoutflow::sort::key", Kokkos::RangePolicy<Exec>(0, n), KOKKOS_LAMBDA(const std::size_t i) {
        const int ci = sort_detail::cell_coord((double(x(i)) - g.x0) * g.inv_h, g.nx);
        const int cj = sort_detail::cell_coord((double(y(i)) - g.y0) * g.inv_h, g.ny);
        const int ck = sort_detail::cell_coord((double(z(i)) - g.z0) * g.inv_h, g.nz);
        const std::uint64_t cell = std::uint64_t(ci) + std::uint64_t(g.nx) * (std::uint64_t(cj) + std::uint64_t(g.ny) * ck);
        key(i) = cell * nn + id(i);
      });
  // n / 4 bins over the key range: a cell's particles spread over its share of the bins by id,
  // so a bin holds a few keys even in the crowded bed, and BinSort's within-bin (exchange) sort
  // stays cheap. Keys below 2^53 bin exactly in BinOp1D's double arithmetic.
  const int bins = int(std::max<std::size_t>(1, n / 4));
  using Op = Kokkos::BinOp1D<KeyView>;
  const Op op(bins, std::uint64_t(0), g.cells() * nn);
  Kokkos::BinSort<KeyView, Op> sorter(key, 0, int(n), op, /*sort_within_bins*/ true);
  sorter.create_permute_vector();
  p.for_each_view([&sorter, n](const char*, const auto& v) {
    if (v.extent(0) == n) sorter.sort(v);   // the rotation arrays are empty without a spinning wall model
  });
  extra(sorter);
}

}  // namespace spoutflow
