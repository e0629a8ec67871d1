// communicator.cpp: the MPI calls of communicator.hpp (C API of Open MPI, or none without MPI).
#include "communicator.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#ifdef SPOUTFLOW_HAVE_MPI
// The C API only: the deprecated C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace spoutflow {

namespace {
Communicator& mutable_world() {
  static Communicator w;
  return w;
}

#ifdef SPOUTFLOW_HAVE_MPI
// An MPI count is an int: larger messages are refused, not truncated.
int mpi_count(std::size_t n, const char* what) {
  if (n > std::size_t(std::numeric_limits<int>::max()))
    throw std::runtime_error(std::string("MPI: ") + what + " of " + std::to_string(n) + " elements is more than 2^31 - 1");
  return int(n);
}
MPI_Comm node_comm(void* p) { return p ? *static_cast<MPI_Comm*>(p) : MPI_COMM_SELF; }
#endif
}  // namespace

const Communicator& Communicator::world() { return mutable_world(); }

bool Communicator::built_with_mpi() {
#ifdef SPOUTFLOW_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void Communicator::sum(std::int64_t* v, std::size_t n) const {
#ifdef SPOUTFLOW_HAVE_MPI
  if (!mpi_ || size_ == 1 || n == 0) return;
  MPI_Allreduce(MPI_IN_PLACE, v, mpi_count(n, "a sum"), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  ++collectives_;
  bytes_sent_ += std::int64_t(n * sizeof(std::int64_t));
#else
  (void)v;
  (void)n;
#endif
}

std::int64_t Communicator::max(std::int64_t v) const {
#ifdef SPOUTFLOW_HAVE_MPI
  if (!mpi_ || size_ == 1) return v;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT64_T, MPI_MAX, MPI_COMM_WORLD);
  ++collectives_;
  bytes_sent_ += std::int64_t(sizeof v);
#endif
  return v;
}

std::vector<std::int64_t> Communicator::all_gather(const std::int64_t* v, std::size_t n) const {
  std::vector<std::int64_t> out(n * std::size_t(size_));
#ifdef SPOUTFLOW_HAVE_MPI
  if (mpi_ && size_ > 1) {
    MPI_Allgather(v, mpi_count(n, "a gather"), MPI_INT64_T, out.data(), int(n), MPI_INT64_T, MPI_COMM_WORLD);
    ++collectives_;
    bytes_sent_ += std::int64_t(n * sizeof(std::int64_t));
    return out;
  }
#endif
  std::memcpy(out.data(), v, n * sizeof(std::int64_t));
  return out;
}

std::vector<unsigned char> Communicator::gather_bytes(const void* data, std::size_t bytes) const {
  return gather_rounds(data, bytes, false);
}
std::vector<unsigned char> Communicator::all_gather_bytes(const void* data, std::size_t bytes) const {
  return gather_rounds(data, bytes, true);
}

std::vector<unsigned char> Communicator::gather_rounds(const void* data, std::size_t bytes, bool to_all) const {
  std::vector<unsigned char> out;
#ifdef SPOUTFLOW_HAVE_MPI
  if (mpi_ && size_ > 1) {
    // Every rank learns every size, then the bytes go in rounds of at most 2^31 - 1 in all (MPI's
    // counts and displacements are ints): rank r's k-th piece is its bytes [k per, (k + 1) per).
    const std::int64_t mine = std::int64_t(bytes);
    const std::vector<std::int64_t> sizes = all_gather(&mine, 1);
    const std::int64_t per = std::max<std::int64_t>(1, std::numeric_limits<int>::max() / size_);
    std::vector<std::int64_t> at(sizes.size(), 0);   // where rank r's bytes start in `out`
    std::int64_t total = 0, rounds = 0;
    for (std::size_t r = 0; r < sizes.size(); ++r) {
      at[r] = total;
      total += sizes[r];
      rounds = std::max(rounds, (sizes[r] + per - 1) / per);
    }
    const bool receives = to_all || root();
    if (receives) out.resize(std::size_t(total));
    const auto* src = static_cast<const unsigned char*>(data);
    std::vector<unsigned char> piece;
    std::vector<int> counts(sizes.size()), offsets(sizes.size());
    for (std::int64_t k = 0; k < rounds; ++k) {
      auto part = [&](std::int64_t n) { return int(std::clamp<std::int64_t>(n - k * per, 0, per)); };
      int room = 0;
      for (std::size_t r = 0; r < sizes.size(); ++r) {
        counts[r] = part(sizes[r]);
        offsets[r] = room;
        room += counts[r];
      }
      if (receives) piece.resize(std::size_t(room));
      if (to_all)
        MPI_Allgatherv(src + std::min(mine, k * per), part(mine), MPI_BYTE, piece.data(), counts.data(), offsets.data(),
                       MPI_BYTE, MPI_COMM_WORLD);
      else
        MPI_Gatherv(src + std::min(mine, k * per), part(mine), MPI_BYTE, piece.data(), counts.data(), offsets.data(),
                    MPI_BYTE, 0, MPI_COMM_WORLD);
      ++collectives_;
      if (receives)
        for (std::size_t r = 0; r < sizes.size(); ++r)
          std::memcpy(out.data() + at[r] + k * per, piece.data() + offsets[r], std::size_t(counts[r]));
    }
    bytes_sent_ += mine;
    return out;
  }
#else
  (void)to_all;
#endif
  const auto* p = static_cast<const unsigned char*>(data);
  out.assign(p, p + bytes);
  return out;
}

void Communicator::max(double* v, std::size_t n) const {
#ifdef SPOUTFLOW_HAVE_MPI
  if (!mpi_ || size_ == 1 || n == 0) return;
  MPI_Allreduce(MPI_IN_PLACE, v, mpi_count(n, "a max"), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  ++collectives_;
  bytes_sent_ += std::int64_t(n * sizeof(double));
#else
  (void)v;
  (void)n;
#endif
}

void Communicator::exchange(int to, const void* send, int from, void* recv, std::size_t bytes) const {
#ifdef SPOUTFLOW_HAVE_MPI
  if (mpi_ && size_ > 1) {
    const int count = mpi_count(bytes, "a neighbour exchange");
    MPI_Sendrecv(send, count, MPI_BYTE, to < 0 ? MPI_PROC_NULL : to, 7, recv, count, MPI_BYTE,
                 from < 0 ? MPI_PROC_NULL : from, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (to >= 0) {
      ++messages_;
      bytes_sent_ += std::int64_t(bytes);
    }
    return;
  }
#endif
  // One rank: its own neighbour (a periodic axis on one rank) or none.
  if (to == rank_ && from == rank_) std::memcpy(recv, send, bytes);
}

AgreedFailure Communicator::agree(int code, const std::string& message) const {
  AgreedFailure f;
  if (!mpi_ || size_ == 1) {
    if (code != 0) f = {code, rank_, message};
    return f;
  }
#ifdef SPOUTFLOW_HAVE_MPI
  int first = code != 0 ? rank_ : size_;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  ++collectives_;
  bytes_sent_ += std::int64_t(sizeof first);
  if (first == size_) return f;
  std::int64_t head[2] = {code, std::int64_t(message.size())};
  MPI_Bcast(head, 2, MPI_INT64_T, first, MPI_COMM_WORLD);
  std::string text = rank_ == first ? message : std::string(std::size_t(head[1]), ' ');
  MPI_Bcast(text.data(), int(head[1]), MPI_CHAR, first, MPI_COMM_WORLD);
  f = {int(head[0]), first, text};
#endif
  return f;
}

void Communicator::abort(int code) const {
#ifdef SPOUTFLOW_HAVE_MPI
  if (mpi_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

// A process that a launcher started (mpirun/mpiexec of Open MPI or MPICH, srun with PMI or PMIx)
// finds its variables; a plain start runs as one rank without MPI_Init (Open MPI's singleton start
// costs a second and spawns a daemon, for nothing).
#ifdef SPOUTFLOW_HAVE_MPI
static bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}
#endif

MpiSession::MpiSession(int* argc, char*** argv) {
#ifdef SPOUTFLOW_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  // Only the main thread calls MPI, outside the kernels' parallel regions: funneled is enough.
  if (provided < MPI_THREAD_FUNNELED)
    std::fprintf(stderr, "spoutflow: note: this MPI gives thread level %d, below MPI_THREAD_FUNNELED\n", provided);
  Communicator& w = mutable_world();
  w.mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
  auto* node = new MPI_Comm;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, w.rank_, MPI_INFO_NULL, node);
  MPI_Comm_rank(*node, &w.node_rank_);
  MPI_Comm_size(*node, &w.node_size_);
  w.node_comm_ = node;
#else
  (void)argc;
  (void)argv;
  // A launcher started several copies of a build without MPI: each would run the whole scene into
  // the same folder.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* n = std::getenv(v);
    if (n && std::atoi(n) > 1) {
      std::fprintf(stderr, "spoutflow: started as one of %s processes (%s), but this build has no MPI: rebuild with "
                   "-DSPOUTFLOW_MPI=ON (Open MPI: libopenmpi-dev), or run it without mpirun\n", n, v);
      std::exit(2);
    }
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef SPOUTFLOW_HAVE_MPI
  Communicator& w = mutable_world();
  if (!w.mpi_) return;
  if (w.node_comm_) {
    MPI_Comm c = node_comm(w.node_comm_);
    MPI_Comm_free(&c);
    delete static_cast<MPI_Comm*>(w.node_comm_);
    w.node_comm_ = nullptr;
  }
  w.mpi_ = false;
  MPI_Finalize();
#endif
}

}  // namespace spoutflow
