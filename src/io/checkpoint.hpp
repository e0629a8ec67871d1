// checkpoint.hpp: the full state of a run (particles, step, statistics accumulators, lattice
// populations) written to one HDF5 file and read back, so that a run split in two gives the
// same particles and statistics, bit for bit, as the run in one piece.
//
// The run lists its state once, in one function that calls `ar.io(name, ...)` for every array;
// the writer and the reader both pass through that function, so what is saved is what is
// restored. A checkpoint is refused (IoError) when its format or spoutflow version differs or
// its content hash fails (damaged or truncated), and (SceneError: bad input) when it comes from
// another scene: it stores the scene's state text (every key that changes the physics,
// scene_state_text) and the message names the first key that differs.
//
// Arrays are stored in one order whatever the backend: a rank-2 View (i, j) becomes a (rows,
// cols) dataset in row-major order (HDF5's own), read back into the View's layout element by
// element. Default layouts differ (LayoutRight on OpenMP, LayoutLeft on CUDA), so raw memory
// would scramble a checkpoint moved between backends. The order is recorded (root attribute
// array_order = "row-major"); a checkpoint of format 1 (spoutflow 0.1.0) stored raw memory and
// did not record whose, so it is refused, not guessed.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "hdf5_file.hpp"
#include "kokkos_compat.hpp"

namespace spoutflow {

constexpr const char* checkpoint_format = "spoutflow-checkpoint-2";
constexpr const char* checkpoint_array_order = "row-major";

namespace checkpoint_detail {

// A host View's values in logical row-major order: (i, j) at i * extent(1) + j, whatever its layout.
template <class T, class H>
std::vector<T> row_major(const H& h) {
  std::vector<T> out;
  out.reserve(h.size());
  if constexpr (unsigned(H::rank) == 1) {
    for (std::size_t i = 0; i < h.extent(0); ++i) out.push_back(h(i));
  } else {
    for (std::size_t i = 0; i < h.extent(0); ++i)
      for (std::size_t j = 0; j < h.extent(1); ++j) out.push_back(h(i, j));
  }
  return out;
}

// The inverse: row-major values `d` (as many as h has) into the host View h.
template <class T, class H>
void from_row_major(const H& h, const std::vector<T>& d) {
  std::size_t k = 0;
  if constexpr (unsigned(H::rank) == 1) {
    for (std::size_t i = 0; i < h.extent(0); ++i) h(i) = d[k++];
  } else {
    for (std::size_t i = 0; i < h.extent(0); ++i)
      for (std::size_t j = 0; j < h.extent(1); ++j) h(i, j) = d[k++];
  }
}

template <class View>
std::vector<std::size_t> shape(const View& v) {
  static_assert(unsigned(View::rank) == 1 || unsigned(View::rank) == 2, "a checkpoint holds rank-1 and rank-2 Views");
  if constexpr (unsigned(View::rank) == 1) return {v.extent(0)};
  else return {v.extent(0), v.extent(1)};
}

}  // namespace checkpoint_detail

class CheckpointWriter {
 public:
  static constexpr bool loading = false;
  CheckpointWriter(const std::string& path, const std::string& scene_text, const std::string& version);

  template <class View>
  void io(const std::string& name, const View& v) {
    using T = std::remove_const_t<typename View::value_type>;
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    const std::vector<T> d = checkpoint_detail::row_major<T>(h);
    const std::vector<std::size_t> dims = checkpoint_detail::shape(h);
    if (dims.size() == 1) out_.write("state/" + name, d.data(), d.size());
    else out_.write("state/" + name, d.data(), dims[0], dims[1]);
  }
  template <class T>
  void io_array(const std::string& name, T* data, std::size_t n) {
    out_.write("state/" + name, data, n);
  }
  template <class T>
  void io_scalar(const std::string& name, T& value) {
    io_array(name, &value, 1);
  }
  void commit() { out_.commit(); }

 private:
  H5Out out_;
};

class CheckpointReader {
 public:
  static constexpr bool loading = true;
  // Opens, verifies the content hash, and checks format, array order, version and scene (IoError otherwise).
  CheckpointReader(const std::string& path, const std::string& scene_text, const std::string& version);

  template <class View>
  void io(const std::string& name, const View& v) {
    using T = std::remove_const_t<typename View::value_type>;
    const std::vector<T> data = read<T>(name, checkpoint_detail::shape(v));
    auto h = Kokkos::create_mirror_view(v);
    checkpoint_detail::from_row_major(h, data);
    Kokkos::deep_copy(v, h);
  }
  template <class T>
  void io_array(const std::string& name, T* data, std::size_t n) {
    const std::vector<T> v = read<T>(name, {n});
    std::memcpy(static_cast<void*>(data), v.data(), n * sizeof(T));
  }
  template <class T>
  void io_scalar(const std::string& name, T& value) {
    io_array(name, &value, 1);
  }
  const std::string& path() const { return in_.path(); }

 private:
  // The dataset, checked against this run's shape of it (1-D: its length; 2-D: rows and columns).
  template <class T>
  std::vector<T> read(const std::string& name, const std::vector<std::size_t>& dims) {
    const std::vector<std::size_t> there = in_.shape("state/" + name);
    if (dims.size() == 1 && there.size() == 1 && there[0] != dims[0])
      throw IoError(in_.path() + ": state/" + name + " has " + std::to_string(there[0]) + " values, this run has " +
                    std::to_string(dims[0]));
    if (there != dims)
      throw IoError(in_.path() + ": state/" + name + " has shape " + shape_text(there) + ", this run has " +
                    shape_text(dims));
    return in_.read<T>("state/" + name);
  }
  static std::string shape_text(const std::vector<std::size_t>& dims);
  H5In in_;
};

// The first line in which two scene state texts differ, as "key = a here, b in the checkpoint".
std::string first_difference(const std::string& here, const std::string& there);

}  // namespace spoutflow
