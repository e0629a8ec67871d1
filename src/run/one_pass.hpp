// one_pass.hpp: a sweep's members that differ only in their walls, run as one time loop: their
// particles in one store (member m in rows [m n, (m + 1) n), kernels/member_walls.hpp), one gas,
// one push per step over all of them, and each member's statistics kept apart. Included by one
// translation unit per precision (one_pass_float.cpp, one_pass_double.cpp).
//
// Each member's particles are those of its own run (ids 0..n-1, injected with the same seed), so
// each member's tables are identical, bit for bit, to the same scene run alone: the push reads
// only a particle's own state, its member's walls and the shared gas; every statistic is an
// integer sum. The circulation tracker runs inside the push, as a run's does, on joint arrays
// that each member's statistics hold one block of (JointTracking).
#pragma once
#include "simulation_run.hpp"

#include <stdexcept>

#include "member_walls.hpp"

namespace spoutflow {

namespace run_detail {

// Member m's rows of a one-pass store, as a store of its own (the Views alias the big one's).
template <class Real>
ParticleStore<Real> member_block(const ParticleStore<Real>& all, std::size_t m, std::size_t n) {
  ParticleStore<Real> b;
  const auto rows = std::make_pair(m * n, (m + 1) * n);
  auto cut = [&rows](const auto& v) {
    using V = std::decay_t<decltype(v)>;
    return v.extent(0) == 0 ? V() : V(Kokkos::subview(v, rows));
  };
  b.x = cut(all.x); b.y = cut(all.y); b.z = cut(all.z);
  b.vx = cut(all.vx); b.vy = cut(all.vy); b.vz = cut(all.vz); b.d = cut(all.d);
  b.wx = cut(all.wx); b.wy = cut(all.wy); b.wz = cut(all.wz);
  b.id = cut(all.id); b.impacts = cut(all.impacts); b.status = cut(all.status); b.last_wall = cut(all.last_wall);
  b.clearance = cut(all.clearance);
  return b;
}

// One member of the pass: its scene, its rows of the store, its statistics and time series.
template <class Real>
struct PassMember {
  const Scene& scene;
  ParticleStore<Real> p;
  RunStatistics<Mem> st;
  ZoneSeries series;
  PassMember(const Scene& s, const ParticleStore<Real>& block)
      : scene(s), p(block), st(statistics_layout(s), block.size(), tally::size), series(zone_series_of(s)) {}
};

// The members' tracking arrays and event counters, each member's a block of joint arrays that
// its RunStatistics holds (subviews), so that one tracker inside the push serves every member.
// Labelled as a run alone's statistics: a checkpoint names its datasets by the views' labels.
struct JointTracking {
  Kokkos::View<std::int32_t*, Mem> pass_start, last_entry, passes;
  Kokkos::View<std::int64_t*, Mem> events, cycle_hist, residence_hist;
  std::size_t block;

  // `like`: a member's statistics, whose arrays' labels the joint ones take (a checkpoint names
  // its datasets by label, so each member's then has a run alone's names).
  JointTracking(const RunStatistics<Mem>& like, std::size_t members, std::size_t n)
      : pass_start(like.pass_start.label(), members * like.pass_start.extent(0)),
        last_entry(like.last_entry.label(), members * like.last_entry.extent(0)),
        passes(like.passes.label(), members * like.passes.extent(0)),
        events(like.events.label(), members * like.events.extent(0)),
        cycle_hist(like.cycle_hist.label(), members * like.cycle_hist.extent(0)),
        residence_hist(like.residence_hist.label(), members * like.residence_hist.extent(0)),
        block(n) {}

  // Member m's statistics take their blocks of the joint arrays. With tracking off a member keeps
  // its own empty (labelled) per-particle arrays: a checkpoint names its datasets by label.
  void lend(std::size_t m, RunStatistics<Mem>& st) const {
    auto cut = [m](auto& own, const auto& joint, std::size_t len) {
      using V = std::decay_t<decltype(own)>;
      if (joint.extent(0) > 0) own = V(Kokkos::subview(joint, std::make_pair(m * len, (m + 1) * len)));
    };
    cut(st.pass_start, pass_start, block);
    cut(st.last_entry, last_entry, block);
    cut(st.passes, passes, block);
    cut(st.events, events, std::size_t(ev::size));
    cut(st.cycle_hist, cycle_hist, std::size_t(st.layout.cycle_bins + 1));
    cut(st.residence_hist, residence_hist, std::size_t(st.layout.residence_bins + 1));
  }

  // The tracker of step `step` over every member (`st`: any member's, for the layout).
  template <class Real>
  CirculationTracker<Real, Mem> tracker(const RunStatistics<Mem>& st, const SpoutBed<Real>& bed, std::int64_t step,
                                        bool record) const {
    CirculationTracker<Real, Mem> t = circulation_tracker(st, bed, step, record);
    t.pass_start = pass_start;
    t.last_entry = last_entry;
    t.passes = passes;
    t.events = events;
    t.cycle_hist = cycle_hist;
    t.residence_hist = residence_hist;
    t.block = block;
    return t;
  }
};

// What the push counted per member, into each member's own statistics: its impact tables, the
// resting and truncated tallies, and the impacts and errors its particles' counters hold (the
// push tally of a run alone counts exactly these).
template <class Real>
void member_tallies(const MemberImpactRecorder<Mem>& rec, std::vector<PassMember<Real>>& members) {
  const auto data = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rec.data);
  const auto counts = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rec.counts);
  for (std::size_t m = 0; m < members.size(); ++m) {
    PassMember<Real>& pm = members[m];
    const auto mine = Kokkos::create_mirror_view(pm.st.impacts.data);
    for (int r = 0; r < istat::rows; ++r)
      for (int f = 0; f < istat::fields; ++f) mine(r, f) = data(m, r, f);
    Kokkos::deep_copy(pm.st.impacts.data, mine);
    const auto impacts = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pm.p.impacts);
    const auto status = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pm.p.status);
    std::int64_t n_impacts = 0, n_errors = 0;
    for (std::size_t i = 0; i < pm.p.size(); ++i) {
      n_impacts += impacts(i);
      n_errors += status(i) == status_error ? 1 : 0;
    }
    pm.st.push_tally(tally::impacts) = n_impacts;
    pm.st.push_tally(tally::errors) = n_errors;
    pm.st.push_tally(tally::resting) = counts(m, 0);
    pm.st.push_tally(tally::truncated) = counts(m, 1);
  }
}

template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
std::vector<RunResult> run_pass(const std::vector<Scene>& scenes, const RunOptions& opts, const std::vector<Walls>& walls,
                                bool rotation, const Bed& bed, Lattice* lat) {
  constexpr bool has_lattice = !std::is_same_v<Lattice, NoLattice>;
  compat::ScopedRegion region("spoutflow::one_pass");
  const Exec exec;
  const Scene& s = scenes.front();   // every key but the walls' is the same in every member
  const SpoutBed<Real>& zones = analytic_of(bed);
  const SpoutGas<Real> analytic_gas(gas_params(s));
  PushParams<Real> prm = push_params<Real>(s);
  const Drag drag = drag_law<Drag>(s);
  const std::size_t n = std::size_t(s.count), M = scenes.size();
  const Communicator one_rank;   // a pass runs in one process (the command line refuses more ranks)
  const IdBlock all_ids{0, n};

  ParticleStore<Real> all(M * n, rotation);
  std::vector<PassMember<Real>> members;
  members.reserve(M);
  members.emplace_back(scenes[0], member_block(all, 0, n));
  const JointTracking joint(members[0].st, M, n);
  for (std::size_t m = 0; m < M; ++m) {
    if (m > 0) members.emplace_back(scenes[m], member_block(all, m, n));
    joint.lend(m, members[m].st);
    inject_scene_particles(exec, members[m].p, bed, scenes[m], all_ids, one_rank);
    init_tracking(exec, members[m].p, zones, members[m].st);
  }
  std::vector<std::string> gas_files;   // the shared field, written once, into the first member's folder
  if constexpr (has_lattice) start_gas(*lat, s, opts, gas_files, one_rank);
  const MemberWalls<Walls, Mem> member_walls(walls, n);
  const MemberImpactRecorder<Mem> rec(M, n);
  std::optional<ParticleSorter<Exec>> sorter;   // one member's block at a time
  if (s.sort_interval > 0) sorter.emplace(n, sort_grid_of(s));

  const SampleCadence cadence(s);
  const std::int64_t nsteps = cadence.nsteps;
  Progress progress(opts.quiet, opts.progress_every, double(nsteps) * s.dt, std::int64_t(M * n));
  LoopClock clock;
  Kokkos::fence();
  Kokkos::Timer timer;
  for (std::int64_t step = 1; step <= nsteps; ++step) {
    prm.step = std::uint64_t(step);
    const bool measuring = step > cadence.warm_steps;
    if (step == cadence.warm_steps + 1) {
      Kokkos::fence();
      clock.measure_start = timer.seconds();
    }
    if (sorter && (step - 1) % s.sort_interval == 0) {
      const double t_sort = timer.seconds();
      for (auto& pm : members) sorter->sort(pm.p, TrackingPermutation{pm.st});
      Kokkos::fence();
      clock.sort_seconds += timer.seconds() - t_sort;
    }
    const auto tracker = joint.tracker(members[0].st, zones, step, measuring);
    if constexpr (has_lattice)
      push_particles(exec, all, bed, lat->gas, drag, Integrator{}, member_walls, prm, rec.measuring(measuring), tracker);
    else
      push_particles(exec, all, bed, analytic_gas, drag, Integrator{}, member_walls, prm, rec.measuring(measuring), tracker);
    const double t0 = timer.seconds();
    for (auto& pm : members) sample_step(exec, pm.p, zones, pm.st, pm.series, cadence, step);
    clock.stats_seconds += timer.seconds() - t0;
    progress.update(timer.seconds(), double(step) * s.dt, step, step == nsteps);
  }
  Kokkos::fence();
  clock.wall_seconds = timer.seconds();
  member_tallies(rec, members);

  std::vector<RunResult> out(M);
  for (std::size_t m = 0; m < M; ++m) {
    PassMember<Real>& pm = members[m];
    RunResult& res = out[m];
    if (m == 0) res.output_files = gas_files;
    if (opts.write_outputs && (pm.scene.checkpoint == CheckpointWhen::end || pm.scene.checkpoint_interval > 0)) {
      // at the end only (a run alone writes checkpoint_interval's on the way too): restartable alone
      std::int64_t step = nsteps;
      double seconds = clock.wall_seconds;
      CheckpointWriter ck(pm.scene.output_dir + "/checkpoint.h5", scene_state_text(pm.scene), SPOUTFLOW_VERSION);
      visit_state(ck, pm.p, pm.st, pm.series, step, seconds, lat);
      ck.commit();
      res.checkpoint = pm.scene.output_dir + "/checkpoint.h5";
      res.output_files.push_back("checkpoint.h5");
    }
    res.pass_members = std::int64_t(M);
    finish_result<Real, Drag, Integrator, Walls>(pm.scene, pm.p, pm.st, pm.series, rotation, bed, lat, clock,
                                                 std::int64_t(M * n), res, one_rank);
  }
  return out;
}

// The members of a one-pass sweep.
struct OnePass {
  const Scene& scene;   // the first member: it picks the physics
  const std::vector<Scene>& members;
  const RunOptions& opts;
  template <class Real, class Drag, class Integrator, class Walls, class Bed, class Lattice>
  std::vector<RunResult> run(const Walls&, bool rot, const Bed& bed, Lattice* lat) const {
    std::vector<Walls> walls;
    for (const Scene& m : members) {
      if constexpr (Walls::can_spin) walls.push_back(wall_model_set<Real>(m));
      else walls.push_back(fixed_walls<Real>(m));
    }
    return run_pass<Real, Drag, Integrator>(members, opts, walls, rot, bed, lat);
  }
};

}  // namespace run_detail

template <class Real>
std::vector<RunResult> run_pass_precision(const std::vector<Scene>& members, const RunOptions& o) {
  return run_detail::pick_physics<Real>(run_detail::OnePass{members.front(), members, o});
}

}  // namespace spoutflow
