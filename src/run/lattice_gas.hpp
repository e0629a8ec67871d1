// lattice_gas.hpp: the lattice gas of a scene (gas.model = "lattice", [lattice]): units, geometry
// and solver from the scene, the spin-up to a statistically steady field, the sampler particles
// read (refreshed after each lattice advance in transient and two-way coupling), the saved field
// (gas_field.h5, reusable), and the two-way drag deposit.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "collective_failure.hpp"
#include "communicator.hpp"
#include "field_average.hpp"
#include "gas_lattice.hpp"
#include "lattice_coupling.hpp"
#include "lattice_geometry.hpp"
#include "lattice_slabs.hpp"
#include "lattice_solver.hpp"
#include "lattice_units.hpp"
#include "lattice_zone_means.hpp"
#include "particle_store.hpp"
#include "progress.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "snapshot.hpp"

namespace spoutflow {

// The scene's lattice units (lattice dt divides the particle dt: `substeps` lattice steps per
// particle step), box and inlets. Throws SceneError naming the [lattice] keys and the remedy.
struct SceneLatticeSetup {
  LatticeUnits units;
  int substeps = 1;
  LatticeBox box;
  LatticeInlet inlet;
};
SceneLatticeSetup scene_lattice_setup(const Scene& s, double copies = 1.0);   // copies: see check_lattice

template <class Real, class Interp, class Exec = Kokkos::DefaultExecutionSpace>
struct SceneLattice {
  using Mem = typename Exec::memory_space;
  SceneLatticeSetup setup;
  std::optional<LatticeSolver<Real, Exec>> solver;   // empty when the field was read from a file
  GasLattice<Real, Interp, Mem> gas;                 // what the particles read, m/s
  Kokkos::View<std::uint8_t*, Mem> flags;
  LatticeDims dims;
  double origin[3] = {0, 0, 0};
  std::optional<LatticeForceDeposit<Real, Mem>> deposit;   // two-way coupling
  LatticeZoneMeans<Mem> zone_means;                  // which zone's gas each cell is in
  GasReport report;
  // On several ranks with a gas that changes during the run: this rank's z slab of the lattice
  // (lattice_slabs.hpp), stepped instead of the whole; `solver` then holds the velocity the
  // particles read (gathered after every advance) and, assembled before each, the checkpoints'.
  std::optional<LatticeSolver<Real, Exec>> slab;

  // The gas advances n lattice steps (transient and two-way coupling); the sampler follows.
  void advance(long long n, const Communicator& ranks) {
    if (slab) {
      inside_collectives(ranks, [&] {
        slab->step(n);
        assemble_slabs(*slab, *solver, ranks, SlabParts::velocity);
      }, agreed_by_slabs);
    } else {
      solver->step(n);
    }
    refresh(false);
  }
  // The force density in `solver` (the summed two-way deposit) to the slab that steps.
  void share_force() {
    if (slab) share_force_with_slab(*solver, *slab);
  }
  // The whole lattice's state in `solver`, before a checkpoint saves it (collective).
  void assemble(const Communicator& ranks) {
    if (slab) inside_collectives(ranks, [&] { assemble_slabs(*slab, *solver, ranks); }, agreed_by_slabs);
  }
  // The failures the slabs meet on every rank together: the field check (reduced over the slabs)
  // and the setup's refusals (the same on every rank, or decided after the inlet areas' sum).
  static bool agreed_by_slabs(const std::exception& e) {
    return dynamic_cast<const LatticeFieldError*>(&e) != nullptr || dynamic_cast<const LatticeSetupError*>(&e) != nullptr;
  }

  // Gas u_z over each zone's gas cells of the field the particles read, m/s.
  std::array<double, num_zones> zone_uz() const {
    return zone_means(Exec(), gas.vel, setup.units.velocity_to_physical());   // |u| < 1 in lattice units
  }

  // Copies the solver's current (or averaged) velocity into the sampler, in m/s.
  void refresh(bool averaged) {
    const auto vel = gas.vel;
    const auto fl = flags;
    const auto u = averaged ? solver->u_avg : solver->u;
    const Real scale = Real(setup.units.velocity_to_physical());
    Kokkos::parallel_for(
        "spoutflow::lattice::refresh_sampler", Kokkos::RangePolicy<Exec>(solver->exec(), 0, int(dims.ncell())),
        KOKKOS_LAMBDA(const int c) {
          const bool fluid = fl(c) != lattice_solid;
          for (int d = 0; d < 3; ++d) vel(c, d) = fluid ? u(c, d) * scale : Real(0);
        });
    Kokkos::fence();
  }

  // The sampler's field as an HDF5 gas frame (x fastest, like the lattice's own index).
  GasFrame frame(std::int64_t step, double time) const {
    GasFrame f;
    f.step = step;
    f.time = time;
    f.nx = dims.nx;
    f.ny = dims.ny;
    f.nz = dims.nz;
    f.dx = setup.units.dx;
    f.origin = {origin[0], origin[1], origin[2]};
    f.average = report.average;
    const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), gas.vel);
    const auto fl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flags);
    const std::size_t n = std::size_t(dims.ncell());
    f.ux.resize(n);
    f.uy.resize(n);
    f.uz.resize(n);
    f.solid.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      f.ux[c] = double(v(c, 0));
      f.uy[c] = double(v(c, 1));
      f.uz[c] = double(v(c, 2));
      f.solid[c] = fl(c) == lattice_solid ? 1 : 0;
    }
    return f;
  }
};

// Builds the lattice of a scene and its sampler (zero velocity until spin_up() or a field file).
template <class Real, class Interp, class Exec = Kokkos::DefaultExecutionSpace>
SceneLattice<Real, Interp, Exec> make_scene_lattice(const Scene& s) {
  using Mem = typename Exec::memory_space;
  SceneLattice<Real, Interp, Exec> L;
  L.setup = scene_lattice_setup(s);
  const SpoutBed<double> bed(s.geometry);
  const LatticeGeometry<Real, Mem> geom =
      build_lattice_geometry<Real, Mem>(bed, L.setup.box, L.setup.inlet, L.setup.units.velocity_to_lattice());
  L.flags = geom.flags;
  L.dims = geom.dims;
  for (int a = 0; a < 3; ++a) L.origin[a] = geom.origin[a];
  LatticeOptions opt;
  opt.interpolated_bounce_back = s.lattice.bounce_back == BounceBack::interpolated;
  opt.collision = s.lattice.collision == CollisionKind::regularized ? LatticeCollision::regularized : LatticeCollision::trt;
  L.solver.emplace(geom, L.setup.units, opt);
  L.zone_means = make_lattice_zone_means<Mem>(bed, geom.dims, geom.origin, geom.dx, geom.flags);
  // the draft-tube wall is thinner than a cell: no stencil reaches across it (lattice_stencil.hpp)
  const auto occ = TubeOcclusion<Real>::of(bed, geom.dx);
  L.gas = make_gas_lattice<Interp>(L.solver->exec(), geom.dims, geom.origin, geom.dx, geom.flags, L.solver->u,
                                   L.setup.units.velocity_to_physical(), occ);
  if (s.lattice.coupling == Coupling::two_way) {
    L.deposit.emplace(make_force_deposit<Real>(geom.dims, geom.origin, geom.dx, geom.flags,
                                               L.setup.units.point_force_to_lattice(), occ));
    L.solver->set_forcing(true);
  }
  GasReport& r = L.report;
  r.lattice = true;
  r.coupling = to_string(s.lattice.coupling);
  r.collision = to_string(s.lattice.collision);
  r.nx = geom.dims.nx;
  r.ny = geom.dims.ny;
  r.nz = geom.dims.nz;
  r.fluid_cells = geom.n_fluid;
  r.dx = L.setup.units.dx;
  r.dt = L.setup.units.dt;
  r.tau = L.setup.units.tau;
  r.nu_lb = L.setup.units.nu_lb;
  r.mach = L.setup.units.mach;
  r.u_lb = L.setup.units.u_lb_max;
  r.mach_limit = s.lattice.mach_limit;
  r.reynolds = L.setup.units.reynolds;
  r.substeps = L.setup.substeps;
  r.nozzle_flow_specified = geom.inflow.nozzle_specified;
  r.nozzle_flow_delivered = geom.inflow.nozzle_delivered;
  r.nozzle_scale = geom.inflow.nozzle_scale;
  r.distributor_flow_specified = geom.inflow.distributor_specified;
  r.distributor_flow_delivered = geom.inflow.distributor_delivered;
  r.distributor_scale = geom.inflow.distributor_scale;
  return L;
}

// The frozen field's averaging window (run_window, field_average.hpp): lattice.average_time,
// then, with a tolerance, a quarter of it more at a time until every zone's gas u_z meets it, or
// until average_time_max; a window still drifting by more than the tolerance starts again. A
// sample every `every` lattice steps; returns the steps after the spin-up.
template <class Real, class Exec, class Mem>
long long average_field(LatticeSolver<Real, Exec>& sol, const LatticeZoneMeans<Mem>& zone_means, const Scene& s,
                        GasReport& report, AverageProgress& progress, long long every = 5) {
  const double dt = sol.units().dt;
  const WindowRule rule =
      WindowRule::of(s.lattice.average_time, s.lattice.average_time_max, s.lattice.average_tolerance, dt, every);
  const double scale = sol.units().velocity_to_physical();
  auto advance = [&](long long n, ZoneGasSeries& series) {
    for (long long k = 0; k < n; k += every) {
      sol.add_average_sample(std::min(every, n - k));
      std::array<double, num_zones> m = zone_means(sol.exec(), sol.u, 1.0);
      for (double& v : m) v *= scale;
      series.add(m);
    }
  };
  auto restart = [&] { sol.start_average(); };   // the given-up window leaves the mean
  auto show = [&](const GasAverage& a, double gas_time, bool restarting) { progress.update(a, gas_time, restarting); };
  long long used = 0;
  sol.start_average();
  report.average = run_window(rule, every, dt, advance, restart, show, used);
  sol.finish_average();
  return used;
}

// Spin-up of one solver (the whole lattice, or this rank's slab of it): run to the steady
// tolerance or spinup_time, then (frozen) average (average_field). Fills the report's step counts.
template <class Real, class Exec, class Mem>
void spin_up_solver(LatticeSolver<Real, Exec>& sol, const LatticeZoneMeans<Mem>& zone_means, const Scene& s,
                    GasReport& report, bool quiet) {
  const double dt = sol.units().dt;
  const long long spin = std::llround(s.lattice.spinup_time / dt);
  const bool average = s.lattice.coupling == Coupling::frozen && std::llround(s.lattice.average_time / dt) > 0;
  if (spin > 0) {
    // In chunks of whole check intervals, for the progress lines: the same checks, the same steps.
    constexpr long long check = 100, chunk = 20 * check;
    SpinupProgress lines(quiet, s.lattice.spinup_time, s.lattice.steady_tolerance);
    LatticeSteadyResult st;
    while (st.steps < spin && !st.converged) {
      const LatticeSteadyResult part =
          sol.run_to_steady(check, s.lattice.steady_tolerance, std::min(chunk, spin - st.steps));
      st.steps += part.steps;
      st.converged = part.converged;
      st.residual = part.residual;
      lines.update(double(st.steps) * dt, st.residual);
    }
    report.spinup_steps = st.steps;
    report.converged = st.converged;
    report.residual = st.residual;
  }
  AverageProgress progress(quiet, s.lattice.average_tolerance);
  report.average_steps = average ? average_field(sol, zone_means, s, report, progress) : 0;
}

// Whether the lattice runs on z slabs over the ranks: several ranks, and a plane for each.
template <class Real, class Interp, class Exec>
bool on_slabs(const SceneLattice<Real, Interp, Exec>& L, const Communicator& ranks) {
  return ranks.size() > 1 && L.dims.nz >= ranks.size();
}

// The cells per rank of the slabs (the summary's load balance).
template <class Real, class Exec>
void report_slab_cells(GasReport& r, const LatticeSolver<Real, Exec>& slab, const Communicator& ranks) {
  const std::int64_t cells = std::int64_t(slab.geom.slab.count) * slab.geom.dims.nx * slab.geom.dims.ny;
  r.slab_cells_max = ranks.max(cells);
  r.slab_cells_min = -ranks.max(-cells);
}

// This rank's z slab of the scene's lattice (lattice_slab.hpp) with the whole solver's options
// and forcing, its halo exchange and its reductions over the ranks (collective: every rank builds
// its slab together, the inlet areas summed over them).
template <class Real, class Interp, class Exec>
LatticeSolver<Real, Exec> make_slab_solver(const SceneLattice<Real, Interp, Exec>& L, const Scene& s,
                                           const Communicator& ranks) {
  using Mem = typename Exec::memory_space;
  const SpoutBed<double> bed(s.geometry);
  const LatticeBox& box = L.setup.box;
  const LatticeSlab slab = LatticeSlab::of(box.n[2], box.periodic[2], ranks.rank(), ranks.size());
  const SlabReduce reduce = slab_reduce(ranks);
  const LatticeGeometry<Real, Mem> geom =
      build_lattice_slab<Real, Mem>(bed, box, L.setup.inlet, L.setup.units.velocity_to_lattice(), slab, reduce);
  LatticeSolver<Real, Exec> sol(geom, L.setup.units, L.solver->options());
  sol.set_forcing(L.solver->forcing());   // (the force is zero until the particles deposit)
  sol.set_halo_exchange(SlabHaloExchange<Real, Exec>(ranks, geom.dims, slab, sol.exec()));
  sol.set_slab_reduce(reduce);
  return sol;
}

// The spin-up on z slabs, one per rank (lattice_slabs.hpp), assembled into the whole solver on
// every rank at the end: the same field, bit for bit, as one process computes. A gas that changes
// during the run keeps stepping on the slabs (L.slab). Returns the seconds from the slab's first
// step to the assembled field (its geometry aside, as in one process).
template <class Real, class Interp, class Exec>
double spin_up_on_slabs(SceneLattice<Real, Interp, Exec>& L, const Scene& s, bool quiet, const Communicator& ranks) {
  using Mem = typename Exec::memory_space;
  LatticeSolver<Real, Exec> sol = make_slab_solver(L, s, ranks);
  const LatticeSlab& slab = sol.geom.slab;
  const LatticeZoneMeans<Mem> zm = make_lattice_zone_means<Mem>(SpoutBed<double>(s.geometry), sol.geom.dims,
                                                                L.setup.box.origin, sol.geom.dx, sol.geom.flags, &slab,
                                                                slab_reduce(ranks));
  const std::int64_t sent = ranks.bytes_sent();
  Kokkos::Timer timer;
  spin_up_solver(sol, zm, s, L.report, quiet);
  GasReport& r = L.report;
  const std::int64_t steps = std::max<std::int64_t>(1, r.spinup_steps + r.average_steps);
  r.slab_bytes_per_step = double(ranks.sum(ranks.bytes_sent() - sent)) / double(steps);   // the assembly aside
  assemble_slabs(sol, *L.solver, ranks);
  const double seconds = timer.seconds();
  report_slab_cells(L.report, sol, ranks);
  if (s.lattice.coupling != Coupling::frozen) L.slab.emplace(std::move(sol));
  return seconds;
}

// A restarted run on several ranks whose gas changes: the slabs again, from the whole lattice
// the checkpoint gave every rank.
template <class Real, class Interp, class Exec>
void resume_slabs(SceneLattice<Real, Interp, Exec>& L, const Scene& s, const Communicator& ranks) {
  if (s.lattice.coupling == Coupling::frozen || !on_slabs(L, ranks)) return;
  inside_collectives(ranks, [&] {
    L.slab.emplace(make_slab_solver(L, s, ranks));
    scatter_to_slab(*L.solver, *L.slab);
    report_slab_cells(L.report, *L.slab, ranks);
  }, SceneLattice<Real, Interp, Exec>::agreed_by_slabs);
}

// Spin-up of the scene's gas (on slabs over the ranks when there are several and the lattice
// has a plane for each). Throws SceneError when the field fails its check (non-finite, Mach,
// density) on the way.
template <class Real, class Interp, class Exec>
void spin_up(SceneLattice<Real, Interp, Exec>& L, const Scene& s, bool quiet, const Communicator& ranks) {
  const bool average = s.lattice.coupling == Coupling::frozen && std::llround(s.lattice.average_time / L.setup.units.dt) > 0;
  try {
    if (on_slabs(L, ranks)) {
      inside_collectives(ranks, [&] { L.report.spinup_seconds = spin_up_on_slabs(L, s, quiet, ranks); },
                         SceneLattice<Real, Interp, Exec>::agreed_by_slabs);
    } else {
      Kokkos::Timer timer;
      spin_up_solver(*L.solver, L.zone_means, s, L.report, quiet);
      L.report.spinup_seconds = timer.seconds();
    }
  } catch (const std::exception& e) {
    throw SceneError(s.source + ": [lattice] the gas field failed during spin-up: " + e.what() +
                     " (lower lattice.mach_limit, raise lattice.smagorinsky or refine lattice.cells_across)");
  }
  const double updates = double(L.report.spinup_steps + L.report.average_steps) * double(L.dims.ncell());
  L.report.mlups = L.report.spinup_seconds > 0 ? updates / L.report.spinup_seconds * 1e-6 : 0.0;
  L.refresh(average);
}

// A frozen field read from gas_field.h5 instead of solved; refused when it is not this lattice.
template <class Real, class Interp, class Exec>
void load_field(SceneLattice<Real, Interp, Exec>& L, const Scene& s) {
  const GasFrame f = read_gas_frame(s.lattice.field_file);
  const bool same = f.nx == L.dims.nx && f.ny == L.dims.ny && f.nz == L.dims.nz &&
                    std::abs(f.dx - L.setup.units.dx) <= 1e-12 * L.setup.units.dx;
  if (!same)
    throw SceneError(s.source + ": lattice.field_file = \"" + s.lattice.field_file + "\": a " + std::to_string(f.nx) +
                     "x" + std::to_string(f.ny) + "x" + std::to_string(f.nz) + " field with dx = " + std::to_string(f.dx) +
                     " m, but this scene's lattice is " + std::to_string(L.dims.nx) + "x" + std::to_string(L.dims.ny) +
                     "x" + std::to_string(L.dims.nz) + " with dx = " + std::to_string(L.setup.units.dx) +
                     " m: use the scene that wrote it (lattice.cells_across, geometry) or remove field_file");
  auto h = Kokkos::create_mirror_view(L.gas.vel);
  for (std::size_t c = 0; c < f.ux.size(); ++c) {
    h(c, 0) = Real(f.ux[c]);
    h(c, 1) = Real(f.uy[c]);
    h(c, 2) = Real(f.uz[c]);
  }
  Kokkos::deep_copy(L.gas.vel, h);
  L.report.field_from = s.lattice.field_file;
  L.report.average = f.average;
}

}  // namespace spoutflow
