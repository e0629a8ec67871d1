// lattice_solver.hpp: the gas lattice driver — owns populations (A/B), macroscopic fields, the
// force density and the averaged velocity; steps the bulk kernel and the sparse boundary pass;
// runs to a (statistically) steady state or time-averages; checks the field.
//
// Public state (for I/O, checkpoints and coupling; all lattice units, device Views):
//   geom            LatticeGeometry: flags (ncell), wall links (nb, 19)
//   f, f_next       populations (ncell, 19), LayoutLeft; f holds the current (post-collision) state
//   rho (ncell)     density; u (ncell, 3) velocity (Guo-shifted), 0 in solid cells
//   force (ncell,3) force density read by the step when forcing is on (set_forcing(true))
//   u_avg (ncell,3) time-averaged velocity from average()
// A restart needs f, steps() and the options; rho and u are recomputed by the next step except
// the outlet's u, which is read from u: save u too for a bit-identical restart.
// On a slab of the lattice (geom.slab split, lattice_slab.hpp) the arrays are the slab's, with
// its halo planes; the owner sets the halo exchange (run before every step) and the reduction
// over slabs (the field check and the steady residual), so the solver itself stays MPI-free.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "lattice_d3q19.hpp"
#include "lattice_geometry.hpp"
#include "lattice_regularized.hpp"
#include "lattice_slab.hpp"
#include "lattice_units.hpp"

namespace spoutflow {

// The collision operator: TRT (lattice_d3q19.hpp) or recursive-regularised (lattice_regularized.hpp).
enum class LatticeCollision { trt, regularized };

struct LatticeOptions {
  LatticeCollision collision = LatticeCollision::trt;
  double lambda = 3.0 / 16.0;          // TRT magic parameter; <= 0: BGK
  double omega_minus_min = 1.0;        // floor on TRT's omega- (lattice_d3q19.hpp); 0: pure TRT
  bool interpolated_bounce_back = true;
  double outlet_density = 1.0;         // lattice density at the pressure outlet
  long long inlet_ramp_steps = 0;      // inlet velocity ramps linearly from 0 over these steps
  LatticeFieldLimits limits;           // used by check() and by run_to_steady()/average()
};

struct LatticeSteadyResult {
  bool converged = false;
  long long steps = 0;                 // steps taken by this call
  double residual = 0;                 // last max|u - u_prev| / max|u| over a check interval
};

template <class Real, class Exec = Kokkos::DefaultExecutionSpace>
class LatticeSolver {
 public:
  using execution_space = Exec;
  using memory_space = typename Exec::memory_space;
  using Pop = PopulationView<Real, memory_space>;
  using Vec = CellVectorView<Real, memory_space>;

  LatticeGeometry<Real, memory_space> geom;
  Pop f, f_next;
  Kokkos::View<Real*, memory_space> rho;
  Vec u, force, u_avg;

  LatticeSolver(const LatticeGeometry<Real, memory_space>& g, const LatticeUnits& units, const LatticeOptions& opt = {},
                const Exec& exec = Exec())
      : geom(g), units_(units), opt_(opt), exec_(exec) {
    // A geometry not built by build_lattice_slab (its default slab is one plane) is the whole lattice.
    if (geom.slab.local_nz() != g.dims.nz) geom.slab = LatticeSlab::whole(g.dims.nz, g.periodic[2]);
    const int n = int(g.dims.ncell());
    f = Pop("spoutflow::lattice::f", n, d3q19::Q);
    f_next = Pop("spoutflow::lattice::f_next", n, d3q19::Q);
    rho = Kokkos::View<Real*, memory_space>("spoutflow::lattice::rho", n);
    u = Vec("spoutflow::lattice::u", n, 3);
    force = Vec("spoutflow::lattice::force", n, 3);
    u_avg = Vec("spoutflow::lattice::u_avg", n, 3);
    params_ = make_trt_params<Real>(units.tau, opt.lambda, units.smagorinsky, opt.omega_minus_min);
    Kokkos::deep_copy(rho, Real(1));
    set_equilibrium();
  }

  // Populations at equilibrium with the current rho and u (fluid cells); solid cells at rest, u = 0.
  void set_equilibrium() {
    const auto fl = geom.flags;
    const auto ff = f, fn = f_next;
    const auto r = rho;
    const auto uu = u;
    auto kernel = KOKKOS_LAMBDA(const int c) {
      const bool fluid = fl(c) != lattice_solid;
      if (!fluid) { r(c) = Real(1); uu(c, 0) = uu(c, 1) = uu(c, 2) = Real(0); }
      for (int q = 0; q < d3q19::Q; ++q) {
        const Real e = equilibrium<Real>(q, r(c), uu(c, 0), uu(c, 1), uu(c, 2));
        ff(c, q) = e;
        fn(c, q) = e;
      }
    };
    Kokkos::parallel_for("spoutflow::lattice::set_equilibrium",
                         Kokkos::RangePolicy<Exec>(exec_, 0, int(geom.dims.ncell())), kernel);
    exec_.fence();
  }
  // Uniform state (lattice units) everywhere in the fluid.
  void set_uniform(double rho0, double ux, double uy, double uz) {
    Kokkos::deep_copy(rho, Real(rho0));
    const auto uu = u;
    auto kernel = KOKKOS_LAMBDA(const int c) {
      uu(c, 0) = Real(ux);
      uu(c, 1) = Real(uy);
      uu(c, 2) = Real(uz);
    };
    Kokkos::parallel_for("spoutflow::lattice::set_uniform", Kokkos::RangePolicy<Exec>(exec_, 0, int(geom.dims.ncell())),
                         kernel);
    set_equilibrium();
  }

  // A slab's halo exchange (fills the halo planes of the given populations from the neighbours)
  // and its reduction over the slabs; unset on the whole lattice.
  void set_halo_exchange(std::function<void(const Pop&)> exchange) { halo_exchange_ = std::move(exchange); }
  void set_slab_reduce(const SlabReduce& reduce) { reduce_ = reduce; }

  // Forcing on: the step reads `force` (lattice force density, see LatticeForceDeposit).
  void set_forcing(bool on) { forcing_ = on; }
  bool forcing() const { return forcing_; }

  void step(long long n = 1) {
    for (long long s = 0; s < n; ++s) {
      const Real ramp = opt_.inlet_ramp_steps > 0
                            ? Real(std::fmin(1.0, double(steps_ + 1) / double(opt_.inlet_ramp_steps)))
                            : Real(1);
      const Real rout = Real(opt_.outlet_density);
      if (halo_exchange_) halo_exchange_(f);
      if (opt_.collision == LatticeCollision::regularized) launch_any<CollisionRegularized>(ramp, rout);
      else launch_any<CollisionTrt>(ramp, rout);
      std::swap(f, f_next);
      ++steps_;
    }
    exec_.fence();
  }

  // Steps until max|u - u_prev| / max|u| over `check_interval` steps is below `tol` (max norms:
  // order-independent reductions, so the stop step is the same on any thread count), or
  // `max_steps`. The field is checked at every check (throws LatticeFieldError).
  LatticeSteadyResult run_to_steady(long long check_interval, double tol, long long max_steps) {
    LatticeSteadyResult res;
    Vec prev("spoutflow::lattice::u_prev", u.extent(0), 3);
    Kokkos::deep_copy(prev, u);
    while (res.steps < max_steps) {
      const long long n = std::min(check_interval, max_steps - res.steps);
      step(n);
      res.steps += n;
      check();
      res.residual = relative_change(prev);
      Kokkos::deep_copy(prev, u);
      if (res.residual < tol) { res.converged = true; break; }
    }
    return res;
  }

  // u_avg = mean of u over `steps` steps, sampled every `every` steps (field checked per sample).
  void average(long long steps, long long every = 1) {
    start_average();
    for (long long s = 0; s < steps; s += every) add_average_sample(std::min(every, steps - s));
    finish_average();
  }
  // The same in parts, for a window whose length is decided on the way (spin_up in
  // src/run/lattice_gas.hpp): u_avg holds the running sum until finish_average() divides it.
  // (No callback parameter: nvcc rejects a device lambda inside a function templated on a
  // host lambda's type.)
  void start_average() {
    Kokkos::deep_copy(u_avg, Real(0));
    average_samples_ = 0;
  }
  // Steps `steps`, checks the field and adds u to the sum (u is then the sample).
  void add_average_sample(long long steps) {
    step(steps);
    check();
    const auto ua = u_avg;
    const auto uu = u;
    auto acc = KOKKOS_LAMBDA(const int c) {
      for (int d = 0; d < 3; ++d) ua(c, d) += uu(c, d);
    };
    Kokkos::parallel_for("spoutflow::lattice::average_accumulate", Kokkos::RangePolicy<Exec>(exec_, 0, int(u.extent(0))),
                         acc);
    ++average_samples_;
  }
  void finish_average() {
    const auto ua = u_avg;
    const Real inv = average_samples_ > 0 ? Real(1) / Real(average_samples_) : Real(0);
    auto scale = KOKKOS_LAMBDA(const int c) {
      for (int d = 0; d < 3; ++d) ua(c, d) *= inv;
    };
    Kokkos::parallel_for("spoutflow::lattice::average_scale", Kokkos::RangePolicy<Exec>(exec_, 0, int(u.extent(0))),
                         scale);
    exec_.fence();
  }

  // The field check over the owned cells of every slab (the same verdict on every slab).
  LatticeFieldStats check() const {
    const Kokkos::View<const std::uint8_t*, memory_space> fl = geom.flags;
    LatticeFieldStats st = lattice_field_stats<Real>(exec_, fl, rho, u, owned_begin(), owned_end());
    double m[2] = {st.max_mach, st.max_density_deviation};
    std::int64_t bad = st.nonfinite;
    reduce_.max_in_place(m, 2);
    reduce_.sum_in_place(&bad, 1);
    st.max_mach = m[0];
    st.max_density_deviation = m[1];
    st.nonfinite = bad;
    return check_lattice_field(st, steps_, opt_.limits);
  }
  // The owned cells (all but a slab's halo planes).
  int owned_begin() const { return int(geom.slab.owned_begin(std::int64_t(geom.dims.nx) * geom.dims.ny)); }
  int owned_end() const { return int(geom.slab.owned_end(std::int64_t(geom.dims.nx) * geom.dims.ny)); }

  // max|u - prev| / max|u| over the fluid cells (of every slab).
  double relative_change(const Vec& prev) const {
    const auto fl = geom.flags;
    const auto uu = u;
    double dmax = 0, umax = 0;
    auto kd = KOKKOS_LAMBDA(const int c, double& m) {
      if (fl(c) == lattice_solid) return;
      for (int d = 0; d < 3; ++d) {
        const double v = kmath::abs(double(uu(c, d)) - double(prev(c, d)));
        if (v > m) m = v;
      }
    };
    auto ku = KOKKOS_LAMBDA(const int c, double& m) {
      if (fl(c) == lattice_solid) return;
      for (int d = 0; d < 3; ++d) {
        const double v = kmath::abs(double(uu(c, d)));
        if (v > m) m = v;
      }
    };
    const int lo = owned_begin(), hi = owned_end();
    Kokkos::parallel_reduce("spoutflow::lattice::residual_du", Kokkos::RangePolicy<Exec>(exec_, lo, hi), kd,
                            Kokkos::Max<double>(dmax));
    Kokkos::parallel_reduce("spoutflow::lattice::residual_u", Kokkos::RangePolicy<Exec>(exec_, lo, hi), ku,
                            Kokkos::Max<double>(umax));
    double m[2] = {dmax, umax};
    reduce_.max_in_place(m, 2);
    return m[1] > 0 ? m[0] / m[1] : m[0];
  }

  // Host copies (lattice units).
  typename Vec::host_mirror_type host_velocity() const {
    auto h = Kokkos::create_mirror_view(u);
    Kokkos::deep_copy(h, u);
    return h;
  }
  typename Pop::host_mirror_type host_populations() const {
    auto h = Kokkos::create_mirror_view(f);
    Kokkos::deep_copy(h, f);
    return h;
  }

  long long steps() const { return steps_; }
  void set_steps(long long s) { steps_ = s; }   // restart
  const LatticeUnits& units() const { return units_; }
  const LatticeOptions& options() const { return opt_; }
  const TrtParams<Real>& trt() const { return params_; }
  const Exec& exec() const { return exec_; }

  // Bytes per cell of the solver's arrays (2 x 19 populations, rho, u, force, u_avg, flag) and
  // moved per bulk cell update (19 reads + 19 writes, flag, rho + u writes, force when on).
  static double bytes_per_cell() { return (2.0 * d3q19::Q + 1.0 + 9.0) * sizeof(Real) + 1.0; }
  static double bytes_per_update(bool with_force) { return (2.0 * d3q19::Q + 4.0 + (with_force ? 3.0 : 0.0)) * sizeof(Real) + 1.0; }

  // One step's two kernels (public: nvcc rejects a device lambda in a private member function).
  template <class Op, bool Force, bool Smag>
  void launch(Real ramp, Real rho_out) {
    const Kokkos::View<const std::uint8_t*, memory_space> fl = geom.flags;
    stream_collide_bulk<Real, Force, Smag, Op>(exec_, geom.dims, fl, f, f_next, rho, u, force, params_,
                                               geom.slab.global_shift(std::int64_t(geom.dims.nx) * geom.dims.ny));
    stream_collide_boundary<Real, Force, Smag, Op>(exec_, geom, f, f_next, rho, u, force, params_,
                                                   opt_.interpolated_bounce_back, ramp, rho_out);
  }
  // The kernels' compile-time switches from this run's forcing and subgrid model.
  template <class Op>
  void launch_any(Real ramp, Real rho_out) {
    const bool smag = params_.smag > Real(0);
    if (forcing_ && smag) launch<Op, true, true>(ramp, rho_out);
    else if (forcing_) launch<Op, true, false>(ramp, rho_out);
    else if (smag) launch<Op, false, true>(ramp, rho_out);
    else launch<Op, false, false>(ramp, rho_out);
  }

 private:
  LatticeUnits units_;
  LatticeOptions opt_;
  Exec exec_;
  TrtParams<Real> params_;
  bool forcing_ = false;
  long long steps_ = 0;
  std::function<void(const Pop&)> halo_exchange_;
  SlabReduce reduce_;
  long long average_samples_ = 0;
};

}  // namespace spoutflow
