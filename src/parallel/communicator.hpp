// communicator.hpp: every MPI call spoutflow makes goes through the Communicator below (MPI_COMM_WORLD
// and its node-local split); no kernel and no other file talks MPI. Without MPI (SPOUTFLOW_MPI off)
// it is a one-rank stand-in with the same interface, so the engine has one code path.
// All sums are of integers: exact and independent of the rank count (docs/physics.md 8.3).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace spoutflow {

// The ids a rank owns: first .. first + count - 1 of 0 .. total - 1, the remainder spread one
// each over the first ranks (3 ranks of 10: 4, 3, 3).
struct IdBlock {
  std::uint64_t first = 0, count = 0;
  static IdBlock of(std::uint64_t total, int rank, int ranks) {
    const std::uint64_t base = total / std::uint64_t(ranks), extra = total % std::uint64_t(ranks), r = std::uint64_t(rank);
    return {r * base + (r < extra ? r : extra), base + (r < extra ? 1 : 0)};
  }
};

// A failure one rank met, agreed on by every rank (Communicator::agree): the exit code and the
// message of the lowest failing rank.
struct AgreedFailure {
  int code = 0;          // 0: no rank failed
  int rank = -1;         // the lowest rank that failed
  std::string message;
};

class Communicator {
 public:
  // MPI_COMM_WORLD once MpiSession has started MPI; otherwise one rank.
  static const Communicator& world();
  static bool built_with_mpi();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  int node_rank() const { return node_rank_; }   // rank among the ranks of this node
  int node_size() const { return node_size_; }

  // In place, on every rank: v[k] = the sum over ranks of v[k].
  void sum(std::int64_t* v, std::size_t n) const;
  std::int64_t sum(std::int64_t v) const { sum(&v, 1); return v; }
  std::int64_t max(std::int64_t v) const;
  // Every rank's n values, rank after rank (n the same on every rank), on every rank.
  std::vector<std::int64_t> all_gather(const std::int64_t* v, std::size_t n) const;
  void max(double* v, std::size_t n) const;   // in place, on every rank: v[k] = the max over ranks
  // Rank 0 gets every rank's bytes, rank after rank (counts may differ); the others get nothing.
  std::vector<unsigned char> gather_bytes(const void* data, std::size_t bytes) const;
  // The same on every rank.
  std::vector<unsigned char> all_gather_bytes(const void* data, std::size_t bytes) const;
  // Point to point: sends `bytes` to rank `to` while receiving as many from rank `from` (-1: no
  // such neighbour); every rank of a neighbour exchange calls it in the same order.
  void exchange(int to, const void* send, int from, void* recv, std::size_t bytes) const;

  // Collective: each rank gives its failure (code 0: none); every rank returns the same result.
  AgreedFailure agree(int code, const std::string& message) const;
  // Ends every rank now with `code` (a failure met where the others may be inside a collective).
  [[noreturn]] void abort(int code) const;

  // Bytes this rank has sent through the calls above, how many collectives it took part in and
  // how many point-to-point messages it sent (the scaling model's counts: perf/scaling.py).
  std::int64_t bytes_sent() const { return bytes_sent_; }
  std::int64_t collectives() const { return collectives_; }
  std::int64_t messages() const { return messages_; }

 private:
  friend class MpiSession;
  int rank_ = 0, size_ = 1, node_rank_ = 0, node_size_ = 1;
  mutable std::int64_t bytes_sent_ = 0, collectives_ = 0, messages_ = 0;
  bool mpi_ = false;
  void* node_comm_ = nullptr;   // MPI_Comm of this node's ranks (opaque here: mpi.h stays in the .cpp)
  std::vector<unsigned char> gather_rounds(const void* data, std::size_t bytes, bool to_all) const;
};

// The MPI lifetime of a process (before Kokkos, after it in reverse): MPI_Init_thread (funneled: only
// the main thread calls MPI), and MPI_Finalize at the end. Without MPI it does nothing.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

}  // namespace spoutflow
