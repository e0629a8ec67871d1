// simulation.hpp: runs a scene (injection, time loop, statistics sampling, progress) and
// returns its results in SI units; the physics combination is chosen once, here, from the scene.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scene.hpp"

namespace spoutflow {

struct ZoneResult {
  std::int64_t samples = 0;     // particle-samples taken in the zone
  double fraction = 0.0;        // mean fraction of the particles in the zone
  double mean_vz = 0.0;         // m/s
  double median_vz = 0.0;       // m/s, from 0.01 m/s bins
  double std_vz = 0.0;          // m/s
  std::int64_t impacts = 0;     // wall impacts that happened in the zone
  double mean_e_n = 0.0, mean_e_t = 0.0;   // coefficients applied at those impacts
};

struct WallResult {
  std::string model;
  std::int64_t impacts = 0;
  double mean_impact_speed = 0.0;   // mean |v_n| before impact, m/s
  double mean_angle_deg = 0.0;      // mean impact angle from the wall plane
  double mean_e_n = 0.0, mean_e_t = 0.0;   // coefficients applied (model output)
  double impact_rate = 0.0;         // impacts per particle per second
  std::vector<std::int64_t> angle_hist, speed_hist;   // bins: impact_statistics.hpp
};

struct RunResult {
  std::string scene, version, backend;
  int threads = 1;
  std::uint64_t seed = 0;
  std::string precision, integrator, drag, gas, walls;   // walls: "fixed" fast path or "models"
  bool rotation = false;
  std::int64_t particles = 0, steps = 0;
  double dt = 0.0, simulated_time = 0.0, wall_seconds = 0.0, particle_steps_per_second = 0.0;
  std::uint64_t bytes_per_particle = 0;
  std::int64_t samples = 0;             // statistics samples taken (after warm-up)
  double warmup = 0.0;
  std::array<ZoneResult, 4> zones{};    // indexed by Zone
  std::array<WallResult, 6> walls_by_id{};   // indexed by WallId
  std::int64_t active = 0, errors = 0, truncated_steps = 0, resting_contacts = 0, impacts = 0;
  std::int64_t wall_violations = 0;     // particles with phi < r at the end (must be 0)
  std::int64_t restart_step = 0;        // step the run continued from (0: started fresh)
  std::int64_t snapshots = 0;           // particle snapshots written by this run
  std::string checkpoint;               // checkpoint written at the end ("" if none)
};

struct RunOptions {
  bool quiet = false;
  double progress_every = 2.0;   // s of wall-clock time between progress reports
  bool write_outputs = false;    // snapshots and checkpoints into the scene's output folder
  std::string restart_from;      // checkpoint to continue from ("" : start fresh)
};

// Throws SceneError for a scene that cannot run (memory, injection region, a checkpoint at or
// past the end), IoError for a checkpoint that is refused or an output that cannot be written.
RunResult run_scene(const Scene& scene, const RunOptions& opts);

}  // namespace spoutflow
