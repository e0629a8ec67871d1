// simulation.cpp: the time loop of a run, instantiated once per physics combination the scene
// can pick (precision x drag law x integrator x wall type); the choice is made here, once per
// run, and nowhere in a kernel.
#include "simulation.hpp"

#include <cmath>
#include <optional>

#include "checkpoint.hpp"
#include "impact_statistics.hpp"
#include "progress.hpp"
#include "run_statistics.hpp"
#include "statistics_results.hpp"
#include "scene_setup.hpp"
#include "snapshot.hpp"
#include "wall_clearance.hpp"
#include "zone_statistics.hpp"

#ifndef SPOUTFLOW_VERSION
#define SPOUTFLOW_VERSION "unknown"
#endif

namespace spoutflow {

namespace {

using Exec = Kokkos::DefaultExecutionSpace;
using Mem = Exec::memory_space;

double fixed_mean(std::int64_t sum, std::int64_t n) { return n > 0 ? double(sum) * istat::unit / double(n) : 0.0; }

// The whole state of a run, for checkpoints: saving and restoring both pass through here. The
// particle RNG is counter-based (seed, id, step), so the step is its whole state.
template <class Archive, class Real, class Mem>
void visit_state(Archive& ar, const ParticleStore<Real, Mem>& p, const RunStatistics<Mem>& st, std::int64_t& step,
                 double& wall_seconds) {
  ar.io_scalar("step", step);
  ar.io_scalar("wall_seconds", wall_seconds);
  ar.io("particles/x", p.x);
  ar.io("particles/y", p.y);
  ar.io("particles/z", p.z);
  ar.io("particles/vx", p.vx);
  ar.io("particles/vy", p.vy);
  ar.io("particles/vz", p.vz);
  ar.io("particles/d", p.d);
  ar.io("particles/wx", p.wx);
  ar.io("particles/wy", p.wy);
  ar.io("particles/wz", p.wz);
  ar.io("particles/id", p.id);
  ar.io("particles/impacts", p.impacts);
  ar.io("particles/status", p.status);
  ar.io("particles/last_wall", p.last_wall);
  ar.io("particles/clearance", p.clearance);
  st.for_each_view([&ar](const auto& v) { ar.io("statistics/" + v.label(), v); });
}

template <class Real, class Drag, class Integrator, class Walls>
RunResult run_with(const Scene& s, const RunOptions& opts, const Walls& walls, bool rotation) {
  compat::ScopedRegion region("spoutflow::run");
  const Exec exec;
  const SpoutBed<Real> bed(s.geometry);
  const SpoutGas<Real> gas(gas_params(s));
  PushParams<Real> prm = push_params<Real>(s);

  ParticleStore<Real> p(std::size_t(s.count), rotation);
  // Every accumulator of the run, in one struct (kernels/run_statistics.hpp; a checkpoint saves it whole).
  const RunStatistics<Mem> st(statistics_layout(s), p.size(), tally::size);
  const std::int64_t nsteps = s.total_steps();
  const std::string state_text = scene_state_text(s);
  std::int64_t done = 0;            // last step done
  double earlier_seconds = 0.0;     // wall-clock of the earlier parts of a restarted run (information only)
  if (!opts.restart_from.empty()) {
    CheckpointReader in(opts.restart_from, state_text, SPOUTFLOW_VERSION);
    visit_state(in, p, st, done, earlier_seconds);
    if (done >= nsteps)
      throw SceneError(s.source + ": the checkpoint " + opts.restart_from + " is at step " + std::to_string(done) +
                       " (t = " + std::to_string(double(done) * s.dt) + " s) and the run ends at step " +
                       std::to_string(nsteps) + ": give a longer --time or --steps to continue it");
  } else {
    const std::int64_t unplaced = inject_particles(exec, p, bed, injection_region(s), s.seed);
    if (unplaced > 0) {
      throw SceneError(s.source + ": injection.region = \"" + to_string(s.region) + "\": " + std::to_string(unplaced) +
                       " of " + std::to_string(s.count) + " particles found no free spot in " +
                       std::to_string(injection_attempts) + " tries; the region is almost all wall: enlarge it");
    }
    init_tracking(exec, p, bed, st);
  }

  const std::int64_t warm_steps = std::int64_t(std::ceil(s.warmup / s.dt - 1e-9));
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(s.sample_interval / s.dt));
  // Output cadences count from step 0, so a restarted run writes where the whole run would.
  auto cadence = [&s](double interval) { return interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / s.dt)) : 0; };
  const std::int64_t snap_every = opts.write_outputs ? cadence(s.snapshot_interval) : 0;
  const std::int64_t ckpt_every = opts.write_outputs ? cadence(s.checkpoint_interval) : 0;
  const SpoutBed<double> bed_host(s.geometry);
  std::optional<SnapshotSeries> snapshots;
  if (snap_every > 0) snapshots.emplace(s.output_dir, done);
  const std::string checkpoint_path = s.output_dir + "/checkpoint.h5";
  double total_seconds = earlier_seconds;
  auto write_checkpoint = [&](std::int64_t step) {
    Kokkos::fence();
    CheckpointWriter out(checkpoint_path, state_text, SPOUTFLOW_VERSION);
    visit_state(out, p, st, step, total_seconds);
    out.commit();
  };

  RunResult res;
  res.restart_step = done;
  const std::int64_t first = done + 1;
  Progress progress(opts.quiet, opts.progress_every, double(nsteps) * s.dt, s.count, double(done) * s.dt);
  Kokkos::fence();
  Kokkos::Timer timer;
  double stats_seconds = 0.0;
  for (std::int64_t step = first; step <= nsteps; ++step) {
    prm.step = std::uint64_t(step);
    const bool measuring = step > warm_steps;
    // The circulation tracker runs inside the push, on each particle's new position.
    const PushTally t = push_particles(exec, p, bed, gas, Drag{}, Integrator{}, walls, prm, st.impacts,
                                       circulation_tracker(st, bed, step, measuring));
    for (int k = 0; k < tally::size; ++k) st.push_tally(k) += t.v[k];
    const double t0 = timer.seconds();
    if (measuring && (step - warm_steps) % every == 0) {
      st.add_zone_sample(sample_zones(exec, p, bed, st.vz_hist));
      sample_profiles(exec, p, bed, st);
      Kokkos::fence();
      st.samples(0) += 1;
    }
    stats_seconds += timer.seconds() - t0;
    if (snap_every > 0 && (step % snap_every == 0 || step == nsteps)) {
      ParticleFrame f = particle_frame(p, bed_host, step, double(step) * s.dt);
      if (s.snapshot_particles > 0) keep_lowest_ids(f, std::size_t(s.snapshot_particles));
      snapshots->add(f);
      res.snapshots += 1;
    }
    if (ckpt_every > 0 && step % ckpt_every == 0 && step < nsteps) {
      total_seconds = earlier_seconds + timer.seconds();
      write_checkpoint(step);
    }
    progress.update(timer.seconds(), double(step) * s.dt, step - first + 1, step == nsteps);
  }
  Kokkos::fence();
  res.wall_seconds = timer.seconds();
  total_seconds = earlier_seconds + res.wall_seconds;
  if (opts.write_outputs && (s.checkpoint == CheckpointWhen::end || ckpt_every > 0)) {
    write_checkpoint(nsteps);
    res.checkpoint = checkpoint_path;
  }
  const std::int64_t steps_here = nsteps - first + 1;

  res.scene = s.source;
  res.version = SPOUTFLOW_VERSION;
  res.backend = Exec::name();
  res.threads = compat::concurrency();
  res.seed = s.seed;
  res.precision = to_string(s.precision);
  res.integrator = Integrator::name;
  res.drag = Drag::name;
  res.gas = to_string(s.gas);
  res.walls = Walls::can_spin ? "models" : "fixed";
  res.rotation = rotation;
  res.particles = s.count;
  res.steps = nsteps;
  res.dt = s.dt;
  res.simulated_time = double(nsteps) * s.dt;
  res.particle_steps_per_second = res.wall_seconds > 0 ? double(steps_here) * double(s.count) / res.wall_seconds : 0.0;
  res.bytes_per_particle = ParticleStore<Real>::bytes_per_particle(rotation);
  res.warmup = double(warm_steps) * s.dt;
  res.samples = st.samples(0);
  res.stats_seconds = stats_seconds;
  res.bytes_per_particle += RunStatistics<Mem>::bytes_per_particle(st.layout.tracking);
  const double measured = double(nsteps - warm_steps) * s.dt;
  collect_statistics(st, s.diameter, s.density, measured, res);

  const auto hist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.vz_hist);
  const auto imp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.impacts.data);
  __int128 total_active_samples = 0;
  for (int k = 0; k < num_zones; ++k) total_active_samples += st.get_moment(zstat::count + k);
  for (int k = 0; k < num_zones; ++k) {
    ZoneResult& z = res.zones[k];
    const __int128 zcount = st.get_moment(zstat::count + k);
    z.samples = std::int64_t(zcount);
    if (z.samples > 0) {
      const double n = double(zcount);
      z.mean_vz = double(st.get_moment(zstat::vz_sum + k)) * zstat::vz_unit / n;
      const double m2 = double(st.get_moment(zstat::vz2_sum + k)) * zstat::vz2_unit / n;
      z.std_vz = std::sqrt(std::max(0.0, m2 - z.mean_vz * z.mean_vz));
      z.median_vz = histogram_median(&hist(k, 0), zstat::vz_bins, -zstat::vz_range - zstat::vz_bin, zstat::vz_bin);
    }
    z.fraction = total_active_samples > 0 ? double(zcount) / double(total_active_samples) : 0.0;
    for (int b = 0; b < zstat::vz_bins; ++b) res.vz_hist.push_back(hist(k, b));
    const int row = num_walls + k;
    z.impacts = imp(row, istat::count);
    z.mean_e_n = fixed_mean(imp(row, istat::en_sum), z.impacts);
    z.mean_e_t = fixed_mean(imp(row, istat::et_sum), z.impacts);
  }
  for (int w = 0; w < num_walls; ++w) {
    WallResult& wr = res.walls_by_id[w];
    wr.model = s.walls[w].model;
    wr.impacts = imp(w, istat::count);
    wr.mean_impact_speed = fixed_mean(imp(w, istat::vn_sum), wr.impacts);
    wr.mean_angle_deg = fixed_mean(imp(w, istat::theta_sum), wr.impacts) * 180.0 / M_PI;
    wr.mean_e_n = fixed_mean(imp(w, istat::en_sum), wr.impacts);
    wr.mean_e_t = fixed_mean(imp(w, istat::et_sum), wr.impacts);
    wr.impact_rate = double(wr.impacts) / (double(s.count) * res.simulated_time);
    for (int b = 0; b < istat::angle_bins; ++b) wr.angle_hist.push_back(imp(w, istat::angle_hist + b));
    for (int b = 0; b < istat::speed_bins; ++b) wr.speed_hist.push_back(imp(w, istat::speed_hist + b));
  }
  res.impacts = st.push_tally(tally::impacts);
  res.errors = st.push_tally(tally::errors);
  res.truncated_steps = st.push_tally(tally::truncated);
  res.resting_contacts = st.push_tally(tally::resting);
  res.active = s.count - res.errors;
  res.wall_violations = count_wall_violations(exec, p, bed);
  return res;
}

template <class Real, class Drag, class Integrator>
RunResult pick_walls(const Scene& s, const RunOptions& o) {
  // All walls on fixed coefficients: the cheap FixedRestitution path, no spin arrays at all.
  if (all_walls_fixed(s)) return run_with<Real, Drag, Integrator>(s, o, fixed_walls<Real>(s), false);
  const WallModelSet<Real> models = wall_model_set<Real>(s);
  return run_with<Real, Drag, Integrator>(s, o, models, models.any_rotation());
}

template <class Real, class Drag>
RunResult pick_integrator(const Scene& s, const RunOptions& o) {
  switch (s.integrator) {
    case IntegratorKind::euler: return pick_walls<Real, Drag, IntegratorEuler>(s, o);
    case IntegratorKind::exponential_midpoint: return pick_walls<Real, Drag, IntegratorExponentialMidpoint>(s, o);
    case IntegratorKind::exponential: break;
  }
  return pick_walls<Real, Drag, IntegratorExponential>(s, o);
}

template <class Real>
RunResult pick_drag(const Scene& s, const RunOptions& o) {
  switch (s.drag) {
    case DragKind::stokes: return pick_integrator<Real, DragStokes>(s, o);
    case DragKind::none: return pick_integrator<Real, DragNone>(s, o);
    case DragKind::schiller_naumann: break;
  }
  return pick_integrator<Real, DragSchillerNaumann>(s, o);
}

}  // namespace

RunResult run_scene(const Scene& s, const RunOptions& opts) {
  validate_scene(s);
  check_injection_region(s);
  check_memory(s);
  return s.precision == Precision::float32 ? pick_drag<float>(s, opts) : pick_drag<double>(s, opts);
}

}  // namespace spoutflow
