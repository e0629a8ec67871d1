// hdf5_file.cpp: HDF5 C API behind H5Out/H5In; every HDF5 failure becomes an IoError that names
// the file and the dataset (HDF5's own error stack printing is switched off).
#include "hdf5_file.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <type_traits>

#include "atomic_file.hpp"

namespace spoutflow {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is held as int64");

namespace {

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, float>) return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::uint32_t>) return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
  else {
    static_assert(std::is_same_v<T, std::int8_t>, "unsupported HDF5 element type");
    return H5T_NATIVE_INT8;
  }
}

const char* type_name(hid_t t) {
  const H5T_class_t c = H5Tget_class(t);
  const std::size_t size = H5Tget_size(t);
  if (c == H5T_FLOAT) return size == 8 ? "float64" : size == 4 ? "float32" : "float";
  if (c == H5T_INTEGER) {
    const bool sign = H5Tget_sign(t) == H5T_SGN_2;
    switch (size) {
      case 1: return sign ? "int8" : "uint8";
      case 4: return sign ? "int32" : "uint32";
      case 8: return sign ? "int64" : "uint64";
      default: return "integer";
    }
  }
  if (c == H5T_STRING) return "string";
  return "other";
}

bool same_type(hid_t a, hid_t b) {
  if (H5Tget_class(a) != H5Tget_class(b) || H5Tget_size(a) != H5Tget_size(b)) return false;
  return H5Tget_class(a) != H5T_INTEGER || H5Tget_sign(a) == H5Tget_sign(b);
}

// FNV-1a, 64 bit: cheap, order-sensitive, enough to notice damaged data (not a security hash).
constexpr std::uint64_t fnv_offset = 1469598103934665603ull, fnv_prime = 1099511628211ull;
std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * fnv_prime;
  return h;
}

constexpr const char* hash_attr = "spoutflow_content_hash";
constexpr const char* list_attr = "spoutflow_datasets";
// FNV-1a over every other root attribute (name, then its bytes), in name order: the metadata a
// run reads (a gas field's grid, a checkpoint's scene) is as protected as the data.
constexpr const char* attributes_hash_attr = "spoutflow_attributes_hash";

std::uint64_t attributes_hash(const std::map<std::string, std::string>& by_name) {
  std::uint64_t h = fnv_offset;
  for (const auto& [name, bytes] : by_name) h = fnv(fnv(h, name.data(), name.size()), bytes.data(), bytes.size());
  return h;
}

// Before the first HDF5 call. HDF5 prints its error stack by default; our messages say what
// failed. And HDF5 1.10 closes the files still open at exit, where a file whose close failed (a
// full disk) is closed again and crashes the process (SIGSEGV in H5F__close_cb, found by
// tests/fault_injection.py disk): spoutflow closes every file itself, so the library is not shut
// down at exit (H5dont_atexit; a program that called HDF5 earlier, as some tests do, keeps it).
struct Silence {
  Silence() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};

// Closes an HDF5 handle at scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

void write_attribute(hid_t file, const std::string& path, const std::string& name, hid_t type, const void* value) {
  if (H5Aexists(file, name.c_str()) > 0) H5Adelete(file, name.c_str());
  const Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  const Handle attr{H5Acreate2(file, name.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0 || H5Awrite(attr.id, type, value) < 0) throw IoError(path + ": cannot write attribute " + name);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

H5Out::H5Out(std::string path) : path_(std::move(path)), hash_(fnv_offset) {
  static const Silence silence;
  tmp_ = temporary_name(path_);
  file_ = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw IoError(tmp_ + ": cannot create an HDF5 file: " + std::strerror(errno));
}

H5Out::~H5Out() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void H5Out::ensure_groups(const std::string& name) {
  for (std::size_t at = name.find('/', 1); at != std::string::npos; at = name.find('/', at + 1)) {
    const std::string g = name.substr(0, at);
    if (H5Lexists(file_, g.c_str(), H5P_DEFAULT) > 0) continue;
    const Handle grp{H5Gcreate2(file_, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    if (grp.id < 0) throw IoError(path_ + ": cannot create group " + g);
  }
}

void H5Out::write_raw(const std::string& name, std::int64_t type, const void* data, const std::vector<std::size_t>& dims,
                      std::size_t elem) {
  if (committed_) throw IoError(path_ + ": write of " + name + " after commit");
  ensure_groups(name);
  std::vector<hsize_t> h(dims.begin(), dims.end());
  std::size_t n = 1;
  for (const std::size_t d : dims) n *= d;
  const Handle space{H5Screate_simple(int(h.size()), h.data(), nullptr), H5Sclose};
  const Handle set{H5Dcreate2(file_, name.c_str(), hid_t(type), space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose};
  if (set.id < 0) throw IoError(path_ + ": cannot create dataset " + name + " (exists already, or the disk is full)");
  if (n > 0 && H5Dwrite(set.id, hid_t(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw IoError(path_ + ": cannot write dataset " + name + " (" + std::to_string(n) + " values; disk full?)");
  hash_ = fnv(fnv(hash_, name.data(), name.size()), data, n * elem);
  datasets_ += (datasets_.empty() ? "" : ",") + name;
}

template <class T>
void H5Out::write(const std::string& name, const T* data, std::size_t n) {
  write_raw(name, native_type<T>(), data, {n}, sizeof(T));
}

template <class T>
void H5Out::write(const std::string& name, const T* data, std::size_t rows, std::size_t cols) {
  write_raw(name, native_type<T>(), data, {rows, cols}, sizeof(T));
}

void H5Out::attribute(const std::string& name, const std::string& value) {
  const Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  H5Tset_strpad(type.id, H5T_STR_NULLPAD);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  write_attribute(file_, path_, name, type.id, padded.data());
  attributes_[name] = padded;
}
void H5Out::attribute(const std::string& name, double value) {
  write_attribute(file_, path_, name, H5T_NATIVE_DOUBLE, &value);
  attributes_[name] = std::string(reinterpret_cast<const char*>(&value), sizeof value);
}
void H5Out::attribute(const std::string& name, std::int64_t value) {
  write_attribute(file_, path_, name, H5T_NATIVE_INT64, &value);
  attributes_[name] = std::string(reinterpret_cast<const char*>(&value), sizeof value);
}

void H5Out::commit() {
  attribute(list_attr, datasets_);
  const std::int64_t attributes = std::int64_t(attributes_hash(attributes_));
  attribute(attributes_hash_attr, attributes);
  attribute(hash_attr, std::int64_t(hash_));
  const herr_t closed = H5Fclose(file_);
  file_ = -1;
  if (closed < 0) throw IoError(path_ + ": cannot finish the HDF5 file (disk full?)");
  replace_durably(tmp_, path_);   // removes tmp_ itself when it fails
  committed_ = true;
}

// ---------------------------------------------------------------------------------------------

H5In::H5In(std::string path) : path_(std::move(path)) {
  static const Silence silence;
  if (::access(path_.c_str(), R_OK) != 0) throw IoError(path_ + ": cannot read: " + std::strerror(errno));
  if (H5Fis_hdf5(path_.c_str()) <= 0) throw IoError(path_ + ": not an HDF5 file (or damaged at its start)");
  file_ = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw IoError(path_ + ": cannot open as HDF5: the file is truncated or damaged");
}

H5In::~H5In() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5In::has(const std::string& name) const {
  // H5Lexists needs every group on the path to exist
  for (std::size_t at = name.find('/', 1); at != std::string::npos; at = name.find('/', at + 1))
    if (H5Lexists(file_, name.substr(0, at).c_str(), H5P_DEFAULT) <= 0) return false;
  return H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0;
}

bool H5In::has_attribute(const std::string& name) const { return H5Aexists(file_, name.c_str()) > 0; }

std::int64_t H5In::dataset(const std::string& name, std::int64_t type) const {
  if (!has(name)) throw IoError(path_ + ": has no dataset " + name);
  const hid_t set = H5Dopen2(file_, name.c_str(), H5P_DEFAULT);
  if (set < 0) throw IoError(path_ + ": cannot open dataset " + name + " (damaged file)");
  if (type >= 0) {
    const Handle file_type{H5Dget_type(set), H5Tclose};
    if (!same_type(file_type.id, hid_t(type))) {
      const std::string have = type_name(file_type.id), want = type_name(hid_t(type));
      H5Dclose(set);
      throw IoError(path_ + ": dataset " + name + " holds " + have + ", expected " + want);
    }
  }
  return set;
}

std::size_t H5In::extent(const std::string& name) const {
  const Handle set{hid_t(dataset(name, -1)), H5Dclose};
  const Handle space{H5Dget_space(set.id), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  if (n < 0) throw IoError(path_ + ": cannot read the size of dataset " + name);
  return std::size_t(n);
}

std::vector<std::size_t> H5In::shape(const std::string& name) const {
  const Handle set{hid_t(dataset(name, -1)), H5Dclose};
  const Handle space{H5Dget_space(set.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank < 0) throw IoError(path_ + ": cannot read the shape of dataset " + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.id, dims.data(), nullptr) < 0)
    throw IoError(path_ + ": cannot read the shape of dataset " + name);
  return std::vector<std::size_t>(dims.begin(), dims.end());
}

std::string H5In::element_type(const std::string& name) const {
  const Handle set{hid_t(dataset(name, -1)), H5Dclose};
  const Handle type{H5Dget_type(set.id), H5Tclose};
  return type_name(type.id);
}

void H5In::read_raw(const std::string& name, std::int64_t type, void* data, std::size_t n, std::size_t) const {
  const Handle set{hid_t(dataset(name, type)), H5Dclose};
  if (n > 0 && H5Dread(set.id, hid_t(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw IoError(path_ + ": cannot read dataset " + name + ": the file is truncated or damaged");
}

template <class T>
std::vector<T> H5In::read(const std::string& name) const {
  std::vector<T> v(extent(name));
  read_raw(name, native_type<T>(), v.data(), v.size(), sizeof(T));
  return v;
}

std::string H5In::attribute_string(const std::string& name) const {
  if (!has_attribute(name)) throw IoError(path_ + ": has no attribute " + name);
  const Handle attr{H5Aopen(file_, name.c_str(), H5P_DEFAULT), H5Aclose};
  const Handle type{H5Aget_type(attr.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_STRING || H5Tis_variable_str(type.id) > 0)
    throw IoError(path_ + ": attribute " + name + " is not a fixed-length string");
  std::string s(H5Tget_size(type.id), '\0');
  if (H5Aread(attr.id, type.id, s.data()) < 0) throw IoError(path_ + ": cannot read attribute " + name);
  s.resize(std::strlen(s.c_str()));
  return s;
}

double H5In::attribute_double(const std::string& name) const {
  if (!has_attribute(name)) throw IoError(path_ + ": has no attribute " + name);
  const Handle attr{H5Aopen(file_, name.c_str(), H5P_DEFAULT), H5Aclose};
  double v = 0;
  if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &v) < 0) throw IoError(path_ + ": cannot read attribute " + name);
  return v;
}

std::int64_t H5In::attribute_int(const std::string& name) const {
  if (!has_attribute(name)) throw IoError(path_ + ": has no attribute " + name);
  const Handle attr{H5Aopen(file_, name.c_str(), H5P_DEFAULT), H5Aclose};
  std::int64_t v = 0;
  if (H5Aread(attr.id, H5T_NATIVE_INT64, &v) < 0) throw IoError(path_ + ": cannot read attribute " + name);
  return v;
}

void H5In::verify() const {
  if (!has_attribute(hash_attr) || !has_attribute(list_attr))
    throw IoError(path_ + ": has no content hash: not written by spoutflow, or not finished");
  const std::string list = attribute_string(list_attr);
  std::uint64_t h = fnv_offset;
  std::vector<unsigned char> buf;
  for (std::size_t start = 0; start < list.size();) {
    std::size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(start, end - start);
    start = end + 1;
    const Handle set{hid_t(dataset(name, -1)), H5Dclose};
    const Handle type{H5Dget_type(set.id), H5Tclose};
    const Handle native{H5Tget_native_type(type.id, H5T_DIR_ASCEND), H5Tclose};
    const std::size_t n = extent(name), elem = H5Tget_size(native.id);
    buf.resize(n * elem);
    if (n > 0 && H5Dread(set.id, native.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw IoError(path_ + ": cannot read dataset " + name + ": the file is truncated or damaged");
    h = fnv(fnv(h, name.data(), name.size()), buf.data(), buf.size());
  }
  if (std::int64_t(h) != attribute_int(hash_attr))
    throw IoError(path_ + ": content hash mismatch: the data were damaged after they were written");
  // files of spoutflow before the attributes' hash have none: their datasets alone are checked
  if (has_attribute(attributes_hash_attr) &&
      std::int64_t(attributes_hash(root_attributes())) != attribute_int(attributes_hash_attr))
    throw IoError(path_ + ": attribute hash mismatch: its metadata were damaged or changed (an attribute added or "
                          "altered) after it was written");
}

std::map<std::string, std::string> H5In::root_attributes() const {
  std::vector<std::string> names;
  const auto collect = [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->push_back(name);
    return 0;
  };
  if (H5Aiterate2(file_, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names) < 0)
    throw IoError(path_ + ": cannot list its attributes: the file is damaged");
  std::map<std::string, std::string> out;
  for (const std::string& name : names) {
    if (name == hash_attr || name == attributes_hash_attr) continue;
    const Handle attr{H5Aopen(file_, name.c_str(), H5P_DEFAULT), H5Aclose};
    const Handle type{H5Aget_type(attr.id), H5Tclose};
    const Handle native{H5Tget_native_type(type.id, H5T_DIR_ASCEND), H5Tclose};
    const Handle space{H5Aget_space(attr.id), H5Sclose};
    const hssize_t n = H5Sget_simple_extent_npoints(space.id);
    const std::size_t elem = native.id < 0 ? 0 : H5Tget_size(native.id);
    if (attr.id < 0 || n < 0 || elem == 0) throw IoError(path_ + ": cannot read attribute " + name + ": the file is damaged");
    std::string bytes(std::size_t(n) * elem, '\0');
    if (H5Aread(attr.id, native.id, bytes.data()) < 0)
      throw IoError(path_ + ": cannot read attribute " + name + ": the file is damaged");
    out[name] = std::move(bytes);
  }
  return out;
}

#define SPOUTFLOW_H5_TYPES(X) X(double) X(float) X(std::int64_t) X(std::int32_t) X(std::uint32_t) X(std::uint8_t) X(std::int8_t)
#define SPOUTFLOW_H5_INSTANTIATE(T)                                                  \
  template void H5Out::write<T>(const std::string&, const T*, std::size_t);          \
  template void H5Out::write<T>(const std::string&, const T*, std::size_t, std::size_t); \
  template std::vector<T> H5In::read<T>(const std::string&) const;
SPOUTFLOW_H5_TYPES(SPOUTFLOW_H5_INSTANTIATE)
#undef SPOUTFLOW_H5_INSTANTIATE
#undef SPOUTFLOW_H5_TYPES

}  // namespace spoutflow
