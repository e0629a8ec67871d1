// scene_setup.cpp: Scene -> kernel parameter structs, and the checks that need the geometry.
#include "scene_setup.hpp"

#include "lattice_gas.hpp"
#include "particle_sort.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace spoutflow {

namespace {
std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string gib(double bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

// The stability map of the spout bed's jet (perf/RESULTS.md 12a; the shear layer of 12b) as
// refusals, where the subgrid model and not the gas's viscosity holds the lattice (tau0 - 1/2
// below the margin the solver asks for without one). Only the measured unstable region is
// refused; between it and the measured stable points the run's field check still guards.
void refuse_unstable_jet(const Scene& s, const LatticeUnits& u, const std::string& where) {
  const LatticeSpec& L = s.lattice;
  if (!L.stability_refusals || L.smagorinsky == 0.0) return;
  if (u.tau - 0.5 >= LatticeUnitsInput{}.min_tau_margin) return;   // the gas's viscosity holds it: not the jet's regime
  const double nozzle_cells = s.geometry.nozzle_diameter / u.dx;
  const std::string regime = "tau - 1/2 = " + fmt(u.tau - 0.5) + ": the subgrid model holds this lattice; ";
  if (L.collision == CollisionKind::trt && L.smagorinsky <= 0.1 && L.mach_limit >= 0.08)
    throw SceneError(where + regime + "with collision = \"trt\" a smagorinsky <= 0.1 was unstable at every point of "
                     "the spout jet measured (24 cells across with 0.05 and 0.1 at mach_limit 0.08 and 0.15, 32 cells "
                     "at 0.08; perf/RESULTS.md 12a): allowed smagorinsky > 0.1 (0.18 was stable at 24-40 cells), or "
                     "lattice.collision = \"regularized\" (stable with 0.1 there)");
  if (L.collision == CollisionKind::regularized && L.smagorinsky < 0.05)
    throw SceneError(where + regime + "with collision = \"regularized\" a smagorinsky below 0.05 blew up or gained "
                     "energy at every point measured (perf/RESULTS.md 12b): allowed smagorinsky >= 0.05 (0.1 and above "
                     "were stable on the spout jet at 24 and 32 cells)");
  if (L.collision == CollisionKind::trt && L.smagorinsky <= 0.18 && L.mach_limit >= 0.08 && nozzle_cells > 8.0 + 1e-9)
    throw SceneError(where + regime + "with collision = \"trt\" the jet through " + fmt(nozzle_cells) +
                     " cells across the nozzle was unstable (stable up to 8: the flagship's 40 cells across; lost at "
                     "9.6, 48 cells across, with smagorinsky 0.18 and mach_limit 0.08; perf/RESULTS.md 11): set "
                     "lattice.collision = \"regularized\" (stable at 48 cells), or lattice.cells_across <= " +
                     fmt(std::floor(8.0 * s.geometry.vessel_diameter / s.geometry.nozzle_diameter + 1e-9)));
}
}  // namespace

SpoutGasParams gas_params(const Scene& s) {
  const auto& g = s.geometry;
  SpoutGasParams p{};
  p.r_tube_in = 0.5 * g.tube_inner_diameter;
  p.r_tube_out = p.r_tube_in + g.tube_wall_thickness;
  p.r_vessel = 0.5 * g.vessel_diameter;
  p.r_nozzle = 0.5 * g.nozzle_diameter;
  p.z_gap = g.tube_gap;
  p.z_top = g.tube_gap + g.tube_length;
  const bool moving = s.gas == GasKind::analytic;
  p.u_spout = moving ? s.spout_velocity : 0.0;
  p.u_annulus = moving ? s.annulus_velocity : 0.0;
  p.u_nozzle = moving ? s.nozzle_velocity : 0.0;
  p.gap_inflow = moving ? s.gap_inflow : 0.0;
  p.fountain_decay = s.fountain_decay;
  return p;
}

InjectionRegion injection_region(const Scene& s) {
  const auto& g = s.geometry;
  const double rp = 0.5 * s.diameter;
  const double ri = 0.5 * g.tube_inner_diameter, ro = ri + g.tube_wall_thickness, rv = 0.5 * g.vessel_diameter;
  InjectionRegion R{};
  const bool default_z = s.region_z_min == 0.0 && s.region_z_max == 0.0;
  // default band: the lower half of the tube length, measured from its bottom rim
  R.z_min = default_z ? g.tube_gap : s.region_z_min;
  R.z_max = default_z ? g.tube_gap + 0.5 * g.tube_length : s.region_z_max;
  switch (s.region) {
    case RegionKind::annulus: R.r_min = ro + rp; R.r_max = rv - rp; break;
    case RegionKind::tube: R.r_min = 0.0; R.r_max = ri - rp; break;
    case RegionKind::cylinder: R.r_min = s.region_r_min; R.r_max = s.region_r_max; break;
  }
  R.diameter = s.diameter;
  for (int k = 0; k < 3; ++k) R.velocity[k] = s.initial_velocity[k];
  return R;
}

bool all_walls_fixed(const Scene& s) {
  for (const WallSpec& w : s.walls)
    if (w.normal != NormalLaw::fixed || w.tangential != TangentialLaw::fixed || w.rough) return false;
  return true;
}

WallModel<double> wall_model(const Scene& s, int wall) {
  const WallSpec& w = s.walls[wall];
  WallModel<double> m{};
  m.normal = w.normal;
  m.tangential = w.tangential;
  m.e_n = w.e_n;
  m.e_t = w.e_t;
  for (std::size_t k = 0; k < w.en_coeffs.size() && k < std::size_t(max_poly); ++k) m.cn[k] = w.en_coeffs[k];
  for (std::size_t k = 0; k < w.et_coeffs.size() && k < std::size_t(max_poly); ++k) m.ct[k] = w.et_coeffs[k];
  m.yield_velocity = w.yield_velocity > 0.0
                         ? w.yield_velocity
                         : thornton_ning_yield_velocity(w.youngs_modulus, w.poisson_ratio, w.wall_youngs_modulus,
                                                        w.wall_poisson_ratio, w.yield_pressure, s.density);
  m.power_a = w.power_a > 0.0 ? w.power_a : w.e_n;
  m.power_b = w.power_b;
  m.friction = w.friction;
  m.beta0 = w.tangential_restitution;
  if (w.rough) {
    m.roughness_sigma = w.roughness_ra > 0.0
                            ? sommerfeld_huber_sigma(w.roughness_ra, w.roughness_rq, w.roughness_rsm, s.diameter)
                            : w.roughness_angle * M_PI / 180.0;
  }
  return m;
}

double check_injection_region(const Scene& s) {
  const SpoutBed<double> bed(s.geometry);
  const InjectionRegion R = injection_region(s);
  const double need = 0.5 * R.diameter * (1.0 + R.clearance);
  constexpr int pilot = injection_pilot_points;
  int ok = 0;
  for (int i = 0; i < pilot; ++i) {
    const CounterRng rng(s.seed, std::uint64_t(i), 0, /*stream: pilot*/ 7);
    const double r = std::sqrt(R.r_min * R.r_min + rng.uniform(0) * (R.r_max * R.r_max - R.r_min * R.r_min));
    const double th = 6.283185307179586 * rng.uniform(1);
    const double z = R.z_min + rng.uniform(2) * (R.z_max - R.z_min);
    if (bed.phi(Vec3<double>{r * std::cos(th), r * std::sin(th), z}) >= need) ++ok;
  }
  if (ok == 0) {
    throw SceneError(s.source + ": injection.region = \"" + to_string(s.region) + "\" (r " + fmt(R.r_min) + ".." +
                     fmt(R.r_max) + " m, z " + fmt(R.z_min) + ".." + fmt(R.z_max) +
                     " m) lies inside walls: no point in it has room for a particle of diameter " + fmt(s.diameter) +
                     " m; move it into the gas (annulus: r between the tube's outer and the vessel radius)");
  }
  return double(ok) / pilot;
}

StatisticsLayout statistics_layout(const Scene& s) {
  StatisticsLayout l;
  const StatisticsSpec& t = s.statistics;
  l.tracking = t.tracking;
  l.profiles = t.profiles;
  l.dt = s.dt;
  l.z0 = s.geometry.tube_gap;
  l.z1 = s.geometry.tube_gap + s.geometry.tube_length;
  l.r_in = 0.5 * s.geometry.tube_inner_diameter;
  l.r_vessel = 0.5 * s.geometry.vessel_diameter;
  l.height = s.geometry.vessel_height;
  l.height_bins = t.height_bins;
  l.radius_bins = t.radius_bins;
  l.radius_bands = t.radius_bands;
  l.conc_r_bins = t.concentration_r_bins;
  l.conc_z_bins = t.concentration_z_bins;
  l.cycle_bins = t.cycle_time_bins;
  l.cycle_max = t.cycle_time_max;
  l.residence_bins = t.residence_time_bins;
  l.residence_max = t.residence_time_max;
  return l;
}

std::uint64_t particle_bytes(const Scene& s) {
  // as the run decides it (pick_walls): Magnus lift, or a wall model that spins
  const bool spin = s.magnus != MagnusKind::none || (!all_walls_fixed(s) && wall_model_set<double>(s).any_rotation());
  const std::uint64_t per = s.precision == Precision::float32 ? ParticleStore<float>::bytes_per_particle(spin)
                                                              : ParticleStore<double>::bytes_per_particle(spin);
  const std::uint64_t sort = s.sort_interval > 0 ? sort_bytes_per_particle : 0;   // the sorter's buffers, for the run
  return (per + RunStatistics<Kokkos::HostSpace>::bytes_per_particle(s.statistics.tracking) + sort) *
         std::uint64_t(s.count);
}

std::uint64_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024ull;
  }
  return 0;   // unknown: no refusal
}

void check_memory(const Scene& s) {
  const std::uint64_t need = particle_bytes(s);
  const std::uint64_t avail = available_memory_bytes();
  // keep a fifth back for the OS, Kokkos and the output buffers
  if (avail > 0 && double(need) > 0.8 * double(avail)) {
    throw ResourceError(s.source + ": particles.count = " + std::to_string(s.count) + " needs " + gib(double(need)) + " (" +
                     std::to_string(need / std::uint64_t(s.count)) + " B/particle, " + to_string(s.precision) +
                     ") but only " + gib(double(avail)) + " are available (limit 80 %: at most " +
                     std::to_string(std::uint64_t(0.8 * double(avail)) / (need / std::uint64_t(s.count))) +
                     " particles); lower particles.count or use run.precision = \"float\"");
  }
}

SceneLatticeSetup scene_lattice_setup(const Scene& s, double copies) {
  const LatticeSpec& L = s.lattice;
  const std::string where = s.source + ": [lattice] (cells_across = " + std::to_string(L.cells_across) +
                            ", mach_limit = " + fmt(L.mach_limit) + ", smagorinsky = " +
                            fmt(L.smagorinsky) + "): ";
  SceneLatticeSetup out;
  LatticeUnitsInput in;
  in.cells_across = int(L.cells_across);
  in.length_across = s.geometry.vessel_diameter;
  in.rho = s.gas_density;
  in.mu = s.gas_viscosity;
  in.u_max = std::max(s.nozzle_velocity, std::abs(s.annulus_velocity));
  in.u_lb_max = L.mach_limit;
  in.smagorinsky = L.smagorinsky;
  in.ref_length = s.geometry.nozzle_diameter;
  if (!(in.u_max > 0.0))
    throw SceneError(where + "gas.nozzle_velocity and gas.annulus_velocity are both 0: the lattice gas needs an inlet");
  // The lattice step divides the particle step, so transient coupling advances whole lattice steps.
  const double dx = s.geometry.vessel_diameter / double(L.cells_across);
  const double dt_mach = L.mach_limit * dx / in.u_max;
  out.substeps = int(std::ceil(s.dt / dt_mach - 1e-9));
  in.dt = s.dt / out.substeps;
  try {
    out.units = make_lattice_units(in);
  } catch (const LatticeSetupError& e) {
    std::string why = e.what();
    if (e.refine_to_dx > 0.0) {
      const double across = std::ceil(s.geometry.vessel_diameter / e.refine_to_dx);
      why += ": lattice.cells_across >= " + fmt(across);
      if (across > double(max_cells_across))
        why += ", beyond the key's limit of " + std::to_string(max_cells_across) + ": set lattice.smagorinsky > 0";
    }
    throw SceneError(where + why);
  }
  out.box = LatticeBox::around(s.geometry, out.units.dx);
  // The solver indexes cells in 32 bits (build_lattice_geometry refuses more): a limit of the
  // input, not of this machine, so it is refused as bad input before the memory is judged.
  auto cells_of = [&s](std::int64_t across) {
    const LatticeBox b = LatticeBox::around(s.geometry, s.geometry.vessel_diameter / double(across));
    return double(b.n[0]) * double(b.n[1]) * double(b.n[2]);
  };
  if (cells_of(L.cells_across) >= 2147483647.0) {
    std::int64_t most = L.cells_across;
    while (most > 4 && cells_of(most) >= 2147483647.0) --most;
    throw SceneError(where + "the lattice (" + std::to_string(out.box.n[0]) + "x" + std::to_string(out.box.n[1]) + "x" +
                     std::to_string(out.box.n[2]) + " cells) has more than 2^31 - 1 cells, which the solver cannot "
                     "index: lattice.cells_across <= " + std::to_string(most) + " for this vessel");
  }
  out.inlet.nozzle_radius = 0.5 * s.geometry.nozzle_diameter;
  out.inlet.nozzle_velocity = s.nozzle_velocity;
  out.inlet.fluidizing_velocity = s.annulus_velocity;
  // each inlet delivers its velocity x nominal area (the discrete areas differ; lattice_geometry.hpp)
  const bool cone = s.geometry.cone_bottom_diameter > 0.0 && s.geometry.cone_height > 0.0;
  out.inlet.distributor_radius = 0.5 * (cone ? s.geometry.cone_bottom_diameter : s.geometry.vessel_diameter);
  const double cells = double(out.box.n[0]) * out.box.n[1] * out.box.n[2];
  const double per_cell = (s.precision == Precision::float32 ? LatticeSolver<float>::bytes_per_cell() + 12.0
                                                             : LatticeSolver<double>::bytes_per_cell() + 24.0) +
                          (L.coupling == Coupling::two_way ? 24.0 : 0.0);
  const std::uint64_t avail = available_memory_bytes();
  if (avail > 0 && copies * cells * per_cell + double(particle_bytes(s)) > 0.8 * double(avail))
    throw ResourceError(where + "the lattice (" + std::to_string(out.box.n[0]) + "x" + std::to_string(out.box.n[1]) + "x" +
                        std::to_string(out.box.n[2]) + " cells, " + gib(cells * per_cell) +
                        (copies != 1.0 ? " each, held " + fmt(copies) + " times on this node" : std::string()) +
                        ") and the particles do not fit in 80 % of the " + gib(double(avail)) +
                        " available: lower lattice.cells_across");
  // after the limits of the index and of the machine, which no choice of operator lifts
  refuse_unstable_jet(s, out.units, where);
  return out;
}

void check_lattice(const Scene& s, double copies) {
  if (s.gas == GasKind::lattice) scene_lattice_setup(s, copies);
}

double check_runnable(const Scene& s) {
  validate_scene(s);
  const double free = check_injection_region(s);
  check_memory(s);
  check_lattice(s);   // an unstable or oversized lattice
  return free;
}

}  // namespace spoutflow
