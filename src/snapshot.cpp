// snapshot.cpp: particle and gas frames to and from HDF5, and their XDMF 3 index.
#include "snapshot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "hdf5_file.hpp"
#include "summary.hpp"

namespace spoutflow {

namespace {

std::string step_name(const char* kind, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "snapshots/%s_%06lld.h5", kind, (long long)step);
  return buf;
}

template <class T>
void expect_size(const H5In& in, const std::string& name, const std::vector<T>& v, std::size_t n) {
  if (v.size() != n)
    throw IoError(in.path() + ": dataset " + name + " has " + std::to_string(v.size()) + " values, expected " +
                  std::to_string(n));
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

std::string xdmf_document(const std::string& name, const std::string& grids) {
  return "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"" + name +
         "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + grids + "  </Grid>\n </Domain>\n</Xdmf>\n";
}

}  // namespace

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
  f.y = in.read<double>("particles/y");
  f.z = in.read<double>("particles/z");
  f.vx = in.read<double>("particles/vx");
  f.vy = in.read<double>("particles/vy");
  f.vz = in.read<double>("particles/vz");
  f.id = in.read<std::int64_t>("particles/id");
  f.zone = in.read<std::int8_t>("particles/zone");
  f.last_wall = in.read<std::int8_t>("particles/last_wall");
  expect_size(in, "particles/y", f.y, n);
  expect_size(in, "particles/z", f.z, n);
  expect_size(in, "particles/vx", f.vx, n);
  expect_size(in, "particles/vy", f.vy, n);
  expect_size(in, "particles/vz", f.vz, n);
  expect_size(in, "particles/id", f.id, n);
  expect_size(in, "particles/zone", f.zone, n);
  expect_size(in, "particles/last_wall", f.last_wall, n);
  return f;
}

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
  out.commit();
}

GasFrame read_gas_frame(const std::string& path) {
  const H5In in(path);
  in.verify();
  GasFrame f;
  f.time = in.attribute_double("time");
  f.step = in.attribute_int("step");
  f.nx = int(in.attribute_int("nx"));
  f.ny = int(in.attribute_int("ny"));
  f.nz = int(in.attribute_int("nz"));
  f.dx = in.attribute_double("dx");
  f.origin = {in.attribute_double("origin_x"), in.attribute_double("origin_y"), in.attribute_double("origin_z")};
  const std::size_t cells = std::size_t(f.nx) * std::size_t(f.ny) * std::size_t(f.nz);
  f.ux = in.read<double>("gas/ux");
  f.uy = in.read<double>("gas/uy");
  f.uz = in.read<double>("gas/uz");
  f.solid = in.read<std::uint8_t>("gas/solid");
  expect_size(in, "gas/ux", f.ux, cells);
  expect_size(in, "gas/uy", f.uy, cells);
  expect_size(in, "gas/uz", f.uz, cells);
  expect_size(in, "gas/solid", f.solid, cells);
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
  if (resume_step <= 0) return;
  for (const auto& e : std::filesystem::directory_iterator(dir_ + "/snapshots")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("particles_", 0) != 0 || e.path().extension() != ".h5") continue;
    const H5In in(e.path().string());
    const std::int64_t step = in.attribute_int("step");
    if (step <= resume_step)
      particles_.push_back({step, in.attribute_double("time"), in.extent("particles/x"), "snapshots/" + name});
  }
  std::sort(particles_.begin(), particles_.end(), [](const SnapshotRef& a, const SnapshotRef& b) { return a.step < b.step; });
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
  const std::string rel = step_name("particles", f.step);
  write_particle_frame(dir_ + "/" + rel, f);
  particles_.erase(std::remove_if(particles_.begin(), particles_.end(),
                                  [&](const SnapshotRef& r) { return r.step == f.step; }),
                   particles_.end());
  particles_.push_back({f.step, f.time, f.size(), rel});
  write_file_atomic(dir_ + "/particles.xdmf", particles_xdmf(particles_));
  return dir_ + "/" + rel;
}

std::string SnapshotSeries::add(const GasFrame& f) {
  const std::string rel = step_name("gas", f.step);
  write_gas_frame(dir_ + "/" + rel, f);
  gas_.erase(std::remove_if(gas_.begin(), gas_.end(), [&](const SnapshotRef& r) { return r.step == f.step; }),
             gas_.end());
  gas_.push_back({f.step, f.time, f.ux.size(), rel});
  gas_shape_.nx = f.nx;
  gas_shape_.ny = f.ny;
  gas_shape_.nz = f.nz;
  gas_shape_.dx = f.dx;
  gas_shape_.origin = f.origin;
  write_file_atomic(dir_ + "/gas.xdmf", gas_xdmf(gas_, gas_shape_));
  return dir_ + "/" + rel;
}

}  // namespace spoutflow
