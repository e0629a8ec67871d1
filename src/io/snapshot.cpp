// snapshot.cpp: particle and gas frames to and from HDF5, and their XDMF 3 index.
#include "snapshot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <type_traits>

#include "hdf5_file.hpp"
#include "summary.hpp"

namespace spoutflow {

namespace {

// A dataset of n values (IoError naming the file and dataset otherwise).
template <class T>
std::vector<T> read_sized(const H5In& in, const std::string& name, std::size_t n) {
  std::vector<T> v = in.read<T>(name);
  if (v.size() != n)
    throw IoError(in.path() + ": dataset " + name + " has " + std::to_string(v.size()) + " values, expected " +
                  std::to_string(n));
  return v;
}

std::string time_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", t);
  return buf;
}

// One HDF5-backed data item of an XDMF grid.
std::string item(const std::string& file, const std::string& set, const std::string& dims, const char* type,
                 int precision) {
  std::ostringstream o;
  o << "<DataItem Format=\"HDF\" Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << precision
    << "\">" << file << ":" << set << "</DataItem>";
  return o.str();
}

// Adds a frame to an index, replacing one of the same step (a rerun of that step).
void upsert(std::vector<SnapshotRef>& list, const SnapshotRef& ref) {
  list.erase(std::remove_if(list.begin(), list.end(), [&](const SnapshotRef& r) { return r.step == ref.step; }),
             list.end());
  list.push_back(ref);
}

std::string xdmf_document(const std::string& name, const std::string& grids) {
  return "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"" + name +
         "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + grids + "  </Grid>\n </Domain>\n</Xdmf>\n";
}

// The grid of a gas frame from its attributes, without its data (the resume of a series reads
// only this; a frame of a fine lattice is hundreds of MB).
GasFrame gas_grid(const H5In& in) {
  GasFrame f;
  f.time = in.attribute_double("time");
  f.step = in.attribute_int("step");
  f.nx = int(in.attribute_int("nx"));
  f.ny = int(in.attribute_int("ny"));
  f.nz = int(in.attribute_int("nz"));
  f.dx = in.attribute_double("dx");
  f.origin = {in.attribute_double("origin_x"), in.attribute_double("origin_y"), in.attribute_double("origin_z")};
  return f;
}

std::size_t cells_of(const GasFrame& f) { return std::size_t(f.nx) * std::size_t(f.ny) * std::size_t(f.nz); }

}  // namespace

std::string snapshot_file(const char* kind, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "snapshots/%s_%06lld.h5", kind, (long long)step);
  return buf;
}

std::optional<std::int64_t> snapshot_step(const std::string& name) {
  for (const std::string kind : {"particles", "gas"}) {
    const std::string head = "snapshots/" + kind + "_", tail = ".h5";
    if (name.size() <= head.size() + tail.size() || name.rfind(head, 0) != 0 ||
        name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
    // 18 digits cannot overflow an int64; snapshot_file writes at least 6.
    if (digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return std::nullopt;
    return std::int64_t(std::stoll(digits));
  }
  return std::nullopt;
}

void write_particle_frame(const std::string& path, const ParticleFrame& f) {
  H5Out out(path);
  out.attribute("time", f.time);
  out.attribute("step", f.step);
  out.attribute("content", std::string("spoutflow particle snapshot"));
  out.write("particles/x", f.x);
  out.write("particles/y", f.y);
  out.write("particles/z", f.z);
  out.write("particles/vx", f.vx);
  out.write("particles/vy", f.vy);
  out.write("particles/vz", f.vz);
  out.write("particles/id", f.id);
  out.write("particles/zone", f.zone);
  out.write("particles/last_wall", f.last_wall);
  out.commit();
}

ParticleFrame read_particle_frame(const std::string& path) {
  const H5In in(path);
  in.verify();
  ParticleFrame f;
  f.time = in.attribute_double("time");
  f.step = in.attribute_int("step");
  f.x = in.read<double>("particles/x");
  const std::size_t n = f.x.size();
  f.y = read_sized<double>(in, "particles/y", n);
  f.z = read_sized<double>(in, "particles/z", n);
  f.vx = read_sized<double>(in, "particles/vx", n);
  f.vy = read_sized<double>(in, "particles/vy", n);
  f.vz = read_sized<double>(in, "particles/vz", n);
  f.id = read_sized<std::int64_t>(in, "particles/id", n);
  f.zone = read_sized<std::int8_t>(in, "particles/zone", n);
  f.last_wall = read_sized<std::int8_t>(in, "particles/last_wall", n);
  return f;
}

namespace {

// One value per zone, stored as float64 or int64 (the files hold no int32).
template <class T>
using ZoneStored = std::conditional_t<std::is_floating_point_v<T>, double, std::int64_t>;
template <class T>
void write_zone_array(H5Out& out, const std::string& name, const std::array<T, gas_average_zones>& v) {
  out.write("average/" + name, std::vector<ZoneStored<T>>(v.begin(), v.end()));
}
template <class T>
void read_zone_array(const H5In& in, const std::string& name, std::array<T, gas_average_zones>& v) {
  const auto r = read_sized<ZoneStored<T>>(in, "average/" + name, gas_average_zones);
  for (int z = 0; z < gas_average_zones; ++z) v[z] = T(r[z]);
}

// A time-averaged field's window and per-zone uncertainty (field_average.hpp), with the field.
void write_average(H5Out& out, const GasAverage& a) {
  if (a.series.size() != std::size_t(a.samples) * gas_average_zones)
    throw IoError(out.path() + ": the averaging window holds " + std::to_string(a.series.size()) +
                  " series values for " + std::to_string(a.samples) + " samples of " +
                  std::to_string(gas_average_zones) + " zones");
  out.attribute("average_time", a.time);
  out.attribute("average_samples", a.samples);
  out.attribute("average_tolerance", a.tolerance);
  out.attribute("average_met", std::int64_t(a.met ? 1 : 0));
  out.attribute("average_restarts", std::int64_t(a.restarts));
  out.attribute("average_restarted_time", a.restarted_time);
  out.attribute("average_sample_interval", a.sample_interval);
  GasAverage::zone_arrays(a, [&out](const char* name, const auto& v) { write_zone_array(out, name, v); });
  out.write("average/series_uz", a.series.data(), std::size_t(a.samples), std::size_t(gas_average_zones));
}

GasAverage read_average(const H5In& in) {
  GasAverage a;
  a.present = true;
  a.time = in.attribute_double("average_time");
  a.samples = in.attribute_int("average_samples");
  a.tolerance = in.attribute_double("average_tolerance");
  a.met = in.attribute_int("average_met") != 0;
  a.restarts = int(in.attribute_int("average_restarts"));
  a.restarted_time = in.attribute_double("average_restarted_time");
  a.sample_interval = in.attribute_double("average_sample_interval");
  GasAverage::zone_arrays(a, [&in](const char* name, auto& v) { read_zone_array(in, name, v); });
  a.series = read_sized<double>(in, "average/series_uz", std::size_t(a.samples) * gas_average_zones);
  return a;
}

}  // namespace

void write_gas_frame(const std::string& path, const GasFrame& f) {
  const std::size_t cells = std::size_t(f.nx) * std::size_t(f.ny) * std::size_t(f.nz);
  if (f.ux.size() != cells || f.uy.size() != cells || f.uz.size() != cells || f.solid.size() != cells)
    throw IoError(path + ": gas frame arrays do not match its " + std::to_string(cells) + " cells");
  H5Out out(path);
  out.attribute("time", f.time);
  out.attribute("step", f.step);
  out.attribute("content", std::string("spoutflow gas field"));
  out.attribute("nx", std::int64_t(f.nx));
  out.attribute("ny", std::int64_t(f.ny));
  out.attribute("nz", std::int64_t(f.nz));
  out.attribute("dx", f.dx);
  out.attribute("origin_x", f.origin[0]);
  out.attribute("origin_y", f.origin[1]);
  out.attribute("origin_z", f.origin[2]);
  out.write("gas/ux", f.ux);
  out.write("gas/uy", f.uy);
  out.write("gas/uz", f.uz);
  out.write("gas/solid", f.solid);
  if (f.average.present) write_average(out, f.average);
  out.commit();
}

GasFrame read_gas_frame(const std::string& path) {
  const H5In in(path);
  in.verify();
  GasFrame f = gas_grid(in);
  const std::size_t cells = cells_of(f);
  f.ux = read_sized<double>(in, "gas/ux", cells);
  f.uy = read_sized<double>(in, "gas/uy", cells);
  f.uz = read_sized<double>(in, "gas/uz", cells);
  f.solid = read_sized<std::uint8_t>(in, "gas/solid", cells);
  if (in.has("average/zone_uz")) f.average = read_average(in);
  return f;
}

std::string particles_xdmf(const std::vector<SnapshotRef>& frames) {
  std::ostringstream g;
  for (const SnapshotRef& f : frames) {
    const std::string n = std::to_string(f.count);
    g << "   <Grid Name=\"particles_" << f.step << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_text(f.time) << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
      << "    <Geometry GeometryType=\"X_Y_Z\">\n"
      << "     " << item(f.file, "/particles/x", n, "Float", 8) << "\n"
      << "     " << item(f.file, "/particles/y", n, "Float", 8) << "\n"
      << "     " << item(f.file, "/particles/z", n, "Float", 8) << "\n"
      << "    </Geometry>\n"
      << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "     <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, $2)\" Dimensions=\"" << n << " 3\">\n"
      << "      " << item(f.file, "/particles/vx", n, "Float", 8) << "\n"
      << "      " << item(f.file, "/particles/vy", n, "Float", 8) << "\n"
      << "      " << item(f.file, "/particles/vz", n, "Float", 8) << "\n"
      << "     </DataItem>\n"
      << "    </Attribute>\n";
    const char* scalars[][3] = {{"id", "Int", "8"}, {"zone", "Char", "1"}, {"last_wall", "Char", "1"}};
    for (const auto& s : scalars)
      g << "    <Attribute Name=\"" << s[0] << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "     " << item(f.file, std::string("/particles/") + s[0], n, s[1], std::stoi(s[2])) << "\n"
        << "    </Attribute>\n";
    g << "   </Grid>\n";
  }
  return xdmf_document("particles", g.str());
}

std::string gas_xdmf(const std::vector<SnapshotRef>& frames, const GasFrame& grid) {
  // XDMF lists dimensions slowest first (z y x); a CoRectMesh counts nodes, one more than cells.
  const std::string nodes =
      std::to_string(grid.nz + 1) + " " + std::to_string(grid.ny + 1) + " " + std::to_string(grid.nx + 1);
  const std::string cells = std::to_string(grid.nz) + " " + std::to_string(grid.ny) + " " + std::to_string(grid.nx);
  std::ostringstream g;
  for (const SnapshotRef& f : frames) {
    g << "   <Grid Name=\"gas_" << f.step << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_text(f.time) << "\"/>\n"
      << "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << nodes << "\"/>\n"
      << "    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "     <DataItem Format=\"XML\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\">" << grid.origin[2] << " "
      << grid.origin[1] << " " << grid.origin[0] << "</DataItem>\n"
      << "     <DataItem Format=\"XML\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\">" << grid.dx << " "
      << grid.dx << " " << grid.dx << "</DataItem>\n"
      << "    </Geometry>\n"
      << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Cell\">\n"
      << "     <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, $2)\" Dimensions=\"" << cells << " 3\">\n"
      << "      " << item(f.file, "/gas/ux", cells, "Float", 8) << "\n"
      << "      " << item(f.file, "/gas/uy", cells, "Float", 8) << "\n"
      << "      " << item(f.file, "/gas/uz", cells, "Float", 8) << "\n"
      << "     </DataItem>\n"
      << "    </Attribute>\n"
      << "    <Attribute Name=\"solid\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "     " << item(f.file, "/gas/solid", cells, "UChar", 1) << "\n"
      << "    </Attribute>\n"
      << "   </Grid>\n";
  }
  return xdmf_document("gas", g.str());
}

SnapshotSeries::SnapshotSeries(std::string out_dir, std::int64_t resume_step) : dir_(std::move(out_dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_ + "/snapshots", ec);
  if (ec) throw IoError(dir_ + "/snapshots: cannot create the snapshot folder: " + ec.message());
  if (resume_step > 0) resume(resume_step);
}

bool SnapshotSeries::found_in(const std::string& out_dir) {
  std::error_code ec;
  return std::filesystem::is_directory(out_dir + "/snapshots", ec);
}

void SnapshotSeries::resume(std::int64_t step) {
  for (const auto& e : std::filesystem::directory_iterator(dir_ + "/snapshots")) {
    const std::string rel = "snapshots/" + e.path().filename().string();
    const std::optional<std::int64_t> named = snapshot_step(rel);
    if (!named || *named > step) continue;   // later frames belong to the part this run redoes
    // a kept frame is indexed from its attributes: a damaged one is refused, not indexed wrong
    const H5In in(e.path().string());
    in.verify();
    if (rel.rfind("snapshots/particles_", 0) == 0) {
      particles_.push_back({in.attribute_int("step"), in.attribute_double("time"), in.extent("particles/x"), rel});
    } else {
      gas_shape_ = gas_grid(in);
      gas_.push_back({gas_shape_.step, gas_shape_.time, cells_of(gas_shape_), rel});
    }
  }
  const auto by_step = [](const SnapshotRef& a, const SnapshotRef& b) { return a.step < b.step; };
  std::sort(particles_.begin(), particles_.end(), by_step);
  std::sort(gas_.begin(), gas_.end(), by_step);
  // An index the earlier part wrote may list frames past the step, which are not kept.
  if (!particles_.empty() || std::filesystem::exists(dir_ + "/particles.xdmf")) write_particle_index();
  if (!gas_.empty() || std::filesystem::exists(dir_ + "/gas.xdmf")) write_gas_index();
}

void SnapshotSeries::write_particle_index() {
  write_file_atomic(dir_ + "/particles.xdmf", particles_xdmf(particles_));
  written_.insert("particles.xdmf");
}

void SnapshotSeries::write_gas_index() {
  write_file_atomic(dir_ + "/gas.xdmf", gas_xdmf(gas_, gas_shape_));
  written_.insert("gas.xdmf");
}

void keep_lowest_ids(ParticleFrame& f, std::size_t n) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.id[i] >= std::int64_t(n)) continue;
    f.x[k] = f.x[i];
    f.y[k] = f.y[i];
    f.z[k] = f.z[i];
    f.vx[k] = f.vx[i];
    f.vy[k] = f.vy[i];
    f.vz[k] = f.vz[i];
    f.id[k] = f.id[i];
    f.zone[k] = f.zone[i];
    f.last_wall[k] = f.last_wall[i];
    ++k;
  }
  for (auto* v : {&f.x, &f.y, &f.z, &f.vx, &f.vy, &f.vz}) v->resize(k);
  f.id.resize(k);
  f.zone.resize(k);
  f.last_wall.resize(k);
}

std::string SnapshotSeries::add(const ParticleFrame& f) {
  const std::string rel = snapshot_file("particles", f.step);
  write_particle_frame(dir_ + "/" + rel, f);
  written_.insert(rel);
  upsert(particles_, {f.step, f.time, f.size(), rel});
  write_particle_index();
  return dir_ + "/" + rel;
}

std::string SnapshotSeries::add(const GasFrame& f) {
  const std::string rel = snapshot_file("gas", f.step);
  write_gas_frame(dir_ + "/" + rel, f);
  written_.insert(rel);
  upsert(gas_, {f.step, f.time, f.ux.size(), rel});
  gas_shape_.nx = f.nx;
  gas_shape_.ny = f.ny;
  gas_shape_.nz = f.nz;
  gas_shape_.dx = f.dx;
  gas_shape_.origin = f.origin;
  write_gas_index();
  return dir_ + "/" + rel;
}

}  // namespace spoutflow
