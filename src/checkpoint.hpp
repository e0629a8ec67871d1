// checkpoint.hpp: the full state of a run (particles, step, statistics accumulators, lattice
// populations) written to one HDF5 file and read back, so that a run split in two gives the
// same particles and statistics, bit for bit, as the run in one piece.
//
// The run lists its state once, in one function that calls `ar.io(name, ...)` for every array;
// the writer and the reader both pass through that function, so what is saved is what is
// restored. A checkpoint is refused (IoError) when its format or spoutflow version differs,
// when its content hash fails (damaged or truncated), or when it comes from another scene: it
// stores the scene's state text (every key that changes the physics, scene_state_text) and the
// message names the first key that differs.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "hdf5_file.hpp"
#include "kokkos_compat.hpp"

namespace spoutflow {

constexpr const char* checkpoint_format = "spoutflow-checkpoint-1";

class CheckpointWriter {
 public:
  static constexpr bool loading = false;
  CheckpointWriter(const std::string& path, const std::string& scene_text, const std::string& version);

  template <class View>
  void io(const std::string& name, const View& v) {
    using T = std::remove_const_t<typename View::value_type>;
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    // a host mirror of a contiguous View is contiguous in its own layout; the reader uses the same
    out_.write("state/" + name, reinterpret_cast<const T*>(h.data()), h.span());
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
  // Opens, verifies the content hash, and checks format, version and scene (IoError otherwise).
  CheckpointReader(const std::string& path, const std::string& scene_text, const std::string& version);

  template <class View>
  void io(const std::string& name, const View& v) {
    using T = std::remove_const_t<typename View::value_type>;
    const std::vector<T> data = read<T>(name, v.span());
    auto h = Kokkos::create_mirror_view(v);
    std::memcpy(static_cast<void*>(h.data()), data.data(), data.size() * sizeof(T));
    Kokkos::deep_copy(v, h);
  }
  template <class T>
  void io_array(const std::string& name, T* data, std::size_t n) {
    const std::vector<T> v = read<T>(name, n);
    std::memcpy(static_cast<void*>(data), v.data(), n * sizeof(T));
  }
  template <class T>
  void io_scalar(const std::string& name, T& value) {
    io_array(name, &value, 1);
  }
  const std::string& path() const { return in_.path(); }

 private:
  template <class T>
  std::vector<T> read(const std::string& name, std::size_t n) {
    std::vector<T> v = in_.read<T>("state/" + name);
    if (v.size() != n)
      throw IoError(in_.path() + ": state/" + name + " has " + std::to_string(v.size()) + " values, this run has " +
                    std::to_string(n));
    return v;
  }
  H5In in_;
};

// The first line in which two scene state texts differ, as "key = a here, b in the checkpoint".
std::string first_difference(const std::string& here, const std::string& there);

}  // namespace spoutflow
