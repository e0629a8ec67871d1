// simulation_run.hpp: the time loop of a run, instantiated once per physics combination the scene
// can pick (precision x drag law x integrator x wall type x SDF x gas); the choice is made here,
// once per run, and nowhere in a kernel. Included by one translation unit per precision.
#pragma once
#include "simulation.hpp"

#include <cmath>
#include <optional>

#include <type_traits>

#include "checkpoint.hpp"
#include "collective_failure.hpp"
#include "communicator.hpp"
#include "frame_gather.hpp"
#include "lattice_gas.hpp"
#include "output_folder.hpp"
#include "particle_fates.hpp"
#include "particle_sort.hpp"
#include "sdf_grid.hpp"
#include "summary.hpp"
#include "two_way_coupling.hpp"
#include "impact_statistics.hpp"
#include "progress.hpp"
#include "rank_checkpoint.hpp"
#include "rank_reduction.hpp"
#include "root_output.hpp"
#include "run_statistics.hpp"
#include "statistics_results.hpp"
#include "scene_setup.hpp"
#include "snapshot.hpp"
#include "wall_clearance.hpp"
#include "zone_series.hpp"
#include "zone_statistics.hpp"

#ifndef SPOUTFLOW_VERSION
#define SPOUTFLOW_VERSION "unknown"
#endif

namespace spoutflow {

namespace run_detail {

using Exec = Kokkos::DefaultExecutionSpace;
using Mem = Exec::memory_space;


// No lattice: the analytic (or quiescent) gas field.
struct NoLattice {};

// The lattice's spin-up numbers and averaging window (the summary's lattice lines and the
// window's samples), which a restarted run does not recompute.
template <class Archive>
void visit_spinup(Archive& ar, GasReport& g) {
  GasAverage& a = g.average;
  std::int64_t flags[3] = {g.converged, a.present, a.met};
  ar.io_array("lattice/spinup/flags", flags, 3);
  g.converged = flags[0] != 0;
  a.present = flags[1] != 0;
  a.met = flags[2] != 0;
  double reals[5] = {g.residual, a.time, a.tolerance, a.sample_interval, a.restarted_time};
  ar.io_array("lattice/spinup/reals", reals, 5);
  g.residual = reals[0];
  a.time = reals[1];
  a.tolerance = reals[2];
  a.sample_interval = reals[3];
  a.restarted_time = reals[4];
  double wall[2] = {g.spinup_seconds, g.mlups};   // wall-clock numbers, like state/wall_seconds
  ar.io_array("lattice/spinup/wall_seconds", wall, 2);
  g.spinup_seconds = wall[0];
  g.mlups = wall[1];
  std::int64_t steps[4] = {g.spinup_steps, g.average_steps, a.samples, a.restarts};
  ar.io_array("lattice/spinup/steps", steps, 4);
  g.spinup_steps = steps[0];
  g.average_steps = steps[1];
  a.samples = steps[2];
  a.restarts = int(steps[3]);
  GasAverage::zone_arrays(a, [&ar](const char* name, auto& v) {
    ar.io_array(std::string("lattice/average/") + name, v.data(), v.size());
  });
  a.series.resize(std::size_t(a.samples) * gas_average_zones);
  if (!a.series.empty()) ar.io_array("lattice/average/series_uz", a.series.data(), a.series.size());
}

// The whole state of a run, for checkpoints: saving and restoring both pass through here. The
// particle RNG is counter-based (seed, id, step), so the step is its whole state.
template <class Archive, class Real, class Mem, class Lattice>
void visit_state(Archive& ar, const ParticleStore<Real, Mem>& p, const RunStatistics<Mem>& st, const ZoneSeries& series,
                 std::int64_t& step, double& wall_seconds, Lattice* lat) {
  ar.io_scalar("step", step);
  ar.io_scalar("wall_seconds", wall_seconds);
  p.for_each_view([&ar](const char* name, const auto& v) { ar.io(std::string("particles/") + name, v); });
  st.for_each_view([&ar](const auto& v) { ar.io("statistics/" + v.label(), v); });
  series.io(ar, step);   // the rows so far: their number follows the step
  if constexpr (!std::is_same_v<Lattice, NoLattice>) {
    if (lat->solver) {   // always built (make_scene_lattice); a field from a file is saved like a solved one
      auto& sol = *lat->solver;
      ar.io("lattice/f", sol.f);
      ar.io("lattice/rho", sol.rho);
      ar.io("lattice/u", sol.u);
      ar.io("lattice/u_avg", sol.u_avg);
      std::int64_t steps = sol.steps();
      ar.io_scalar("lattice/steps", steps);
      sol.set_steps(steps);
      ar.io("lattice/sampler", lat->gas.vel);
      visit_spinup(ar, lat->report);
    }
  }
}

template <class Real>
const SpoutBed<Real>& analytic_of(const SpoutBed<Real>& b) { return b; }
template <class Real>
const SpoutBed<Real>& analytic_of(const BakedBed<Real>& b) { return b.analytic; }

// The analytic gas's u_z averaged over each zone's gas volume, on a grid of the lattice's spacing
// (the lattice gas's: SceneLattice::zone_uz, on its cells).
inline std::array<double, 4> analytic_zone_gas_uz(const Scene& s) {
  const SpoutBed<double> bed(s.geometry);
  const SpoutGas<double> gas(gas_params(s));
  const double R = 0.5 * s.geometry.vessel_diameter, h = s.geometry.vessel_diameter / double(s.lattice.cells_across);
  double sum[num_zones] = {}, n[num_zones] = {};
  for (double z = 0.5 * h; z < s.geometry.vessel_height; z += h)
    for (double y = -R + 0.5 * h; y < R; y += h)
      for (double x = -R + 0.5 * h; x < R; x += h) {
        const Vec3<double> p{x, y, z};
        const int zn = gas_zone(bed, p);
        if (zn < 0) continue;
        sum[zn] += gas.velocity(p).z;
        n[zn] += 1;
      }
  std::array<double, 4> out{};
  for (int k = 0; k < num_zones; ++k) out[k] = n[k] > 0 ? sum[k] / n[k] : 0.0;
  return out;
}

// When a run samples: the warm-up's last step, the sample cadence, the last step.
struct SampleCadence {
  std::int64_t warm_steps = 0, every = 1, nsteps = 0;
  explicit SampleCadence(const Scene& s)
      : warm_steps(std::int64_t(std::ceil(s.warmup / s.dt - 1e-9))),
        every(std::max<std::int64_t>(1, std::llround(s.sample_interval / s.dt))), nsteps(s.total_steps()) {}
};

// The statistics of one step after the push: the cycles open when the measured time begins, the
// zone and profile samples, and the time series (which samples the warm-up on the same cadence,
// moments only, and takes the tube crossings at the end of each row).
template <class Real>
void sample_step(const Exec& exec, const ParticleStore<Real>& p, const SpoutBed<Real>& zones, const RunStatistics<Mem>& st,
                 const ZoneSeries& series, const SampleCadence& c, std::int64_t step) {
  const bool measuring = step > c.warm_steps;
  if (step == c.warm_steps) record_open_cycles(exec, st, step);
  if (measuring && (step - c.warm_steps) % c.every == 0) {
    const ZoneSample zsample = sample_zones(exec, p, zones, st.vz_hist);
    st.add_zone_sample(zsample);
    series.add_sample(step, zsample);
    sample_profiles(exec, p, zones, st);
    Kokkos::fence();
    st.samples(0) += 1;
  }
  if (!measuring && step % c.every == c.warm_steps % c.every)
    series.add_sample(step, sample_zones(exec, p, zones, ZoneHistogram<Mem>()));
  if (step % series.row_steps == 0 || step == c.nsteps) series.record_crossings(step, st.events);
}

// Wall-clock numbers of a time loop (s), and the first step it ran.
struct LoopClock {
  double wall_seconds = 0.0, measure_start = 0.0, stats_seconds = 0.0, sort_seconds = 0.0;
  std::int64_t first = 1;
};

// A run's results from its particles and statistics after its last step (res holds what the time
// loop itself filled in: outputs, restart step). `pass_particles`: the particles the loop pushed
// (more than the scene's in a one-pass sweep, one_pass.hpp), for the rates. On several ranks the
// statistics are summed over them first (each rank's become the whole run's).
template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
void finish_result(const Scene& s, const ParticleStore<Real>& p, const RunStatistics<Mem>& st, const ZoneSeries& series,
                   bool rotation, const Bed& bed, Lattice* lat, const LoopClock& clock, std::int64_t pass_particles,
                   RunResult& res, const Communicator& ranks) {
  const Exec exec;
  sum_over_ranks(ranks, st);
  sum_over_ranks(ranks, series);
  const SampleCadence c(s);
  const std::int64_t nsteps = c.nsteps, warm_steps = c.warm_steps;
  const std::int64_t steps_here = nsteps - clock.first + 1;
  res.wall_seconds = clock.wall_seconds;
  res.scene = s.source;
  res.version = SPOUTFLOW_VERSION;
  res.backend = Exec::name();
  res.threads = compat::concurrency();
  res.ranks = ranks.size();
  res.rank_particles_max = std::int64_t(IdBlock::of(std::uint64_t(s.count), 0, ranks.size()).count);
  res.rank_particles_min = std::int64_t(IdBlock::of(std::uint64_t(s.count), ranks.size() - 1, ranks.size()).count);
  res.rank_imbalance = s.count > 0 ? double(res.rank_particles_max) * ranks.size() / double(s.count) : 1.0;
  res.seed = s.seed;
  res.precision = to_string(s.precision);
  res.integrator = Integrator::name;
  res.drag = Drag::name;
  res.lift = lift_of<Drag>::on ? to_string(s.lift) : "none";   // the dispatch ran the scene's lift (pick_physics)
  res.magnus = lift_of<Drag>::spins ? to_string(s.magnus) : "none";
  res.gas = to_string(s.gas);
  res.walls = Walls::can_spin ? "models" : "fixed";
  res.rotation = rotation;
  res.particles = s.count;
  res.steps = nsteps;
  res.dt = s.dt;
  res.simulated_time = double(nsteps) * s.dt;
  res.particle_steps_per_second =
      res.wall_seconds > 0 ? double(steps_here) * double(pass_particles) / res.wall_seconds : 0.0;
  res.bytes_per_particle = ParticleStore<Real>::bytes_per_particle(rotation);
  res.warmup = double(warm_steps) * s.dt;
  res.samples = st.samples(0);
  res.stats_seconds = clock.stats_seconds;
  res.sort_seconds = clock.sort_seconds;
  res.measured_seconds = res.wall_seconds - clock.measure_start;
  const std::int64_t measured_steps = nsteps - std::max(clock.first - 1, warm_steps);
  res.measured_rate = measured_steps > 0 && res.measured_seconds > 0
                          ? double(measured_steps) * double(pass_particles) / res.measured_seconds
                          : 0.0;
  res.bytes_per_particle += RunStatistics<Mem>::bytes_per_particle(st.layout.tracking);
  const double measured = double(nsteps - warm_steps) * s.dt;
  res.measured_time = measured;
  collect_statistics(st, s.diameter, s.density, measured, nsteps, res, ranks);
  res.steady = analyse_series(series, nsteps, s.dt, warm_steps, s.statistics.precision, st.layout.tracking);

  collect_zone_results(st, res);
  const auto imp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.impacts.data);
  for (int w = 0; w < num_walls; ++w) {
    WallResult& wr = res.walls_by_id[w];
    static_cast<ImpactSummary&>(wr) = impact_summary(imp, w);
    wr.model = s.walls[w].model;
    wr.impact_rate = measured > 0 ? double(wr.impacts) / (double(s.count) * measured) : 0.0;
    res.impacts_warmup -= wr.impacts;
  }
  res.impacts = st.push_tally(tally::impacts);
  res.impacts_warmup += res.impacts;   // every impact the push resolved, less those the tables hold
  res.truncated_steps = st.push_tally(tally::truncated);
  res.resting_contacts = st.push_tally(tally::resting);
  // the fates from the status array (no outlet: every particle not active is in error)
  const FateCount fates = count_fates(exec, p);
  res.active = ranks.sum(fates.active);
  res.errors = ranks.sum(fates.not_active);
  res.wall_violations = ranks.sum(count_wall_violations(exec, p, bed));
  if constexpr (!std::is_same_v<Lattice, NoLattice>) {
    res.gas_report = lat->report;
    res.gas_report.zone_uz = lat->zone_uz();
  } else {
    res.gas_report.zone_uz = analytic_zone_gas_uz(s);
  }
}

// Injects a scene's particles (ids 0..n-1, injection.hpp; this rank's block of them), or refuses a
// region with no room (on every rank: the count is summed over them).
template <class Real, class Bed>
void inject_scene_particles(const Exec& exec, const ParticleStore<Real>& p, const Bed& bed, const Scene& s,
                            const IdBlock& block, const Communicator& ranks) {
  const std::int64_t unplaced = ranks.sum(inject_particles(exec, p, bed, injection_region(s), s.seed, block.first));
  if (unplaced > 0) {
    throw SceneError(s.source + ": injection.region = \"" + to_string(s.region) + "\": " + std::to_string(unplaced) + " of " +
                     std::to_string(s.count) + " particles found no free spot in " + std::to_string(injection_attempts) +
                     " tries; the region is almost all wall: enlarge it");
  }
}

// The gas a run starts in: read from lattice.field_file or spun up (on every rank: the same field);
// with outputs, written by the first rank as gas_field.h5 (reusable as lattice.field_file) and
// added to `written`.
template <class Lattice>
void start_gas(Lattice& lat, const Scene& s, const RunOptions& opts, std::vector<std::string>& written,
               const Communicator& ranks) {
  collectively(ranks, [&] {   // a field file one rank cannot read fails every rank
    if (!s.lattice.field_file.empty()) load_field(lat, s);
    else spin_up(lat, s, opts.quiet, ranks);
  });
  if (!opts.write_outputs) return;
  root_output(ranks, [&] {
    const GasFrame f = lat.frame(0, 0.0);
    write_gas_frame(s.output_dir + "/gas_field.h5", f);
    write_file_atomic(s.output_dir + "/gas_field.xdmf", gas_xdmf({{0, 0.0, f.ux.size(), "gas_field.h5"}}, f));
    written.insert(written.end(), {"gas_field.h5", "gas_field.xdmf"});
  });
}

// Sorting by the gas lattice's cells (or, with an analytic gas, a grid of the same spacing).
inline SortGrid sort_grid_of(const Scene& s) {
  const LatticeBox b = LatticeBox::around(s.geometry, s.geometry.vessel_diameter / double(s.lattice.cells_across));
  return SortGrid{b.origin[0], b.origin[1], b.origin[2], 1.0 / b.dx, b.n[0], b.n[1], b.n[2]};
}

// What a sort permutes besides the particles: the statistics' tracking arrays.
struct TrackingPermutation {
  const RunStatistics<Mem>& st;
  template <class Permute>
  void operator()(const Permute& permute) const {
    if (st.pass_start.extent(0) == 0) return;   // tracking off
    permute(st.pass_start);
    permute(st.last_entry);
    permute(st.passes);
  }
};

// One run's time loop, in the phases a step goes through (run_with below reads as their order).
// The gas is the analytic field or a lattice (Lattice = NoLattice: none); on several ranks each
// holds a block of the particle ids, and the field the particles read is the same on every rank
// (a gas that changes is stepped on z slabs, one per rank, and gathered after each advance).
template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
class TimeLoop {
 public:
  static constexpr bool has_lattice = !std::is_same_v<Lattice, NoLattice>;

  TimeLoop(const Scene& s, const RunOptions& opts, const Walls& walls, bool rotation, const Bed& bed, Lattice* lat)
      : s_(s), opts_(opts), walls_(walls), rotation_(rotation), bed_(bed), lat_(lat), zones_(analytic_of(bed)),
        analytic_gas_(gas_params(s)), prm_(push_params<Real>(s)), drag_(drag_law<Drag>(s)),
        ranks_(Communicator::world()), block_(IdBlock::of(std::uint64_t(s.count), ranks_.rank(), ranks_.size())),
        p_(std::size_t(block_.count), rotation), st_(statistics_layout(s), p_.size(), tally::size),
        series_(zone_series_of(s)), cadence_(s), state_text_(scene_state_text(s)), bed_host_(s.geometry) {}

  // Phase 0: the state at the first step, read from a checkpoint (any rank count wrote it: each
  // rank takes its block of ids, the first rank the sums; rank_checkpoint.hpp) or made: the
  // particles injected, the tracking started, the gas spun up. Then the outputs' cadences.
  void start() {
    if (!opts_.restart_from.empty()) restore();
    else begin();
    auto every = [this](double interval) {   // from step 0: a restarted run writes where the whole run would
      return opts_.write_outputs && interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / s_.dt)) : 0;
    };
    snap_every_ = every(s_.snapshot_interval);
    ckpt_every_ = every(s_.checkpoint_interval);
    // A restart in its checkpoint's folder continues the snapshots there (and re-indexes them,
    // snapshots on or off); one into another folder starts a series of its own.
    kept_step_ = opts_.write_outputs && done_ > 0 && holds_checkpoint(s_.output_dir, opts_.restart_from) ? done_ : 0;
    collectively(ranks_, [&] {   // the first rank's series makes the snapshot folder
      if (ranks_.root() && (snap_every_ > 0 || (kept_step_ > 0 && SnapshotSeries::found_in(s_.output_dir))))
        snapshots_.emplace(s_.output_dir, kept_step_);
    });
    if (s_.sort_interval > 0) sorter_.emplace(p_.size(), sort_grid_of(s_), block_.first);
    res_.restart_step = done_;
    progress_.emplace(opts_.quiet, opts_.progress_every, double(nsteps()) * s_.dt, s_.count, double(done_) * s_.dt);
    Kokkos::fence();
    timer_.reset();
    sent_before_ = ranks_.bytes_sent();
    collectives_before_ = ranks_.collectives();
    messages_before_ = ranks_.messages();
  }

  std::int64_t first_step() const { return done_ + 1; }
  std::int64_t nsteps() const { return cadence_.nsteps; }

  // The step's number for the random numbers; the clock of the measured time starts with its first step.
  void begin_step(std::int64_t step) {
    prm_.step = std::uint64_t(step);
    if (step == std::max(first_step(), cadence_.warm_steps + 1)) {
      Kokkos::fence();
      measure_start_ = timer_.seconds();
    }
  }

  // Phase 1: the particles sorted by gas cell, on the global step count (a restarted run sorts
  // where the whole run would).
  void sort(std::int64_t step) {
    if (!sorter_ || (step - 1) % s_.sort_interval != 0) return;
    const double t0 = timer_.seconds();
    sorter_->sort(p_, TrackingPermutation{st_});
    Kokkos::fence();
    sort_seconds_ += timer_.seconds() - t0;
  }

  // Phase 2 (two-way coupling): the particles' drag deposited into the lattice, summed over the ranks.
  void deposit() {
    if constexpr (has_lattice) {
      if (!lat_->deposit) return;
      deposit_drag(exec_, p_, lat_->gas, drag_, prm_, *lat_->deposit);
      sum_over_ranks(ranks_, lat_->deposit->acc);   // every rank's particles drive the one gas
      finish_force_deposit(exec_, *lat_->deposit, lat_->solver->force);
      lat_->share_force();   // to this rank's slab, when the gas steps on slabs
    }
  }

  // Phase 3: the push (drag, gravity, wall impacts), with the circulation tracker inside it.
  void push(std::int64_t step) {
    const bool measuring = step > cadence_.warm_steps;
    PushTally t;
    auto push_in = [&](const auto& gas) {
      return push_particles(exec_, p_, bed_, gas, drag_, Integrator{}, walls_, prm_, st_.impacts.measuring(measuring),
                            circulation_tracker(st_, zones_, step, measuring));
    };
    if constexpr (has_lattice) t = push_in(lat_->gas);
    else t = push_in(analytic_gas_);
    for (int k = 0; k < tally::size; ++k) st_.push_tally(k) += t.v[k];
  }

  // Phase 4 (transient and two-way coupling): the gas advances with the particles (on several
  // ranks, each its z slab, the velocity then gathered to every rank).
  void advance_gas() {
    if constexpr (has_lattice) {
      if (s_.lattice.coupling == Coupling::frozen) return;
      lat_->advance(lat_->setup.substeps, ranks_);
    }
  }

  // Phase 5: the statistics of the step (sample_step).
  void sample(std::int64_t step) {
    const double t0 = timer_.seconds();
    sample_step(exec_, p_, zones_, st_, series_, cadence_, step);
    stats_seconds_ += timer_.seconds() - t0;
  }

  // Phase 6: snapshots (the particles gathered to the first rank, which writes) and checkpoints.
  void write(std::int64_t step) {
    if (snap_every_ > 0 && (step % snap_every_ == 0 || step == nsteps())) snapshot(step);
    if (ckpt_every_ > 0 && step % ckpt_every_ == 0 && step < nsteps()) {
      total_seconds_ = earlier_seconds_ + timer_.seconds();
      checkpoint(step);
    }
  }

  // The progress line (the first rank's).
  void report(std::int64_t step) {
    progress_->update(timer_.seconds(), double(step) * s_.dt, step - first_step() + 1, step == nsteps());
  }

  // After the last step: the final checkpoint, the outputs' list, the results summed over the ranks.
  RunResult finish() {
    Kokkos::fence();
    res_.wall_seconds = timer_.seconds();
    total_seconds_ = earlier_seconds_ + res_.wall_seconds;
    const double loop_steps = double(std::max<std::int64_t>(1, nsteps() - done_));
    res_.rank_collectives_per_step = double(ranks_.collectives() - collectives_before_) / loop_steps;
    res_.rank_messages_per_step = double(ranks_.messages() - messages_before_) / loop_steps;
    res_.rank_bytes_per_step = double(ranks_.sum(ranks_.bytes_sent() - sent_before_)) / loop_steps;
    if (opts_.write_outputs && (s_.checkpoint == CheckpointWhen::end || ckpt_every_ > 0)) {
      checkpoint(nsteps());
      res_.checkpoint = s_.output_dir + "/checkpoint.h5";
      written_.push_back("checkpoint.h5");
    }
    if (snapshots_) written_.insert(written_.end(), snapshots_->written().begin(), snapshots_->written().end());
    res_.output_files = std::move(written_);
    res_.kept_through_step = kept_step_;
    LoopClock clock;
    clock.wall_seconds = res_.wall_seconds;
    clock.measure_start = measure_start_;
    clock.stats_seconds = stats_seconds_;
    clock.sort_seconds = sort_seconds_;
    clock.first = first_step();
    finish_result<Real, Drag, Integrator, Walls>(s_, p_, st_, series_, rotation_, bed_, lat_, clock, s_.count, res_, ranks_);
    return std::move(res_);
  }

 private:
  // Every rank reads the checkpoint; ids 0..n-1 each once, or it is refused (snapshots place
  // particle i at row id(i) and the sort keys on it).
  void restore() {
    collectively(ranks_, [&] {
      RankCheckpointReader in(ranks_, block_, std::uint64_t(s_.count), opts_.restart_from, state_text_, SPOUTFLOW_VERSION);
      in.io_scalar("step", done_);   // first: the arrays sized by the run's length are read after
      refuse_past_end();
      visit_state(in, p_, st_, series_, done_, earlier_seconds_, lat_);
    });
    if constexpr (has_lattice) resume_slabs(*lat_, s_, ranks_);
    total_seconds_ = earlier_seconds_;
  }

  // A checkpoint at the last step is the final one of a run that may have been killed before its
  // tables were written: the restart runs no step and writes them (the statistics are in it).
  // One past the end cannot be continued.
  void refuse_past_end() const {
    if (done_ > nsteps())
      throw SceneError(s_.source + ": the checkpoint " + opts_.restart_from + " is at step " + std::to_string(done_) +
                       " (t = " + std::to_string(double(done_) * s_.dt) + " s) and the run ends at step " +
                       std::to_string(nsteps()) + ": give a longer --time or --steps to continue it");
  }

  void begin() {
    // Every rank has its arrays and its gas (an allocation that failed on one rank is learnt here,
    // before the first sum: Communicator::agree pairs with the final one in main).
    collectively(ranks_, [] {});
    inject_scene_particles(exec_, p_, bed_, s_, block_, ranks_);
    init_tracking(exec_, p_, zones_, st_);
    if constexpr (has_lattice) start_gas(*lat_, s_, opts_, written_, ranks_);
  }

  void snapshot(std::int64_t step) {
    ParticleFrame f = particle_frame(p_, bed_host_, step, double(step) * s_.dt, block_.first);
    if (s_.snapshot_particles > 0) keep_lowest_ids(f, std::size_t(s_.snapshot_particles));
    gather_to_root(ranks_, f);   // the blocks in rank order: the rows stay in id order
    res_.snapshots += 1;
    root_output(ranks_, [&] {
      snapshots_->add(f);
      if constexpr (has_lattice) {   // a gas that changes is snapshotted with the particles (gas.xdmf)
        if (s_.lattice.coupling != Coupling::frozen) snapshots_->add(lat_->frame(step, double(step) * s_.dt));
      }
    });
  }

  void checkpoint(std::int64_t step) {
    Kokkos::fence();
    if constexpr (has_lattice) lat_->assemble(ranks_);   // the slabs' lattice, whole on every rank
    RankCheckpointWriter out(ranks_, s_.output_dir + "/checkpoint.h5", state_text_, SPOUTFLOW_VERSION);   // the first rank writes
    visit_state(out, p_, st_, series_, step, total_seconds_, lat_);
    out.commit();
  }

  const Scene& s_;
  const RunOptions& opts_;
  const Walls& walls_;
  const bool rotation_;
  const Bed& bed_;
  Lattice* lat_;
  const Exec exec_{};
  const SpoutBed<Real>& zones_;   // zones and statistics use the exact geometry
  const SpoutGas<Real> analytic_gas_;
  PushParams<Real> prm_;
  const Drag drag_;
  const Communicator& ranks_;
  const IdBlock block_;
  ParticleStore<Real> p_;
  const RunStatistics<Mem> st_;   // every accumulator of the run (kernels/run_statistics.hpp; a checkpoint saves it whole)
  const ZoneSeries series_;       // the time series from step 1 (zone_series.hpp)
  const SampleCadence cadence_;
  const std::string state_text_;
  const SpoutBed<double> bed_host_;
  std::int64_t done_ = 0;              // last step done
  double earlier_seconds_ = 0.0;       // wall-clock of the earlier parts of a restarted run (information only)
  double total_seconds_ = 0.0;
  std::vector<std::string> written_;   // files written into the output folder, relative to it (output_folder.hpp)
  std::int64_t snap_every_ = 0, ckpt_every_ = 0, kept_step_ = 0;
  std::optional<SnapshotSeries> snapshots_;   // the first rank's: it writes the frames the others send it
  std::optional<ParticleSorter<Exec>> sorter_;
  std::optional<Progress> progress_;
  RunResult res_;
  Kokkos::Timer timer_;
  double stats_seconds_ = 0.0, sort_seconds_ = 0.0, measure_start_ = 0.0;
  std::int64_t sent_before_ = 0, collectives_before_ = 0, messages_before_ = 0;
};

template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
RunResult run_with(const Scene& s, const RunOptions& opts, const Walls& walls, bool rotation, const Bed& bed,
                   Lattice* lat) {
  compat::ScopedRegion region("spoutflow::run");
  TimeLoop<Real, Drag, Integrator, Walls, Bed, Lattice> loop(s, opts, walls, rotation, bed, lat);
  loop.start();
  for (std::int64_t step = loop.first_step(); step <= loop.nsteps(); ++step) {
    loop.begin_step(step);
    loop.sort(step);
    loop.deposit();
    loop.push(step);
    loop.advance_gas();
    loop.sample(step);
    loop.write(step);
    loop.report(step);
  }
  return loop.finish();
}

// The physics combination of a scene, chosen once (job.scene: a run's scene, or a one-pass
// sweep's first member), then job.run<Real, Drag, Integrator>(walls, rotation, bed, lattice)
// with the types chosen: a run (SingleRun below) or a one-pass sweep (one_pass.hpp).
// Each combination is a push instantiation, and compile time: the lattice gas takes every drag
// law but Stokes and none (validation cases on the analytic field), the baked SDF Schiller-Naumann
// only, the Euler and midpoint integrators Schiller-Naumann, Stokes and none; scene.cpp refuses
// the rest (check_built_physics), for pick_physics too.
template <class Drag>
constexpr bool drag_for_lattice = !std::is_same_v<Drag, DragStokes> && !std::is_same_v<Drag, DragNone>;
template <class Drag>
constexpr bool drag_for_comparison = drag_for_lattice<Drag> && !std::is_same_v<Drag, DragSchillerNaumann>;

template <class Real, class Drag, class Integrator, class Job, class Walls, class Bed>
auto pick_gas(const Job& job, const Walls& walls, bool rot, const Bed& bed) {
  const Scene& s = job.scene;
  if constexpr (lift_of<Drag>::on) {
    // lift reads the gas vorticity: built for the trilinear lattice only (check_built_physics)
    auto L = make_scene_lattice<Real, LatticeTrilinear>(s);
    return job.template run<Real, Drag, Integrator>(walls, rot, bed, &L);
  } else if constexpr (drag_for_lattice<Drag>) {
    if (s.gas == GasKind::lattice) {
      if (s.lattice.interpolation == GasInterpolation::nearest) {
        auto L = make_scene_lattice<Real, LatticeNearest>(s);
        return job.template run<Real, Drag, Integrator>(walls, rot, bed, &L);
      }
      auto L = make_scene_lattice<Real, LatticeTrilinear>(s);
      return job.template run<Real, Drag, Integrator>(walls, rot, bed, &L);
    }
  }
  if constexpr (!lift_of<Drag>::on)
    return job.template run<Real, Drag, Integrator>(walls, rot, bed, static_cast<NoLattice*>(nullptr));
}

template <class Real, class Drag, class Integrator, class Job, class Walls>
auto pick_bed(const Job& job, const Walls& walls, bool rot) {
  const Scene& s = job.scene;
  if constexpr (std::is_same_v<Drag, DragSchillerNaumann>) {
    if (s.sdf == SdfKind::baked) return pick_gas<Real, Drag, Integrator>(job, walls, rot, bake_spout_bed<Real>(s.geometry, s.sdf_cell));
  }
  return pick_gas<Real, Drag, Integrator>(job, walls, rot, SpoutBed<Real>(s.geometry));
}

template <class Real, class Drag, class Integrator, class Job>
auto pick_walls(const Job& job) {
  // All walls on fixed coefficients: the cheap FixedRestitution path, no spin arrays at all (but
  // with Magnus lift, whose particles carry spin whatever the walls).
  constexpr bool spins = lift_of<Drag>::spins;
  if (all_walls_fixed(job.scene)) return pick_bed<Real, Drag, Integrator>(job, fixed_walls<Real>(job.scene), spins);
  const WallModelSet<Real> models = wall_model_set<Real>(job.scene);
  return pick_bed<Real, Drag, Integrator>(job, models, spins || models.any_rotation());
}

template <class Real, class Drag, class Job>
auto pick_integrator(const Job& job) {
  if constexpr (drag_for_comparison<Drag>) {
    return pick_walls<Real, Drag, IntegratorExponential>(job);
  } else {
    switch (job.scene.integrator) {
      case IntegratorKind::euler: return pick_walls<Real, Drag, IntegratorEuler>(job);
      case IntegratorKind::exponential_midpoint: return pick_walls<Real, Drag, IntegratorExponentialMidpoint>(job);
      case IntegratorKind::exponential: break;
    }
    return pick_walls<Real, Drag, IntegratorExponential>(job);
  }
}

template <class Real, class Job>
auto pick_physics(const Job& job) {
  // a combination the dispatch does not build would otherwise run as another one
  require_built_physics(job.scene);
  switch (job.scene.drag) {
    case DragKind::stokes: return pick_integrator<Real, DragStokes>(job);
    case DragKind::none: return pick_integrator<Real, DragNone>(job);
    case DragKind::morsi_alexander: return pick_integrator<Real, DragMorsiAlexander>(job);
    case DragKind::sphere: return pick_integrator<Real, DragSphere>(job);
    case DragKind::haider_levenspiel: return pick_integrator<Real, DragHaiderLevenspiel>(job);
    case DragKind::schiller_naumann:
      // Magnus with or without the shear lift: one instantiation (LiftMagnus::saffman)
      if (job.scene.magnus == MagnusKind::oesterle_bui_dinh)
        return pick_integrator<Real, WithLift<DragSchillerNaumann, LiftMagnus>>(job);
      if (job.scene.lift == LiftKind::saffman_mei)
        return pick_integrator<Real, WithLift<DragSchillerNaumann, LiftSaffmanMei>>(job);
      break;
  }
  return pick_integrator<Real, DragSchillerNaumann>(job);
}

// One scene, one run.
struct SingleRun {
  const Scene& scene;
  const RunOptions& opts;
  template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
  RunResult run(const Walls& walls, bool rot, const Bed& bed, Lattice* lat) const {
    return run_with<Real, Drag, Integrator>(scene, opts, walls, rot, bed, lat);
  }
};

}  // namespace run_detail

// One translation unit per precision (simulation_float.cpp, simulation_double.cpp), so the
// instantiations compile in parallel.
template <class Real>
RunResult run_precision(const Scene& s, const RunOptions& o) {
  return run_detail::pick_physics<Real>(run_detail::SingleRun{s, o});
}

}  // namespace spoutflow
