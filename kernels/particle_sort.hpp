// particle_sort.hpp: reorders the particles by the cell of a grid (the gas lattice's) with
// Kokkos::BinSort, so that particles adjacent in memory gather from the same lattice cells and
// the sampler's cache lines are reused (perf/RESULTS.md 5.2; scene key run.sort_interval).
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
#include <stdexcept>
#include <string>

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

// Bytes per particle a sorter holds for the whole run (key 8, scratch 8, BinSort's permutation 8,
// bin offsets 8 and counts 4); the memory check adds them when sorting is on.
constexpr std::size_t sort_bytes_per_particle = 8 + 8 + 8 + 8 + 4;

namespace sort_detail {
KOKKOS_INLINE_FUNCTION int cell_coord(double s, int n) {
  // clamped: a particle outside the box (escaped, or in a wall after an error) sorts to its edge
  if (!(s > 0.0)) return 0;   // NaN too
  return s >= double(n - 1) ? n - 1 : int(s);
}
}  // namespace sort_detail

// Sorts the particles of a run, again and again, with buffers allocated once: allocating them
// per sort cost more than the sort (page faults on ~36 MB per 10^6 particles).
template <class Exec, class Mem = typename Exec::memory_space>
class ParticleSorter {
 public:
  using KeyView = Kokkos::View<std::uint64_t*, Mem>;
  using Op = Kokkos::BinOp1D<KeyView>;
  using Sorter = Kokkos::BinSort<KeyView, Op>;

  // n bins over the key range: a cell's particles spread over its n / cells bins by id, so a
  // bin holds about (the cell's occupancy / the mean occupancy) keys whatever n is, ~10 in the
  // resting bed; BinSort's within-bin exchange sort is quadratic in that. Keys below 2^53 bin
  // exactly in BinOp1D's double arithmetic (the scene check keeps cells x n below 9e15).
  // first_id: the store holds the ids first_id .. first_id + n - 1 (a rank's block).
  ParticleSorter(std::size_t n, const SortGrid& g, std::uint64_t first_id = 0)
      : n_(n), first_(first_id), grid_(g), key_("spoutflow::sort::key", n),
        scratch_(Kokkos::view_alloc(Kokkos::WithoutInitializing, "spoutflow::sort::scratch"), n),
        sorter_(key_, 0, int(n), Op(int(std::max<std::size_t>(n, 1)), std::uint64_t(0), g.cells() * std::uint64_t(n)),
                /*sort_within_bins*/ true) {}

  // Sorts p by grid cell, then id; extra(permute) must call permute(v) on each other View of
  // extent p.size() that belongs to the particles (the statistics' tracking arrays).
  template <class Real, class Extra>
  void sort(const ParticleStore<Real, Mem>& p, Extra&& extra) {
    if (p.size() != n_)
      throw std::invalid_argument("ParticleSorter: built for " + std::to_string(n_) + " particles, given " +
                                  std::to_string(p.size()));
    if (n_ < 2) return;
    fill_keys(p);
    // BinSort counts into its bin counts on top of what they hold, and zeroes them only between
    // counting and binning (3.4 and 4.x read), so a second create_permute_vector() would count
    // twice: zero them here (the const View it hands out is that same non-const allocation).
    const auto counts = sorter_.get_bin_count();
    const Kokkos::View<int*, Mem, Kokkos::MemoryTraits<Kokkos::Unmanaged>> c(const_cast<int*>(counts.data()),
                                                                             counts.extent(0));
    Kokkos::deep_copy(c, 0);
    sorter_.create_permute_vector();
    auto permute = [this](const auto& v) { this->permute(v); };
    p.for_each_view([this, &permute](const char*, const auto& v) {
      if (v.extent(0) == n_) permute(v);   // the rotation arrays are empty without a spinning wall model
    });
    extra(permute);
  }

  // v(i) <- v(perm(i)) through the scratch buffer (public: it launches a kernel, and nvcc rejects
  // a device lambda in a private member function).
  template <class V>
  void permute(const V& v) const {
    using T = typename V::non_const_value_type;
    static_assert(sizeof(T) <= sizeof(std::uint64_t), "the scratch buffer holds 8-byte elements");
    const Kokkos::View<T*, Mem, Kokkos::MemoryTraits<Kokkos::Unmanaged>> tmp(reinterpret_cast<T*>(scratch_.data()), n_);
    const auto perm = sorter_.get_permute_vector();
    Kokkos::parallel_for(
        "spoutflow::sort::permute", Kokkos::RangePolicy<Exec>(0, n_), KOKKOS_LAMBDA(const std::size_t i) { tmp(i) = v(perm(i)); });
    Kokkos::deep_copy(v, tmp);
  }

  template <class Real>
  void fill_keys(const ParticleStore<Real, Mem>& p) const {
    const KeyView key = key_;
    const SortGrid g = grid_;
    const auto x = p.x, y = p.y, z = p.z;
    const auto id = p.id;
    const std::uint64_t nn = n_, first = first_;
    Kokkos::parallel_for(
        "spoutflow::sort::key", Kokkos::RangePolicy<Exec>(0, n_), KOKKOS_LAMBDA(const std::size_t i) {
          const int ci = sort_detail::cell_coord((double(x(i)) - g.x0) * g.inv_h, g.nx);
          const int cj = sort_detail::cell_coord((double(y(i)) - g.y0) * g.inv_h, g.ny);
          const int ck = sort_detail::cell_coord((double(z(i)) - g.z0) * g.inv_h, g.nz);
          const std::uint64_t cell =
              std::uint64_t(ci) + std::uint64_t(g.nx) * (std::uint64_t(cj) + std::uint64_t(g.ny) * std::uint64_t(ck));
          key(i) = cell * nn + (id(i) - first);
        });
  }

 private:
  std::size_t n_;
  std::uint64_t first_ = 0;
  SortGrid grid_;
  KeyView key_;
  Kokkos::View<std::uint64_t*, Mem> scratch_;
  Sorter sorter_;
};

}  // namespace spoutflow
