// summary.cpp: JSON and table output of a run, and atomic file writes.
#include "summary.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "spout_bed.hpp"

namespace spoutflow {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

std::string summary_json(const RunResult& r) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"spoutflow_version\": " << quoted(r.version) << ",\n";
  o << "  \"scene\": " << quoted(r.scene) << ",\n";
  o << "  \"backend\": " << quoted(r.backend) << ",\n  \"threads\": " << r.threads << ",\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"precision\": " << quoted(r.precision) << ",\n  \"integrator\": " << quoted(r.integrator)
    << ",\n  \"drag\": " << quoted(r.drag) << ",\n  \"gas\": " << quoted(r.gas) << ",\n";
  o << "  \"particles\": " << r.particles << ",\n  \"steps\": " << r.steps << ",\n";
  o << "  \"dt_s\": " << num(r.dt) << ",\n  \"simulated_time_s\": " << num(r.simulated_time) << ",\n";
  o << "  \"warmup_s\": " << num(r.warmup) << ",\n  \"statistics_samples\": " << r.samples << ",\n";
  o << "  \"wall_clock_s\": " << num(r.wall_seconds) << ",\n";
  o << "  \"particle_steps_per_s\": " << num(r.particle_steps_per_second) << ",\n";
  o << "  \"bytes_per_particle\": " << r.bytes_per_particle << ",\n";
  o << "  \"fates\": {\"active\": " << r.active << ", \"error\": " << r.errors << "},\n";
  o << "  \"wall_violations\": " << r.wall_violations << ",\n";
  o << "  \"truncated_particle_steps\": " << r.truncated_steps << ",\n";
  o << "  \"resting_contacts\": " << r.resting_contacts << ",\n";
  o << "  \"zones\": {\n";
  for (int z = 0; z < num_zones; ++z) {
    const ZoneResult& zr = r.zones[z];
    o << "    " << quoted(zone_name(z)) << ": {\"particle_samples\": " << zr.samples
      << ", \"fraction\": " << num(zr.fraction) << ", \"mean_vz_m_per_s\": " << num(zr.mean_vz)
      << ", \"std_vz_m_per_s\": " << num(zr.std_vz) << "}" << (z + 1 < num_zones ? "," : "") << "\n";
  }
  o << "  },\n  \"walls\": {\n";
  for (int w = 0; w < num_walls; ++w) {
    const WallResult& wr = r.walls[w];
    o << "    " << quoted(wall_name(w)) << ": {\"model\": \"fixed\", \"e_n\": " << num(wr.e_n) << ", \"e_t\": " << num(wr.e_t)
      << ", \"impacts\": " << wr.impacts << ", \"impacts_per_particle_per_s\": " << num(wr.impact_rate)
      << ", \"mean_impact_normal_speed_m_per_s\": " << num(wr.mean_impact_speed) << "}"
      << (w + 1 < num_walls ? "," : "") << "\n";
  }
  o << "  }\n}\n";
  return o.str();
}

void print_summary(const RunResult& r, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "spoutflow %s  %s  %lld particles  %lld steps of %.3g s  (%.4g s simulated, %s, %s)\n",
                r.version.c_str(), r.scene.c_str(), (long long)r.particles, (long long)r.steps, r.dt, r.simulated_time,
                r.precision.c_str(), r.integrator.c_str());
  os << line;
  std::snprintf(line, sizeof line, "backend %s x %d   %.3g particle-steps/s   %.2f s wall   %llu B/particle\n\n",
                r.backend.c_str(), r.threads, r.particle_steps_per_second, r.wall_seconds,
                (unsigned long long)r.bytes_per_particle);
  os << line;
  std::snprintf(line, sizeof line, "vertical particle velocity (after %.3g s warm-up, %lld samples)\n", r.warmup,
                (long long)r.samples);
  os << line;
  std::snprintf(line, sizeof line, "  %-12s %10s %14s %12s\n", "zone", "share", "mean v_z m/s", "std m/s");
  os << line;
  for (int z = 0; z < num_zones; ++z) {
    const ZoneResult& zr = r.zones[z];
    std::snprintf(line, sizeof line, "  %-12s %9.1f%% %+14.4f %12.4f\n", zone_name(z), 100.0 * zr.fraction, zr.mean_vz,
                  zr.std_vz);
    os << line;
  }
  os << "\nwall impacts\n";
  std::snprintf(line, sizeof line, "  %-12s %5s %5s %12s %16s %14s\n", "wall", "e_n", "e_t", "impacts", "per particle/s",
                "mean |v_n| m/s");
  os << line;
  for (int w = 0; w < num_walls; ++w) {
    const WallResult& wr = r.walls[w];
    std::snprintf(line, sizeof line, "  %-12s %5.2f %5.2f %12lld %16.4g %14.4f\n", wall_name(w), wr.e_n, wr.e_t,
                  (long long)wr.impacts, wr.impact_rate, wr.mean_impact_speed);
    os << line;
  }
  std::snprintf(line, sizeof line, "\nfates: %lld active, %lld error   particles inside walls: %lld   truncated particle-steps: %lld\n",
                (long long)r.active, (long long)r.errors, (long long)r.wall_violations, (long long)r.truncated_steps);
  os << line;
}

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create the output folder: " + ec.message());
  const std::string probe = dir + "/.spoutflow-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw IoError(dir + ": the output folder is not writable: " + std::strerror(errno));
  }
  std::remove(probe.c_str());
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(tmp + ": cannot open for writing: " + std::strerror(errno));
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw IoError(tmp + ": write failed: " + std::strerror(errno));
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot replace: " + why);
  }
}

}  // namespace spoutflow
