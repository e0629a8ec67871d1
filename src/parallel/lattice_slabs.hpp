// lattice_slabs.hpp: the lattice on z slabs over the ranks (kernels/lattice/lattice_slab.hpp) — the halo
// exchange and the slabs' reductions through the Communicator, and the slabs assembled into the
// whole lattice on every rank once the spin-up is done (the gas of a run stays replicated).
#pragma once
#include <cstdint>
#include <vector>

#include "communicator.hpp"
#include "lattice_slab.hpp"
#include "lattice_solver.hpp"

namespace spoutflow {

// Sums and maxima over the ranks, each rank one slab.
inline SlabReduce slab_reduce(const Communicator& comm) {
  SlabReduce r;
  const Communicator* c = &comm;
  r.sum = [c](std::int64_t* v, int n) { c->sum(v, std::size_t(n)); };
  r.max = [c](double* v, int n) { c->max(v, std::size_t(n)); };
  return r;
}

// The halo exchange before a step: each rank sends its top face up while receiving its bottom
// halo from below, then the reverse (two MPI_Sendrecv per step, 5 nx ny populations each way).
// Staged through host buffers, so any MPI (not only a CUDA-aware one) can carry device data.
template <class Real, class Exec>
class SlabHaloExchange {
 public:
  using Mem = typename Exec::memory_space;
  SlabHaloExchange(const Communicator& comm, const LatticeDims& dims, const LatticeSlab& slab, const Exec& exec)
      : comm_(&comm), dims_(dims), slab_(slab), exec_(exec) {
    const std::int64_t n = slab_face_values(dims);
    send_ = Kokkos::View<Real*, Mem>("spoutflow::lattice::halo_send", n);
    recv_ = Kokkos::View<Real*, Mem>("spoutflow::lattice::halo_recv", n);
    send_h_ = Kokkos::create_mirror_view(send_);
    recv_h_ = Kokkos::create_mirror_view(recv_);
  }
  void operator()(const PopulationView<Real, Mem>& f) const {
    pass(f, +1);
    pass(f, -1);
  }

 private:
  const Communicator* comm_;
  LatticeDims dims_;
  LatticeSlab slab_;
  Exec exec_;
  Kokkos::View<Real*, Mem> send_, recv_;
  typename Kokkos::View<Real*, Mem>::host_mirror_type send_h_, recv_h_;

  // The rank across face `dir` (+1 up, -1 down), or -1 at a closed face.
  int neighbour(int dir) const {
    const int R = comm_->size(), r = comm_->rank();
    if (dir > 0) return slab_.halo_hi > 0 ? (r + 1) % R : -1;
    return slab_.halo_lo > 0 ? (r - 1 + R) % R : -1;
  }
  // The face towards `dir` goes that way; the halo on the other side comes from there.
  void pass(const PopulationView<Real, Mem>& f, int dir) const {
    const int to = neighbour(dir), from = neighbour(-dir);
    if (to >= 0) {
      pack_slab_face(exec_, dims_, slab_, f, dir, send_);
      exec_.fence();
      Kokkos::deep_copy(send_h_, send_);
    }
    comm_->exchange(to, send_h_.data(), from, recv_h_.data(), std::size_t(send_.extent(0)) * sizeof(Real));
    if (from >= 0) {
      Kokkos::deep_copy(recv_, recv_h_);
      unpack_slab_halo(exec_, dims_, slab_, f, -dir, recv_);
      exec_.fence();
    }
  }
};

// Which arrays a gather of the slabs carries: the solver's whole state (populations, density,
// velocity, averaged velocity: a checkpoint's, the end of the spin-up) or the velocity alone (what
// the particles read after each coupled gas advance).
enum class SlabParts { state, velocity };

namespace lattice_slabs_detail {
// fn(k, column) over the columns of the parts (LayoutLeft: a column's cells are contiguous), in a
// fixed order; returns their number.
template <class Fn, class Pop, class Rho, class Vec>
int for_columns(SlabParts parts, Fn&& fn, const Pop& f, const Rho& rho, const Vec& u, const Vec& ua) {
  int k = 0;
  if (parts == SlabParts::state) {
    for (int q = 0; q < d3q19::Q; ++q) fn(k++, Kokkos::subview(f, Kokkos::ALL, q));
    fn(k++, rho);
  }
  for (int d = 0; d < 3; ++d) fn(k++, Kokkos::subview(u, Kokkos::ALL, d));
  if (parts == SlabParts::state)
    for (int d = 0; d < 3; ++d) fn(k++, Kokkos::subview(ua, Kokkos::ALL, d));
  return k;
}
}  // namespace lattice_slabs_detail

// Copies every rank's owned cells of the slab solver into the whole-lattice solver on every rank
// (the parts, and the step count): one all-gather. The slabs are in rank order, and within each
// the owned cells run in the whole lattice's order.
template <class Real, class Exec>
void assemble_slabs(const LatticeSolver<Real, Exec>& slab, LatticeSolver<Real, Exec>& whole, const Communicator& comm,
                    SlabParts parts = SlabParts::state) {
  using lattice_slabs_detail::for_columns;
  const std::int64_t plane = std::int64_t(slab.geom.dims.nx) * slab.geom.dims.ny;
  const std::int64_t lo = slab.owned_begin(), n = slab.owned_end() - lo;
  const int cols = for_columns(parts, [](int, const auto&) {}, slab.f, slab.rho, slab.u, slab.u_avg);
  Kokkos::View<Real**, Kokkos::LayoutLeft, Kokkos::HostSpace> mine(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "spoutflow::lattice::slab_owned"), std::size_t(n), cols);
  auto pack = [&](int k, const auto& col) {
    const auto part = Kokkos::subview(col, Kokkos::make_pair(std::int64_t(lo), std::int64_t(lo + n)));
    Kokkos::deep_copy(Kokkos::subview(mine, Kokkos::ALL, k), part);
  };
  for_columns(parts, pack, slab.f, slab.rho, slab.u, slab.u_avg);
  const std::vector<unsigned char> all = comm.all_gather_bytes(mine.data(), std::size_t(n) * cols * sizeof(Real));

  // Rank r's block of `all` holds its owned cells, column after column: each run straight into
  // the whole solver's column.
  using Unmanaged = Kokkos::View<const Real*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>>;
  std::int64_t at = 0;   // values into `all`
  const Real* values = reinterpret_cast<const Real*>(all.data());
  for (int r = 0; r < comm.size(); ++r) {
    const LatticeSlab sr = LatticeSlab::of(slab.geom.slab.nz, slab.geom.slab.periodic, r, comm.size());
    const std::int64_t first = std::int64_t(sr.first) * plane, count = std::int64_t(sr.count) * plane;
    auto unpack = [&](int, const auto& col) {
      Kokkos::deep_copy(Kokkos::subview(col, Kokkos::make_pair(first, first + count)), Unmanaged(values + at, count));
      at += count;
    };
    for_columns(parts, unpack, whole.f, whole.rho, whole.u, whole.u_avg);
  }
  whole.set_steps(slab.steps());
}

// A slab's planes (halos too, or the owned ones only) of one column of the whole lattice.
template <class To, class From>
void copy_slab_planes(const LatticeSlab& sl, std::int64_t plane, const To& to, const From& from, bool halos = true) {
  for (int kl = 0; kl < sl.local_nz(); ++kl) {
    if (!halos && (kl < sl.halo_lo || kl >= sl.halo_lo + sl.count)) continue;
    const std::int64_t g = std::int64_t(sl.global_plane(kl)) * plane, l = std::int64_t(kl) * plane;
    Kokkos::deep_copy(Kokkos::subview(to, Kokkos::make_pair(l, l + plane)), Kokkos::subview(from, Kokkos::make_pair(g, g + plane)));
  }
}

// The reverse of assemble_slabs, on each rank alone: its slab's planes, halos included, from the
// whole solver's state (a restart reads the whole lattice on every rank).
template <class Real, class Exec>
void scatter_to_slab(const LatticeSolver<Real, Exec>& whole, LatticeSolver<Real, Exec>& slab) {
  using lattice_slabs_detail::for_columns;
  const std::int64_t plane = std::int64_t(slab.geom.dims.nx) * slab.geom.dims.ny;
  std::vector<Kokkos::View<const Real*, Kokkos::LayoutStride, typename Exec::memory_space>> from;
  for_columns(SlabParts::state, [&](int, const auto& col) { from.push_back(col); }, whole.f, whole.rho, whole.u,
              whole.u_avg);
  auto copy = [&](int k, const auto& col) { copy_slab_planes(slab.geom.slab, plane, col, from[std::size_t(k)]); };
  for_columns(SlabParts::state, copy, slab.f, slab.rho, slab.u, slab.u_avg);
  slab.set_steps(whole.steps());
}

// The force density the whole solver holds (two-way: the ranks' summed deposit) on the slab's
// owned cells, where its next step reads it.
template <class Real, class Exec>
void share_force_with_slab(const LatticeSolver<Real, Exec>& whole, LatticeSolver<Real, Exec>& slab) {
  const std::int64_t plane = std::int64_t(slab.geom.dims.nx) * slab.geom.dims.ny;
  for (int d = 0; d < 3; ++d)
    copy_slab_planes(slab.geom.slab, plane, Kokkos::subview(slab.force, Kokkos::ALL, d),
                     Kokkos::subview(whole.force, Kokkos::ALL, d), false);
}

}  // namespace spoutflow
