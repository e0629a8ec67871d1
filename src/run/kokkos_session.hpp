// kokkos_session.hpp: the one Kokkos lifetime of a spoutflow process (Kokkos may be initialised only once),
// with the thread count and the user's --kokkos-* flags passed through to Kokkos untouched; the
// flags it does not know are reported back (ignored()).
#pragma once
#include <cstdlib>
#include <string>
#include <vector>

#include "kokkos_compat.hpp"
#if defined(KOKKOS_ENABLE_CUDA)
#include <cuda_runtime_api.h>
#endif

namespace spoutflow {

class KokkosSession {
 public:
  // node_rank >= 0 (a rank under MPI) in a GPU build: rank k of a node on visible GPU k modulo their
  // number, unless a --kokkos-device... or --kokkos-num-devices flag says otherwise.
  KokkosSession(int threads, const std::vector<std::string>& passthrough, int node_rank = -1) {
    // Unpinned threads unless the user says otherwise: on shared 2-vCPU machines pinning buys
    // nothing, and Kokkos warns when the variable is unset.
    setenv("OMP_PROC_BIND", "false", /*overwrite=*/0);
    args_.push_back("spoutflow");
    for (const auto& a : passthrough) args_.push_back(a);
    if (threads > 0) args_.push_back(compat::num_threads_flag(threads));
#if defined(KOKKOS_ENABLE_CUDA)
    bool device_given = false;
    for (const auto& a : passthrough)
      device_given = device_given || a.rfind("--kokkos-device", 0) == 0 || a.rfind("--kokkos-num-devices", 0) == 0 ||
                     a.rfind("--kokkos-map-device", 0) == 0;
    if (node_rank >= 0 && !device_given) {
      // the visible GPUs in turn (one per rank, or one for all where CUDA_VISIBLE_DEVICES gives each rank its own)
      int devices = 0;
      if (cudaGetDeviceCount(&devices) != cudaSuccess || devices < 1) devices = 1;
      args_.push_back(compat::device_id_flag(node_rank % devices));
    }
#else
    (void)node_rank;
#endif
    for (auto& a : args_) argv_.push_back(a.data());
    int argc = int(argv_.size());
    Kokkos::initialize(argc, argv_.data());
    // Kokkos (3.4 as 4.x) takes the flags it knows out of argv and leaves the rest, which it
    // ignores (3.4 without a word): kept for the caller to refuse.
    for (int i = 1; i < argc; ++i) ignored_.push_back(argv_[std::size_t(i)]);
  }
  // The passed-through flags this Kokkos did not take.
  const std::vector<std::string>& ignored() const { return ignored_; }
  ~KokkosSession() { Kokkos::finalize(); }
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;

 private:
  std::vector<std::string> args_;
  std::vector<char*> argv_;
  std::vector<std::string> ignored_;
};

}  // namespace spoutflow
