// hdf5_file.hpp: the small part of HDF5 spoutflow uses (1-D and row-major 2-D datasets in groups,
// root attributes), written atomically and read back with checked types, sizes and a content hash.
//
// Writes go to `<path>.tmp.<pid>` and are renamed over `path` only by commit(), so a failed or
// interrupted write never leaves a truncated file or destroys the previous one (the file and the
// rename are synced to disk, atomic_file.hpp). commit() stores
// an FNV-1a hash of every dataset (name and bytes, in write order) and one of the root attributes
// (name and bytes, in name order); verify() recomputes both, which catches a file whose HDF5
// structure is intact but whose data or metadata were damaged.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "io_error.hpp"

namespace spoutflow {

// Element types: double, float, int64, int32, uint32, uint8, int8 (instantiated in hdf5_file.cpp).
class H5Out {
 public:
  explicit H5Out(std::string path);
  ~H5Out();   // removes the temporary file unless commit() succeeded
  H5Out(const H5Out&) = delete;
  H5Out& operator=(const H5Out&) = delete;

  // `name` may hold groups ("particles/x"); they are created as needed.
  template <class T>
  void write(const std::string& name, const T* data, std::size_t n);
  template <class T>
  void write(const std::string& name, const std::vector<T>& v) { write(name, v.data(), v.size()); }
  // A (rows, cols) dataset; `data` holds element (i, j) at i * cols + j (row-major, HDF5's order).
  template <class T>
  void write(const std::string& name, const T* data, std::size_t rows, std::size_t cols);

  void attribute(const std::string& name, const std::string& value);
  void attribute(const std::string& name, double value);
  void attribute(const std::string& name, std::int64_t value);

  void commit();
  const std::string& path() const { return path_; }

 private:
  void write_raw(const std::string& name, std::int64_t type, const void* data, const std::vector<std::size_t>& dims,
                 std::size_t elem);
  void ensure_groups(const std::string& name);
  std::string path_, tmp_;
  std::int64_t file_ = -1;
  bool committed_ = false;
  std::uint64_t hash_;
  std::string datasets_;   // comma-separated, in write order (for verify)
  std::map<std::string, std::string> attributes_;   // name -> the bytes written (for the attributes' hash)
};

class H5In {
 public:
  // Throws IoError naming the file when it is missing, not HDF5, or truncated.
  explicit H5In(std::string path);
  ~H5In();
  H5In(const H5In&) = delete;
  H5In& operator=(const H5In&) = delete;

  bool has(const std::string& name) const;
  bool has_attribute(const std::string& name) const;
  std::size_t extent(const std::string& name) const;   // number of values (all dimensions)
  std::vector<std::size_t> shape(const std::string& name) const;   // its dimensions, slowest first
  // "float64", "int32", "uint8", ... of a dataset (the names read<T>() mismatches report).
  std::string element_type(const std::string& name) const;

  // Throws IoError when the dataset is missing or of another element type.
  template <class T>
  std::vector<T> read(const std::string& name) const;

  std::string attribute_string(const std::string& name) const;
  double attribute_double(const std::string& name) const;
  std::int64_t attribute_int(const std::string& name) const;

  // Recomputes the content hash written by commit(); throws IoError on a mismatch.
  void verify() const;
  const std::string& path() const { return path_; }

 private:
  void read_raw(const std::string& name, std::int64_t type, void* data, std::size_t n, std::size_t elem) const;
  std::int64_t dataset(const std::string& name, std::int64_t type) const;
  std::map<std::string, std::string> root_attributes() const;   // every one's bytes, native order
  std::string path_;
  std::int64_t file_ = -1;
};

}  // namespace spoutflow
