// test_lift.cpp: Saffman-Mei shear lift. The engine's particle, one short step in a linear
// shear flow, against Saffman's (1965) force written here in his own form (6.46 mu a^2 U
// sqrt(G / nu), a the radius) times Mei's (1992) finite-Re_p factor; the lattice's vorticity
// against a field whose curl is known; and the scene keys that turn it on or refuse it.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "gas_lattice.hpp"
#include "lift_forces.hpp"
#include "push_harness.hpp"
#include "scene.hpp"
#include "scene_harness.hpp"
#include "simulation.hpp"

using namespace spoutflow;
using namespace spoutflow::test;

namespace {

constexpr double rho_air = 1.205, mu_air = 1.81e-5, rho_glass = 2500.0;

// u = (G (z - z0), 0, 0): curl u = (0, G, 0).
struct ShearGas {
  double shear, z0;
  KOKKOS_INLINE_FUNCTION Vec3<double> velocity(const Vec3<double>& x) const { return {shear * (x.z - z0), 0.0, 0.0}; }
  KOKKOS_INLINE_FUNCTION Vec3<double> velocity_and_vorticity(const Vec3<double>& x, Vec3<double>& curl) const {
    curl = {0.0, shear, 0.0};
    return velocity(x);
  }
};

// Saffman's lift on a sphere of radius a lagging a shear flow G by U, over its mass.
double saffman_acceleration(double d, double slip, double shear) {
  const double a = 0.5 * d, nu = mu_air / rho_air;
  const double force = 6.46 * mu_air * a * a * slip * std::sqrt(shear / nu);
  return force / (rho_glass * 3.14159265358979323846 * d * d * d / 6.0);
}

// Mei (1992): the ratio to Saffman's force at finite Re_p, beta = d G / (2 U).
double mei_factor(double re_p, double beta) {
  if (re_p <= 40.0) {
    const double alpha = 0.3314 * std::sqrt(beta);
    return (1.0 - alpha) * std::exp(-re_p / 10.0) + alpha;
  }
  return 0.0524 * std::sqrt(beta * re_p);
}

// The engine's lift acceleration on a particle lagging the shear flow by `slip` where the gas is at rest:
// the vertical velocity after one step of tau_p / 10^4 (the drag's exponential factor is then 1
// to 5e-5), no gravity, far from every wall.
double engine_lift(double d, double slip, double shear) {
  using Exec = Kokkos::DefaultExecutionSpace;
  const SpoutBed<double> bed(tall_bed(1000.0));
  const Vec3<double> x{0.05, 0.0, 500.0};
  const ShearGas gas{shear, x.z};
  const double tau = rho_glass * d * d / (18 * mu_air), dt = tau * 1e-4;
  const auto prm = params<double>(dt, {0, 0, 0}, rho_glass, rho_air, mu_air);
  ParticleStore<double, Exec::memory_space> p(1);
  load(p, std::vector<HostParticle<double>>{{x, {-slip, 0.0, 0.0}, d}});
  push_particles(Exec(), p, bed, gas, WithLift<DragSchillerNaumann, LiftSaffmanMei>{}, IntegratorExponential{},
                 uniform_walls<double>(1, 1), prm);
  return read(p).p[0].v.z / dt;
}

using HandLattice = GasLattice<double, LatticeTrilinear, Kokkos::DefaultExecutionSpace::memory_space>;

// A cube of n^3 fluid cells of size dx at the origin (but the cell `solid`, if >= 0), its
// velocity field(x, y, z) at the cell centres, sampled as the particles' lattice gas is.
template <class Field>
HandLattice hand_made_lattice(int n, double dx, int solid, const Field& field) {
  using Mem = Kokkos::DefaultExecutionSpace::memory_space;
  HandLattice gas;
  gas.dims = LatticeDims{n, n, n};
  const int cells = int(gas.dims.ncell());
  gas.ox = gas.oy = gas.oz = 0.0;
  gas.inv_dx = 1.0 / dx;
  gas.occ = TubeOcclusion<double>::none();
  Kokkos::View<std::uint8_t*, Mem> flags("flags", cells);
  auto hf = Kokkos::create_mirror_view(flags);
  for (int c = 0; c < cells; ++c) hf(c) = c == solid ? lattice_solid : lattice_bulk;
  Kokkos::deep_copy(flags, hf);
  gas.flags = flags;
  gas.vel = decltype(gas.vel)("vel", cells);
  auto hv = Kokkos::create_mirror_view(gas.vel);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int c = gas.dims.index(i, j, k);
        const Vec3<double> u = field((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx);
        hv(c, 0) = u.x;
        hv(c, 1) = u.y;
        hv(c, 2) = u.z;
      }
  Kokkos::deep_copy(gas.vel, hv);
  return gas;
}

}  // namespace

TEST_CASE("Saffman-Mei lift in a linear shear flow is Saffman's force, and Mei's at finite Re_p", "[lift][push]") {
  SECTION("Saffman's limit, Re_p << sqrt(Re_G) << 1: his force itself") {
    const double d = 50e-6, shear = 60.0, slip = 3e-5;   // Re_p = 1e-4, Re_G = 0.01
    REQUIRE(rho_air * slip * d / mu_air < 1.1e-4);
    CHECK(engine_lift(d, slip, shear) == Approx(saffman_acceleration(d, slip, shear)).epsilon(1e-3));
  }
  SECTION("Mei's two ranges of Re_p, in his range of beta") {
    const double d = 1e-3;
    struct Case { double re_p, beta; };
    for (const Case c : {Case{5.0, 0.1}, Case{20.0, 0.02}, Case{60.0, 0.1}, Case{100.0, 0.3}}) {
      const double slip = c.re_p * mu_air / (rho_air * d), shear = 2.0 * c.beta * slip / d;
      INFO("Re_p = " << c.re_p << ", beta = " << c.beta);
      CHECK(engine_lift(d, slip, shear) ==
            Approx(saffman_acceleration(d, slip, shear) * mei_factor(c.re_p, c.beta)).epsilon(1e-3));
    }
  }
  SECTION("towards the faster gas, and reversed with the slip") {
    const double d = 1e-3, shear = 100.0;
    CHECK(engine_lift(d, 0.5, shear) > 0.0);    // lagging a flow that is faster above: pushed up
    CHECK(engine_lift(d, -0.5, shear) < 0.0);   // leading it: pushed down
    CHECK(engine_lift(d, 0.5, -shear) < 0.0);
  }
  SECTION("none without shear or without slip") {
    const LiftSaffmanMei lift;
    const Fluid<double> air{rho_air, mu_air};
    const Vec3<double> zero{0, 0, 0}, e{1, 0, 0};
    for (const Vec3<double>& a : {lift.acceleration(e, zero, 1e-3, rho_glass, air), lift.acceleration(zero, e, 1e-3, rho_glass, air)}) {
      CHECK(a.x == 0.0);
      CHECK(a.y == 0.0);
      CHECK(a.z == 0.0);
    }
  }
}

TEST_CASE("Saffman-Mei lift in float agrees with double", "[lift][float]") {
  const LiftSaffmanMei lift;
  for (const double re_p : {0.5, 30.0, 80.0}) {
    const double d = 1e-3, slip = re_p * mu_air / (rho_air * d), shear = 40.0;
    const Vec3<double> ad = lift.acceleration(Vec3<double>{slip, 0, 0}, Vec3<double>{0, shear, 0}, d, rho_glass,
                                              Fluid<double>{rho_air, mu_air});
    const Vec3<float> af = lift.acceleration(Vec3<float>{float(slip), 0, 0}, Vec3<float>{0, float(shear), 0}, float(d),
                                             float(rho_glass), Fluid<float>{float(rho_air), float(mu_air)});
    INFO("Re_p = " << re_p);
    CHECK(double(af.z) == Approx(ad.z).epsilon(1e-5));
  }
}

// The lattice sampler's curl, on a field linear over the cells (which the trilinear interpolant
// reproduces): a shear G along z plus a solid-body rotation W about z, whose curl is (0, G, 2 W),
// at points inside cells and on a cell centre, away from the lattice's edges.
TEST_CASE("the lattice gas's vorticity is the curl of the field it interpolates", "[lift][lattice]") {
  using Mem = Kokkos::DefaultExecutionSpace::memory_space;
  const double G = 37.0, W = -11.0;
  const HandLattice gas =
      hand_made_lattice(10, 2e-3, -1, [&](double x, double y, double z) { return Vec3<double>{G * z - W * y, W * x, 0.0}; });
  Kokkos::View<double* [3], Mem> out("curl", 3);
  const Vec3<double> p0{0.0101, 0.0093, 0.0077}, p1{0.005, 0.005, 0.005}, p2{0.0149, 0.0031, 0.0132};
  Kokkos::parallel_for(
      "curl", Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace>(0, 3), KOKKOS_LAMBDA(const int m) {
        const Vec3<double> p = m == 0 ? p0 : m == 1 ? p1 : p2;
        const Vec3<double> w = gas.vorticity(p);
        out(m, 0) = w.x; out(m, 1) = w.y; out(m, 2) = w.z;
      });
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  for (int m = 0; m < 3; ++m) {
    INFO("point " << m);
    CHECK(h(m, 0) == Approx(0.0).margin(1e-9));
    CHECK(h(m, 1) == Approx(G).epsilon(1e-9));
    CHECK(h(m, 2) == Approx(2 * W).epsilon(1e-9));
  }
}

// Beside a solid cell the sampler drops that corner and renormalises the rest: its curl must be
// that of the renormalised interpolant. Against central differences of the sampled velocity
// itself (steps of 10^-5 cells, inside one cell), on a field that is not linear.
TEST_CASE("beside a solid cell the lattice's vorticity is the curl of what it samples", "[lift][lattice]") {
  using Mem = Kokkos::DefaultExecutionSpace::memory_space;
  const double dx = 1e-3;
  const HandLattice gas = hand_made_lattice(6, dx, LatticeDims{6, 6, 6}.index(3, 3, 3), [](double x, double y, double z) {
    return Vec3<double>{std::sin(900.0 * y) + 2e3 * z * z, 3e6 * x * z, std::cos(700.0 * x) - 5e2 * y};
  });
  // in the stencil of the solid cell's centre (3.5 dx on each axis), off the cell boundaries
  const Vec3<double> p{3.23e-3, 3.71e-3, 3.38e-3};
  const double h = 1e-5 * dx;
  Kokkos::View<double* [3], Mem> out("out", 7);
  Kokkos::parallel_for(
      "curl", Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace>(0, 7), KOKKOS_LAMBDA(const int m) {
        Vec3<double> q = p;
        if (m > 0) {
          const double sgn = m % 2 ? 1.0 : -1.0;
          if (m <= 2) q.x += sgn * h; else if (m <= 4) q.y += sgn * h; else q.z += sgn * h;
        }
        const Vec3<double> w = m == 0 ? gas.vorticity(q) : gas.velocity(q);
        out(m, 0) = w.x; out(m, 1) = w.y; out(m, 2) = w.z;
      });
  const auto o = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  auto d = [&](int axis, int comp) { return (o(2 * axis + 1, comp) - o(2 * axis + 2, comp)) / (2 * h); };
  const double curl[3] = {d(1, 2) - d(2, 1), d(2, 0) - d(0, 2), d(0, 1) - d(1, 0)};
  for (int a = 0; a < 3; ++a) {
    INFO("component " << a << ": finite differences " << curl[a]);
    CHECK(std::abs(curl[a]) > 10.0);   // not a trivially zero field
    CHECK(o(0, a) == Approx(curl[a]).epsilon(1e-6));
  }
}

TEST_CASE("forces.lift is refused where it is not built, with the keys named", "[lift][scene]") {
  const std::string analytic = std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml";
  Scene s = load_scene(analytic);
  s.lift = LiftKind::saffman_mei;
  const std::string on_analytic = validation_error(s);
  CHECK(on_analytic.find("forces.lift") != std::string::npos);
  CHECK(on_analytic.find("gas.model") != std::string::npos);
  s.gas = GasKind::lattice;
  CHECK(validation_error(s).empty());
  s.lattice.coupling = Coupling::two_way;
  CHECK(validation_error(s).find("lattice.coupling") != std::string::npos);
  s.lattice.coupling = Coupling::transient;
  s.sdf = SdfKind::baked;
  CHECK(validation_error(s).find("geometry.sdf") != std::string::npos);
  s.sdf = SdfKind::analytic;
  s.drag = DragKind::morsi_alexander;
  CHECK(validation_error(s).find("particles.drag") != std::string::npos);
}

// End to end on a small frozen lattice (particles started in the tube): the lift moves the
// particles, and the result says which ran; neither has an error.
TEST_CASE("a lattice run with lift differs from one without, and both run clean", "[lift][run]") {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/tests/scenes/wurster_small.toml");
  s.lattice.cells_across = 16;
  s.count = 1000;
  s.steps = 200;
  s.warmup = 0.0;
  s.region = RegionKind::tube;   // 0.1 s: the annulus's particles would not reach the tube
  RunOptions quiet;
  quiet.quiet = true;
  validate_scene(s);
  const RunResult off = run_scene(s, quiet);
  s.lift = LiftKind::saffman_mei;
  validate_scene(s);
  const RunResult on = run_scene(s, quiet);
  CHECK(off.lift == "none");
  CHECK(on.lift == "saffman-mei");
  for (const RunResult* r : {&off, &on}) {
    CHECK(r->errors == 0);
    CHECK(r->zones[zone_tube].samples > 0);
  }
  CHECK(on.zones[zone_tube].mean_vz != off.zones[zone_tube].mean_vz);
}
