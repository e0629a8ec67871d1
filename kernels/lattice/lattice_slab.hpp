// lattice_slab.hpp: a lattice split into slabs of z planes, one per rank — the planes a slab owns,
// the halo plane it keeps of each neighbour, the packing of the populations that cross a face,
// and how a slab's partial sums and maxima are combined over all slabs (SlabReduce).
//
// Why slabs with one halo plane: every rule of a lattice step reads populations at most one link
// away (pull streaming; Bouzidi's second node x + c_q; the outlet reads its own cell:
// lattice_geometry.hpp), so a neighbour needs, per face, only the plane next to it and only the
// five populations with c_z pointing across. Slabs keep a slab's cells one contiguous index range
// (x fastest), so the kernels run unchanged on the local lattice (its planes: the halos and the
// owned planes between them). A slab computes exactly what the whole lattice computes on its
// planes — the same cells, the same classification, the same arithmetic — so the field is the
// one-domain field bit for bit (tests/test_lattice_slabs.cpp).
#pragma once
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "lattice_d3q19.hpp"

namespace spoutflow {

struct LatticeSlab {
  int nz = 1;                     // planes of the whole lattice
  int first = 0, count = 1;       // owned planes: first .. first + count - 1 (global)
  int halo_lo = 0, halo_hi = 0;   // halo planes kept below / above: 0 at a closed face or on one slab
  bool periodic = false;          // z periodic: the first and last slabs are neighbours

  static LatticeSlab whole(int nz, bool periodic = false) { return {nz, 0, nz, 0, 0, periodic}; }
  // Slab `rank` of `ranks`, the planes spread like particle ids (the remainder one each on the
  // first slabs). Throws when a slab would get no plane.
  static LatticeSlab of(int nz, bool periodic, int rank, int ranks) {
    if (ranks <= 1) return whole(nz, periodic);
    if (nz < ranks)
      throw std::invalid_argument("lattice slabs: " + std::to_string(nz) + " planes cannot be split over " +
                                  std::to_string(ranks) + " ranks (at most one rank per z plane)");
    LatticeSlab s;
    s.nz = nz;
    s.periodic = periodic;
    const int base = nz / ranks, extra = nz % ranks;
    s.first = rank * base + (rank < extra ? rank : extra);
    s.count = base + (rank < extra ? 1 : 0);
    s.halo_lo = (periodic || s.first > 0) ? 1 : 0;
    s.halo_hi = (periodic || s.first + s.count < nz) ? 1 : 0;
    return s;
  }
  bool split() const { return count < nz; }
  int local_nz() const { return count + halo_lo + halo_hi; }
  // The global plane of local plane kl (a periodic halo wraps around).
  int global_plane(int kl) const {
    const int k = first - halo_lo + kl;
    return periodic ? (k % nz + nz) % nz : k;
  }
  // Local cell index of the first owned cell and one past the last (cells of `plane` cells each).
  std::int64_t owned_begin(std::int64_t plane) const { return std::int64_t(halo_lo) * plane; }
  std::int64_t owned_end(std::int64_t plane) const { return std::int64_t(halo_lo + count) * plane; }
  // A local cell index plus this is the cell's index in the whole lattice (unwrapped).
  std::int64_t global_shift(std::int64_t plane) const { return std::int64_t(first - halo_lo) * plane; }
};

// Combines a slab's partial results over every slab (on one slab both are no-ops). Integer sums
// are exact, maxima order-independent: the combined values are the one-domain values.
struct SlabReduce {
  std::function<void(std::int64_t*, int)> sum;   // in place: v[k] = sum over slabs
  std::function<void(double*, int)> max;         // in place: v[k] = max over slabs
  void sum_in_place(std::int64_t* v, int n) const {
    if (sum) sum(v, n);
  }
  void max_in_place(double* v, int n) const {
    if (max) max(v, n);
  }
};

namespace lattice_slab_detail {
// The five directions with c_z = dir (+1 or -1), in q order.
inline void crossing(int dir, int (&q5)[5]) {
  int n = 0;
  for (int q = 1; q < d3q19::Q; ++q)
    if (d3q19::cz(q) == dir) q5[n++] = q;
}
struct Crossing {
  int q[5];
};
}  // namespace lattice_slab_detail

// Populations per face message: 5 per cell of a plane.
inline std::int64_t slab_face_values(const LatticeDims& d) { return 5 * std::int64_t(d.nx) * d.ny; }

// Packs the owned plane next to face `dir` (+1: top, sent up; -1: bottom, sent down): the five
// populations leaving across it, q-major, cells of the plane in index order.
template <class Real, class Exec, class Mem>
void pack_slab_face(const Exec& exec, const LatticeDims& d, const LatticeSlab& s,
                    const PopulationView<Real, Mem>& f, int dir, const Kokkos::View<Real*, Mem>& buf) {
  lattice_slab_detail::Crossing c;
  lattice_slab_detail::crossing(dir, c.q);
  const int plane = d.nx * d.ny;
  const int k = dir > 0 ? s.halo_lo + s.count - 1 : s.halo_lo;
  const int base = k * plane;
  Kokkos::parallel_for(
      "spoutflow::lattice::pack_slab_face", Kokkos::RangePolicy<Exec>(exec, 0, 5 * plane), KOKKOS_LAMBDA(const int n) {
        const int m = n / plane, cell = n - m * plane;
        buf(n) = f(base + cell, c.q[m]);
      });
}

// Unpacks a neighbour's face into the halo on side `dir` (-1: the bottom halo, which holds the
// populations moving up, c_z = +1; +1: the top halo, c_z = -1).
template <class Real, class Exec, class Mem>
void unpack_slab_halo(const Exec& exec, const LatticeDims& d, const LatticeSlab& s,
                      const PopulationView<Real, Mem>& f, int dir, const Kokkos::View<Real*, Mem>& buf) {
  lattice_slab_detail::Crossing c;
  lattice_slab_detail::crossing(-dir, c.q);
  const int plane = d.nx * d.ny;
  const int k = dir > 0 ? s.local_nz() - 1 : 0;
  const int base = k * plane;
  Kokkos::parallel_for(
      "spoutflow::lattice::unpack_slab_halo", Kokkos::RangePolicy<Exec>(exec, 0, 5 * plane), KOKKOS_LAMBDA(const int n) {
        const int m = n / plane, cell = n - m * plane;
        f(base + cell, c.q[m]) = buf(n);
      });
}

}  // namespace spoutflow
