// rank_reduction.hpp: a run's statistics summed over its ranks once its last step is done, so that
// every table is the one process's, bit for bit: every accumulator is an integer, and integer sums
// do not depend on how the particles were split (kernels/run_statistics.hpp). What counts sample
// instants (not particles) is the same on every rank and is not summed.
#pragma once
#include <cstdint>
#include <type_traits>
#include <vector>

#include "communicator.hpp"
#include "kokkos_compat.hpp"
#include "run_statistics.hpp"
#include "zone_series.hpp"

namespace spoutflow {

// Sums a View of int64 over the ranks, in place (through a host copy: MPI reads host memory).
template <class View>
void sum_over_ranks(const Communicator& comm, const View& v) {
  if (comm.size() == 1 || v.span() == 0) return;
  static_assert(std::is_same_v<typename View::non_const_value_type, std::int64_t>, "integer sums only");
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  comm.sum(h.data(), h.span());
  Kokkos::deep_copy(v, h);
}

inline void sum_over_ranks(const Communicator& comm, std::vector<std::int64_t>& v) {
  if (comm.size() == 1) return;
  v.resize(std::size_t(comm.max(std::int64_t(v.size()))), 0);
  comm.sum(v.data(), v.size());
}

// zone_moments holds 128-bit sums as (high, low) words: gathered and added as 128-bit integers.
template <class HostView>
void sum_zone_moments(const Communicator& comm, const HostView& m) {
  if (comm.size() == 1) return;
  const std::size_t n = m.extent(0);
  std::vector<std::int64_t> mine(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    mine[2 * k] = m(k, 0);
    mine[2 * k + 1] = m(k, 1);
  }
  const std::vector<std::int64_t> all = comm.all_gather(mine.data(), mine.size());
  for (std::size_t k = 0; k < n; ++k) {
    unsigned __int128 total = 0;
    for (int r = 0; r < comm.size(); ++r) {
      const std::size_t o = std::size_t(r) * mine.size() + 2 * k;
      total += (static_cast<unsigned __int128>(std::uint64_t(all[o])) << 64) | std::uint64_t(all[o + 1]);
    }
    m(k, 0) = static_cast<std::int64_t>(std::uint64_t(total >> 64));
    m(k, 1) = static_cast<std::int64_t>(std::uint64_t(total));
  }
}

// The time series: every column but the sample instants is a sum over particles.
// Series rows (zser::fields values each, row after row) summed in place over the ranks, but their
// sample-instant column (every rank samples the same instants).
inline void sum_series_rows(const Communicator& comm, std::int64_t* rows, std::size_t n) {
  if (comm.size() == 1 || n == 0) return;
  std::vector<std::int64_t> v(rows, rows + n);
  comm.sum(v.data(), n);
  for (std::size_t k = 0; k < n; ++k)
    if (k % zser::fields != std::size_t(zser::samples)) rows[k] = v[k];
}
inline void sum_over_ranks(const Communicator& comm, const ZoneSeries& series) {
  sum_series_rows(comm, series.rows.data(), series.rows.span());
}

// Every accumulator of RunStatistics, but the per-particle tracking arrays (collect_statistics sums
// what it reads off them) and the count of sample instants.
template <class Mem>
void sum_over_ranks(const Communicator& comm, const RunStatistics<Mem>& st) {
  if (comm.size() == 1) return;
  // one call each: nvcc's front end (CUDA 13) does not take a range-for over a braced list of Views here
  sum_over_ranks(comm, st.events);
  sum_over_ranks(comm, st.cycle_hist);
  sum_over_ranks(comm, st.residence_hist);
  sum_over_ranks(comm, st.trunc_hist);
  sum_over_ranks(comm, st.vz_hist);
  sum_over_ranks(comm, st.height_count);
  sum_over_ranks(comm, st.height_vz);
  sum_over_ranks(comm, st.radius_count);
  sum_over_ranks(comm, st.radius_vz);
  sum_over_ranks(comm, st.conc_count);
  sum_over_ranks(comm, st.impacts.data);
  sum_over_ranks(comm, st.push_tally);
  sum_zone_moments(comm, st.zone_moments);
}

}  // namespace spoutflow
