// simulation.hpp: runs a scene (injection, time loop, statistics sampling, progress) and
// returns its results in SI units; the physics combination is chosen once, here, from the scene.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "field_average.hpp"
#include "scene.hpp"

namespace spoutflow {

// The impacts of one row of the impact tables (kernels/impact_statistics.hpp): a wall's, or a
// zone's (the impacts that happened in it, on whichever wall); after the warm-up only.
struct ImpactSummary {
  std::int64_t impacts = 0;
  double mean_impact_speed = 0.0;   // mean |v_n| before impact, m/s
  double mean_angle_deg = 0.0;      // mean impact angle from the wall plane
  double mean_e_n = 0.0, mean_e_t = 0.0;   // coefficients applied (model output)
  std::vector<std::int64_t> angle_hist, speed_hist;   // bins: impact_statistics.hpp
};

struct ZoneResult : ImpactSummary {
  std::int64_t samples = 0;     // particle-samples taken in the zone
  double fraction = 0.0;        // mean fraction of the particles in the zone
  double mean_vz = 0.0;         // m/s
  double median_vz = 0.0;       // m/s, from 0.01 m/s bins
  int median_vz_open = 0;       // -1 / +1: the median falls in the open bin below -10 / above +10 m/s (median_vz is that edge)
  double std_vz = 0.0;          // m/s
};

struct WallResult : ImpactSummary {
  std::string model;
  double impact_rate = 0.0;         // impacts per particle per measured second (impacts after the warm-up only)
};

// A distribution of times (cycle time, residence time per pass), from whole steps.
struct TimeDistribution {
  std::int64_t count = 0;
  double mean = 0.0, median = 0.0;    // s; mean exact (step sums), median from the histogram
  bool median_open = false;           // the median falls in the open last bin: median is its lower edge, a bound
  double bin_width = 0.0;             // s
  std::vector<std::int64_t> hist;     // bins of bin_width from 0; the last one open-ended
};

// The cycle time from every cycle seen, completed or still open at the end (statistics_results.hpp):
// Little's law and a life-table (Kaplan-Meier) estimate on the cycle histogram's bins.
struct CycleSurvival {
  double little_mean = 0.0;           // s: tracked particles / entries per second (every particle is in a cycle)
  double little_mean_entered = 0.0;   // s: the same with only the particles that entered at least once (a lower bound)
  double median = 0.0;                // s, where S(t) = 1/2
  bool median_open = false;           // S stays above 1/2 up to horizon: median is the horizon, a lower bound
  double restricted_mean = 0.0;       // s: integral of S(t) from 0 to horizon (the mean of min(cycle, horizon))
  double horizon = 0.0;               // s: the end of the last bin with cycles at risk
  std::int64_t open_cycles = 0;       // cycles still open at the end (censored)
  std::int64_t truncated = 0;         // cycles open when the measured time began (they enter at their age then)
  std::vector<std::int64_t> censored_hist;   // open cycles' ages at the end, on the cycle histogram's bins
  std::vector<std::int64_t> truncated_hist;  // open cycles' ages when the measured time began, same bins
  std::vector<double> survival;       // S at the bins' lower edges, [bins + 1]: S(0) = 1, last at the open bin's edge
};

// Circulation through the draft tube (definitions in kernels/run_statistics.hpp).
struct CirculationResult {
  bool tracked = false;
  double measured_time = 0.0;              // s after the warm-up
  double particle_mass = 0.0;              // kg
  std::int64_t entries = 0;                // up through the tube's bottom plane (gap/annulus -> tube): entries from below
  std::int64_t bottom_down = 0;            // down through it (tube -> gap/annulus)
  std::int64_t top_up = 0, top_down = 0;   // through the tube's top plane (tube -> fountain, fountain -> tube)
  std::int64_t exits_top = 0, exits_bottom = 0;   // how the completed passes ended
  double entries_per_s = 0.0;              // entries from below per second (gross)
  double circulation_per_s = 0.0;          // net up through the bottom plane: (entries - bottom_down) / measured_time
  double circulation_kg_per_s = 0.0;       // the same times the particle mass
  double top_net_per_s = 0.0;              // net up through the top plane: (top_up - top_down) / measured_time
  TimeDistribution cycle, residence;       // cycle: the completed cycles only (censored: long cycles are missing)
  CycleSurvival survival;                  // the cycle time with the open cycles (unbiased), statistics_results.hpp
  std::int64_t tracked_particles = 0;      // particles the tracking follows (all of the run's)
  std::int64_t never_entered = 0;          // of them, particles that never entered the tube from below since step 1
  std::vector<std::int64_t> passes_per_particle;   // [k]: particles with k entries from below in the measured time
  std::vector<std::int64_t> transitions;   // num_zones x num_zones, from-major: zone changes between steps
};

// v_z profiles and the concentration map (bins in kernels/run_statistics.hpp).
struct ProfileResult {
  bool sampled = false;
  double z0 = 0, z1 = 0, r_vessel = 0, height = 0;   // m
  int height_bins = 0, radius_bins = 0, radius_bands = 0, conc_r_bins = 0, conc_z_bins = 0;
  std::vector<std::int64_t> height_count;     // (2: tube, annulus) x height_bins, particle-samples
  std::vector<double> height_mean_vz;         // m/s, 0 where the count is 0
  std::vector<std::int64_t> radius_count;     // radius_bands x radius_bins
  std::vector<double> radius_mean_vz;         // m/s
  std::vector<std::int64_t> conc_count;       // conc_r_bins x conc_z_bins, particle-samples (r-major)
};

// What the summary reports about the gas (SI; lattice numbers only when a lattice ran).
struct GasReport {
  bool lattice = false;
  std::string coupling;
  std::string collision;             // lattice.collision
  int nx = 0, ny = 0, nz = 0;
  std::int64_t fluid_cells = 0;
  double dx = 0, dt = 0, tau = 0, nu_lb = 0, mach = 0, reynolds = 0;
  double u_lb = 0;                   // largest inlet velocity in lattice units: what lattice.mach_limit bounds
  double mach_limit = 0;             // lattice.mach_limit
  int substeps = 0;
  std::int64_t spinup_steps = 0, average_steps = 0;
  bool converged = false;
  double residual = 0, spinup_seconds = 0, mlups = 0;
  std::string field_from;            // the file a reused field came from
  std::array<double, 4> zone_uz{};   // m/s, gas u_z averaged over the zone's volume
  GasAverage average;                // the frozen field's averaging window and its uncertainty per zone
  // The inlets' flows, m^3/s: specified (velocity x nominal area), delivered by the lattice's
  // inlet links, and the velocity scale that makes them equal (LatticeInletFlows).
  double nozzle_flow_specified = 0, nozzle_flow_delivered = 0, nozzle_scale = 1;
  double distributor_flow_specified = 0, distributor_flow_delivered = 0, distributor_scale = 1;
  // The spin-up on z slabs over several ranks (lattice_gas.hpp): cells per rank (halos aside) and
  // the bytes all ranks sent per lattice step (halos, and the checks' reductions); 0: not split.
  std::int64_t slab_cells_min = 0, slab_cells_max = 0;
  double slab_bytes_per_step = 0;
};

// One row of the run's time series (src/statistics/zone_series.hpp): [t0, t1) of simulated time.
struct SeriesRow {
  double t0 = 0.0, t1 = 0.0;              // s
  std::int64_t samples = 0;               // sample instants in the row
  std::array<std::int64_t, 4> count{};    // particle-samples per zone
  std::array<double, 4> vz_sum{};         // sum of v_z over them, m/s
  std::int64_t entries = 0, down = 0;     // tube entries from below, tube -> gap/annulus in the row
};

// One series' steady-state numbers: its MSER-5 truncation point, and the 95 % batch-means
// interval of its mean over the measured window (src/statistics/steady_state.hpp).
struct SteadySeries {
  std::string name, label, unit;   // "tube_vz", "tube v_z", "m/s"
  bool mser = false;             // one of the series the transient's end is the maximum over
  double transient_end = 0.0;    // s, its MSER-5 truncation point
  bool settled = true;           // the truncation point lies inside the searched first half
  bool valid = false;            // enough rows in the window for an interval
  double mean = 0.0, half_width = 0.0;
  int batches = 0;
  double lag1 = 0.0;             // lag-1 autocorrelation of the batch means
  bool correlated = false;       // still significant: the interval is too narrow
};

// Where the start-up transient ends and how precise the measured window's means are.
struct SteadyStateResult {
  bool analysed = false;          // enough complete rows (20) for MSER-5
  double row_interval = 0.0;      // s per row
  std::size_t complete_rows = 0;
  double transient_end = 0.0;     // s, max over the MSER series
  bool settled = false;           // every MSER series settled within the run
  double window_start = 0.0;      // s, the measured window (run.warmup)
  double window_length = 0.0;     // s, its complete rows
  double precision = 0.05;        // statistics.precision: relative 95 % half-width asked for
  std::vector<SteadySeries> series;
  std::vector<std::string> warnings;
  std::vector<SeriesRow> rows;
};

struct RunResult {
  std::string scene, version, backend;
  int threads = 1;
  // Ranks (MPI): the particles are split by id; the gas is on every rank.
  int ranks = 1;
  std::int64_t rank_particles_min = 0, rank_particles_max = 0;   // the smallest and largest block
  double rank_imbalance = 1.0;        // largest block / mean block
  double rank_bytes_per_step = 0.0;   // bytes the ranks sent each other per step (sums, gathers), all ranks
  double rank_collectives_per_step = 0.0;   // collectives (sums, gathers) per step, each rank
  double rank_messages_per_step = 0.0;      // point-to-point messages (halos) per step, the first rank
  std::uint64_t seed = 0;
  std::string precision, integrator, drag, gas, walls;   // walls: "fixed" fast path or "models"
  std::string lift = "none";                              // the shear lift ([forces] lift)
  std::string magnus = "none";                            // the Magnus lift ([forces] magnus)
  bool rotation = false;
  std::int64_t particles = 0, steps = 0;
  double measured_time = 0.0;           // s of simulated time after the warm-up (impact rates are per this)
  std::int64_t impacts_warmup = 0;      // wall impacts in the warm-up (not in the impact tables)
  double dt = 0.0, simulated_time = 0.0, wall_seconds = 0.0, particle_steps_per_second = 0.0;
  std::uint64_t bytes_per_particle = 0;
  std::int64_t samples = 0;             // statistics samples taken (after warm-up)
  double warmup = 0.0;
  std::array<ZoneResult, 4> zones{};    // indexed by Zone
  std::array<WallResult, 6> walls_by_id{};   // indexed by WallId
  std::int64_t active = 0, errors = 0, truncated_steps = 0, resting_contacts = 0, impacts = 0;
  std::int64_t wall_violations = 0;     // particles with phi < r at the end (must be 0)
  std::vector<std::int64_t> vz_hist;    // num_zones x zstat::vz_bins (zone_statistics.hpp), zone-major
  CirculationResult circulation;
  ProfileResult profiles;
  double stats_seconds = 0.0;           // wall-clock s in the sampling kernels (zones, profiles); tracking runs inside the push
  double sort_seconds = 0.0;            // wall-clock s in particle sorts (run.sort_interval), inside wall_seconds
  double measured_seconds = 0.0;        // wall-clock s of the steps after the warm-up (a benchmark's window)
  double measured_rate = 0.0;           // particle-steps/s over those steps
  std::int64_t restart_step = 0;        // step the run continued from (0: started fresh)
  std::int64_t pass_members = 1;        // members pushed by this run's time loop: > 1 in a one-pass sweep
                                        // (run_scenes_one_pass); its seconds and rates are the pass's
  std::int64_t snapshots = 0;           // particle snapshots written by this run
  std::string checkpoint;               // checkpoint written at the end ("" if none)
  std::vector<std::string> output_files;   // files the run wrote into its output folder, relative to it
  std::int64_t kept_through_step = 0;   // a restart in its checkpoint's folder: restart_step (the earlier
                                        // part's snapshots up to it stay), else 0 (output_folder.hpp)
  GasReport gas_report;                 // the lattice's numbers, and gas u_z per zone
  SteadyStateResult steady;             // the time series and where its transient ends
};

struct RunOptions {
  bool quiet = false;
  double progress_every = 2.0;   // s of wall-clock time between progress reports
  bool write_outputs = false;    // snapshots and checkpoints into the scene's output folder
  std::string restart_from;      // checkpoint to continue from ("" : start fresh)
};

// Every check run_scene makes before it starts (check_runnable; on several ranks with the memory
// of this node's share), by every rank; the free share of the injection region. Throws as
// check_runnable does.
double check_scene_run(const Scene& scene);

// Throws SceneError for a scene that cannot run (memory, injection region, a checkpoint at or
// past the end), IoError for a checkpoint that is refused or an output that cannot be written.
RunResult run_scene(const Scene& scene, const RunOptions& opts);

// Scenes that differ only in their walls ([walls.*] keys) under an analytic or frozen lattice gas,
// run as one time loop (src/run/one_pass.hpp): the gas solved once, one push per step over every
// member's particles, each member's statistics apart. Member k's result is run_scene's of
// members[k], bit for bit, but for the wall-clock numbers (the pass's) and the outputs: no
// snapshots, a checkpoint at the end only, the gas field in the first member's folder. Throws
// SceneError when one_pass_refusal() refuses them, and as run_scene does.
std::vector<RunResult> run_scenes_one_pass(const std::vector<Scene>& members, const RunOptions& opts);
// Why these scenes cannot share a pass ("" : they can).
std::string one_pass_refusal(const std::vector<Scene>& members);
// The push a scene's walls take: "fixed", "models" or "models with spin"; scenes share a pass
// only within one.
std::string one_pass_wall_class(const Scene& s);

}  // namespace spoutflow
