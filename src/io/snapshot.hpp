// snapshot.hpp: HDF5 snapshots of the particles (and of the gas field when a lattice gas runs)
// at chosen times, and the XDMF index that lets ParaView open them as one time series.
//
// Files: <out>/snapshots/particles_<step>.h5 with /particles/{x,y,z,vx,vy,vz} (float64, m and
// m/s), /particles/{id} (int64), /particles/{zone,last_wall} (int8; last_wall -1 = none) and root
// attributes time (s) and step; <out>/snapshots/gas_<step>.h5 with /gas/{ux,uy,uz} (float64, m/s,
// cell-centred, x fastest) and /gas/solid (uint8) on a uniform grid (a time-averaged field adds
// /average/{zone_uz,half_width,drift} (float64, m/s), /average/{batches,correlated,valid} (int64),
// one value per zone, /average/series_uz (samples x zones, m/s) and root attributes
// average_{time,samples,sample_interval,tolerance,met,restarts,restarted_time}); <out>/particles.xdmf
// and <out>/gas.xdmf list them. Every file is written atomically.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "field_average.hpp"
#include "particle_store.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

struct ParticleFrame {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<double> x, y, z, vx, vy, vz;
  std::vector<std::int64_t> id;
  std::vector<std::int8_t> zone, last_wall;
  std::size_t size() const { return x.size(); }
};

// A cell-centred gas velocity field on a uniform grid, x fastest: index = i + nx (j + ny k).
struct GasFrame {
  std::int64_t step = 0;
  double time = 0.0;
  int nx = 0, ny = 0, nz = 0;
  std::array<double, 3> origin{};   // m, lower corner of cell (0, 0, 0)
  double dx = 0.0;                  // m
  std::vector<double> ux, uy, uz;   // m/s
  std::vector<std::uint8_t> solid;  // 1 in walls
  GasAverage average;               // a time-averaged field's window and uncertainty (/average)
};

void write_particle_frame(const std::string& path, const ParticleFrame& f);
ParticleFrame read_particle_frame(const std::string& path);
void write_gas_frame(const std::string& path, const GasFrame& f);
GasFrame read_gas_frame(const std::string& path);

// XDMF 3 text for the particle and gas series (files relative to the output folder, where the XDMF files are).
struct SnapshotRef {
  std::int64_t step;
  double time;
  std::size_t count;
  std::string file;
};
std::string particles_xdmf(const std::vector<SnapshotRef>& frames);
std::string gas_xdmf(const std::vector<SnapshotRef>& frames, const GasFrame& grid);

// A snapshot's file, relative to the output folder: "snapshots/particles_000100.h5" for kind
// "particles" (or "gas") at step 100.
std::string snapshot_file(const char* kind, std::int64_t step);
// The step of a file named as snapshot_file() names them (a particle or gas snapshot); nullopt
// for any other name.
std::optional<std::int64_t> snapshot_step(const std::string& name);

// Keeps the list of snapshots of a run and rewrites the XDMF files after each one.
class SnapshotSeries {
 public:
  // A run restarted at step `resume_step` keeps the earlier snapshots up to that step (particle
  // and gas frames) in its indexes and rewrites them now, so that they list only the kept frames
  // even when this run adds none; a fresh run (0) starts new indexes.
  explicit SnapshotSeries(std::string out_dir, std::int64_t resume_step = 0);
  // Whether `out_dir` holds snapshots a restart there would continue.
  static bool found_in(const std::string& out_dir);
  // Writes the frame and updates <out>/particles.xdmf (gas.xdmf); returns the file written.
  std::string add(const ParticleFrame& f);
  std::string add(const GasFrame& f);
  std::size_t particle_frames() const { return particles_.size(); }
  // The files this series wrote, frames and indexes, relative to the output folder.
  const std::set<std::string>& written() const { return written_; }

 private:
  void resume(std::int64_t step);
  void write_particle_index();
  void write_gas_index();

  std::string dir_;
  std::vector<SnapshotRef> particles_, gas_;
  GasFrame gas_shape_;   // grid of the gas frames (the data are not kept)
  std::set<std::string> written_;
};

// Keeps the particles with id < n (a fixed subset across the frames of a run).
void keep_lowest_ids(ParticleFrame& f, std::size_t n);

// Copies the particles from wherever they live, in id order (ids are 0..n-1, so particle i goes
// to row id(i): a frame's rows are the same particles in every frame, however a sort
// (particle_sort.hpp) reordered the arrays), and adds the zone of each. A rank's store holds the ids
// first_id .. first_id + n - 1.
template <class Real, class Mem>
ParticleFrame particle_frame(const ParticleStore<Real, Mem>& p, const SpoutBed<double>& bed, std::int64_t step,
                             double time, std::uint64_t first_id = 0) {
  ParticleFrame f;
  f.step = step;
  f.time = time;
  const std::size_t n = p.size();
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.id);
  auto copy = [n, first_id, &id](const auto& view, auto& out) {
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      out[id(i) - first_id] = static_cast<typename std::decay_t<decltype(out)>::value_type>(h(i));
  };
  copy(p.x, f.x);
  copy(p.y, f.y);
  copy(p.z, f.z);
  copy(p.vx, f.vx);
  copy(p.vy, f.vy);
  copy(p.vz, f.vz);
  copy(p.id, f.id);
  std::vector<std::uint8_t> wall;
  copy(p.last_wall, wall);
  f.zone.resize(n);
  f.last_wall.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.zone[i] = std::int8_t(bed.zone(Vec3<double>{f.x[i], f.y[i], f.z[i]}));
    f.last_wall[i] = wall[i] == 255 ? std::int8_t(-1) : std::int8_t(wall[i]);
  }
  return f;
}

}  // namespace spoutflow
