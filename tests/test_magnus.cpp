// test_magnus.cpp: Magnus lift and the gas torque on a particle's spin. The engine's particle
// in a uniform flow against Rubinow and Keller's force (pi a^3 rho_f omega x V, written here in
// the radius a) at Re_p << 1 and Oesterle & Bui Dinh's at finite Re_p; its spin-down against the
// Stokes torque 8 pi mu a^3 Omega (exactly exponential) and, at Re_r > 32, against the Dennis et
// al. torque integrated here by RK4; the spin relaxing to half the gas vorticity; the scene keys.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "lift_forces.hpp"
#include "push_harness.hpp"
#include "scene.hpp"
#include "scene_harness.hpp"
#include "scene_setup.hpp"
#include "simulation.hpp"

using namespace spoutflow;
using namespace spoutflow::test;

namespace {

constexpr double rho_air = 1.205, mu_air = 1.81e-5, rho_glass = 2500.0, pi_d = 3.14159265358979323846;

using Exec = Kokkos::DefaultExecutionSpace;
using Magnus = WithLift<DragSchillerNaumann, LiftMagnus>;

// A gas of velocity u (far from every wall) whose vorticity the push is told is `curl`: the
// Magnus force and the torque read only the samples at the particle.
struct SampledGas {
  Vec3<double> u, curl;
  KOKKOS_INLINE_FUNCTION Vec3<double> velocity(const Vec3<double>&) const { return u; }
  KOKKOS_INLINE_FUNCTION Vec3<double> velocity_and_vorticity(const Vec3<double>& x, Vec3<double>& c) const {
    c = curl;
    return velocity(x);
  }
};

struct Spun {
  Vec3<double> v, w;
};

// One particle of diameter d at v with spin w, `steps` steps of dt, no gravity, walls far away.
Spun engine_steps(const SampledGas& gas, double d, Vec3<double> v, Vec3<double> w, double dt, int steps) {
  const SpoutBed<double> bed(tall_bed(1000.0));
  const auto prm = params<double>(dt, {0, 0, 0}, rho_glass, rho_air, mu_air);
  ParticleStore<double, Exec::memory_space> p(1, /*rotation*/ true);
  load(p, std::vector<HostParticle<double>>{{{0.05, 0.0, 500.0}, v, d}});
  Kokkos::deep_copy(p.wx, w.x);
  Kokkos::deep_copy(p.wy, w.y);
  Kokkos::deep_copy(p.wz, w.z);
  for (int k = 0; k < steps; ++k)
    push_particles(Exec(), p, bed, gas, Magnus{}, IntegratorExponential{}, uniform_walls<double>(1, 1), prm);
  const auto h = [](const auto& view) { return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view)(0); };
  return {read(p).p[0].v, {h(p.wx), h(p.wy), h(p.wz)}};
}

double tau_p(double d) { return rho_glass * d * d / (18 * mu_air); }

// The lateral (y) acceleration from one step of tau_p / 10^4 of a particle at rest spinning at
// (0, 0, W) in a gas flowing at (U, 0, 0) with no vorticity: the drag's exponential factor is
// then 1 to 3e-4 (1 - lambda dt / 2 at Re_p = 130); the force uses the spin at the step's start.
double engine_magnus(double d, double U, double W) {
  const double dt = tau_p(d) * 1e-4;
  return engine_steps({{U, 0, 0}, {0, 0, 0}}, d, {0, 0, 0}, {0, 0, W}, dt, 1).v.y / dt;
}

double particle_mass(double d) { return rho_glass * pi_d * d * d * d / 6.0; }

// Rubinow & Keller (1961): F = pi a^3 rho_f omega x V, V the particle's velocity relative to the
// fluid; here omega = W z, V = -U x, so F_y = -pi a^3 rho_f W U.
double rubinow_keller(double d, double U, double W) {
  const double a = 0.5 * d;
  return -pi_d * a * a * a * rho_air * W * U / particle_mass(d);
}

// Oesterle & Bui Dinh (1998), as the force on the sphere: F = (pi/8) rho_f d^2 C_LR |u - v|^2 along
// Omega x (u - v) / (|Omega| |u - v|), C_LR from Re_r / Re_p; here Omega = -W z and u - v = U x.
double oesterle_bui_dinh(double d, double U, double W) {
  const double re_p = rho_air * U * d / mu_air, re_r = rho_air * d * d * std::abs(W) / mu_air;
  const double c_lr = 0.45 + (re_r / re_p - 0.45) * std::exp(-0.05684 * std::pow(re_r, 0.4) * std::pow(re_p, 0.3));
  const double direction_y = W > 0 ? -1.0 : 1.0;   // (-W z) x (U x) = -W U y
  return (pi_d / 8.0) * rho_air * d * d * c_lr * U * U * direction_y / particle_mass(d);
}

// Dennis et al. (1980): I d omega/dt = -(rho_f/2) a^5 C_R omega^2 (a spin omega > 0 in still gas),
// C_R = 64 pi / Re_r up to Re_r = 32, then 12.9 / sqrt(Re_r) + 128.4 / Re_r, Re_r = rho_f d^2 omega / mu;
// integrated by RK4 with 10^4 steps.
double dennis_spin_down(double d, double w0, double t_end) {
  const double a = 0.5 * d, inertia = 0.4 * particle_mass(d) * a * a;
  auto rate = [&](double w) {
    const double re_r = rho_air * d * d * w / mu_air;
    const double c_r = re_r <= 32.0 ? 64.0 * pi_d / re_r : 12.9 / std::sqrt(re_r) + 128.4 / re_r;
    return -0.5 * rho_air * std::pow(a, 5) * c_r * w * w / inertia;
  };
  const int n = 10000;
  const double h = t_end / n;
  double w = w0;
  for (int k = 0; k < n; ++k) {
    const double k1 = rate(w), k2 = rate(w + 0.5 * h * k1), k3 = rate(w + 0.5 * h * k2), k4 = rate(w + h * k3);
    w += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return w;
}

}  // namespace

TEST_CASE("Magnus lift on a spinning sphere in a uniform flow: Rubinow-Keller, then Oesterle-Bui Dinh", "[magnus][push]") {
  SECTION("Re_p, Re_r << 1: Rubinow and Keller's force") {
    const double d = 50e-6, U = 3e-5, W = 0.5;   // Re_p = 1e-4, Re_r = 8e-5
    REQUIRE(rho_air * U * d / mu_air < 1.1e-4);
    CHECK(engine_magnus(d, U, W) == Approx(rubinow_keller(d, U, W)).epsilon(1e-3));
    CHECK(engine_magnus(d, U, -W) == Approx(rubinow_keller(d, U, -W)).epsilon(1e-3));
  }
  SECTION("finite Re_p and Re_r (the fit's range, Re_p < 140)") {
    const double d = 1e-3;
    struct Case { double re_p, spin_ratio; };   // spin_ratio = d W / U = Re_r / Re_p
    for (const Case c : {Case{1.0, 2.0}, Case{10.0, 0.5}, Case{50.0, 1.0}, Case{130.0, 3.0}}) {
      const double U = c.re_p * mu_air / (rho_air * d), W = c.spin_ratio * U / d;
      INFO("Re_p = " << c.re_p << ", d W / U = " << c.spin_ratio);
      CHECK(engine_magnus(d, U, W) == Approx(oesterle_bui_dinh(d, U, W)).epsilon(1e-3));
    }
  }
  SECTION("none for a sphere spinning with the gas, or without slip") {
    const LiftMagnus m;
    const Fluid<double> air{rho_air, mu_air};
    const Vec3<double> curl{0, 40, 0}, slip{0.3, 0, 0.1}, zero{0, 0, 0};
    const Vec3<double> a1 = m.acceleration(slip, curl, curl * 0.5, 1e-3, rho_glass, air);
    const Vec3<double> a2 = m.acceleration(zero, curl, zero, 1e-3, rho_glass, air);
    for (const Vec3<double>& a : {a1, a2}) CHECK(norm(a) == 0.0);
  }
  SECTION("a non-spinning sphere in a vortical gas: Omega = curl(u)/2 drives it") {
    const LiftMagnus m;
    const Fluid<double> air{rho_air, mu_air};
    const Vec3<double> slip{0.2, 0, 0};
    const Vec3<double> by_gas = m.acceleration(slip, Vec3<double>{0, 0, 60}, Vec3<double>{0, 0, 0}, 1e-3, rho_glass, air);
    const Vec3<double> by_spin = m.acceleration(slip, Vec3<double>{0, 0, 0}, Vec3<double>{0, 0, -30}, 1e-3, rho_glass, air);
    CHECK(by_gas.y > 0.0);
    CHECK(by_gas.y == Approx(by_spin.y).epsilon(1e-14));
  }
}

TEST_CASE("Magnus lift with shear lift adds Saffman-Mei's force", "[magnus][lift]") {
  LiftMagnus both;
  both.saffman = true;
  const Fluid<double> air{rho_air, mu_air};
  const Vec3<double> slip{0.2, 0, 0.05}, curl{3, 40, -7}, w{10, -5, 80};
  const Vec3<double> sum = LiftMagnus{}.acceleration(slip, curl, w, 1e-3, rho_glass, air) +
                           LiftSaffmanMei{}.acceleration(slip, curl, 1e-3, rho_glass, air);
  const Vec3<double> a = both.acceleration(slip, curl, w, 1e-3, rho_glass, air);
  CHECK(a.x == Approx(sum.x).epsilon(1e-14));
  CHECK(a.y == Approx(sum.y).epsilon(1e-14));
  CHECK(a.z == Approx(sum.z).epsilon(1e-14));
}

TEST_CASE("Magnus lift in float agrees with double", "[magnus][float]") {
  const LiftMagnus m;
  for (const double re_p : {0.5, 30.0, 120.0}) {
    const double d = 1e-3, U = re_p * mu_air / (rho_air * d);
    const Vec3<double> ad = m.acceleration(Vec3<double>{U, 0, 0}, Vec3<double>{0, 0, 0}, Vec3<double>{0, 0, 2 * U / d},
                                           d, rho_glass, Fluid<double>{rho_air, mu_air});
    const Vec3<float> af = m.acceleration(Vec3<float>{float(U), 0, 0}, Vec3<float>{0, 0, 0},
                                          Vec3<float>{0, 0, float(2 * U / d)}, float(d), float(rho_glass),
                                          Fluid<float>{float(rho_air), float(mu_air)});
    INFO("Re_p = " << re_p);
    CHECK(double(af.y) == Approx(ad.y).epsilon(1e-5));
  }
}

TEST_CASE("a spinning sphere in still gas spins down as the rotational drag torque says", "[magnus][push]") {
  SECTION("Re_r << 1: the Stokes torque 8 pi mu a^3 Omega, an exact exponential") {
    const double d = 100e-6, w0 = 100.0;   // Re_r = 0.074 (|omega| = 112 /s)
    const double a = 0.5 * d, inertia = 0.4 * particle_mass(d) * a * a;
    const double tau_r = inertia / (8 * pi_d * mu_air * a * a * a);
    const Spun s = engine_steps({{0, 0, 0}, {0, 0, 0}}, d, {0, 0, 0}, {w0, 0, -0.5 * w0}, 0.1 * tau_r, 30);
    CHECK(s.w.x == Approx(w0 * std::exp(-3.0)).epsilon(1e-9));
    CHECK(s.w.z == Approx(-0.5 * w0 * std::exp(-3.0)).epsilon(1e-9));
    CHECK(s.w.y == 0.0);
    CHECK(norm(s.v) == 0.0);   // no slip, no Magnus force
  }
  SECTION("Re_r > 32: Dennis et al.'s torque (frozen over each step: first order in dt)") {
    const double d = 1e-3, w0 = 5000.0;   // Re_r = 333 at the start, 55 at the end
    const double t_end = 3.0;
    const double ref = dennis_spin_down(d, w0, t_end);
    REQUIRE(rho_air * d * d * ref / mu_air > 32.0);
    double last_error = 1.0;
    for (const int steps : {250, 500}) {
      const Spun s = engine_steps({{0, 0, 0}, {0, 0, 0}}, d, {0, 0, 0}, {0, w0, 0}, t_end / steps, steps);
      const double error = std::abs(s.w.y / ref - 1.0);
      INFO(steps << " steps: omega = " << s.w.y << ", RK4 " << ref << ", relative error " << error);
      CHECK(error < 5e-3);
      CHECK(error < 0.6 * last_error);   // first order: halved with dt
      last_error = error;
    }
  }
}

TEST_CASE("a sphere at rest in a vortical gas spins up to half its vorticity", "[magnus][push]") {
  const double d = 100e-6, G = 400.0;   // Re_r = 0.13 at the start: the Stokes rate (10/3) / tau_p
  const double tau_r = 0.3 * tau_p(d);
  // at 0.5, 1 and 2 relaxation times (the rate), then after 30 (the target, curl/2)
  double t = 0.0;
  Vec3<double> w{0, 0, 0};
  for (const double dt_over_tau : {0.5, 0.5, 1.0, 28.0}) {
    w = engine_steps({{0, 0, 0}, {0, G, 0}}, d, {0, 0, 0}, w, dt_over_tau * tau_r, 1).w;
    t += dt_over_tau;
    INFO("t = " << t << " relaxation times");
    CHECK(w.y == Approx(0.5 * G * (1.0 - std::exp(-t))).epsilon(1e-9));
    CHECK(w.x == 0.0);
    CHECK(w.z == 0.0);
  }
}

// Rolling on a friction wall (integrators.hpp contact_segment with the gas torque's target): a
// 100 um core on the distributor (n = +z) in gas at rest whose vorticity is (0, G, 0) is spun
// about +y by the gas torque and rolls along +x. Its steady state, from the force and torque
// balance of a sphere rolling at v (omega_y = v / R): the friction f = m lambda v balances the
// drag, and I kappa (G/2 - v/R) = R f, so v = (2/5) kappa R (G/2) / (lambda + (2/5) kappa), lambda
// the Schiller-Naumann rate at the slip v (solved here by iteration).
TEST_CASE("a core on a friction wall in a vortical gas rolls as the force and torque balance say", "[magnus][contact]") {
  const double d = 100e-6, R = 0.5 * d, G = 1000.0, mu_f = 0.3, dt = 1e-3;
  const WallModelSet<double> walls = friction_walls(mu_f);
  const SpoutBed<double> bed(SpoutBedParams{});   // from x = 0.03, under the tube; it rolls ~1 cm
  const double z0 = R * (1.0 + 0.5 * default_contact_tol<double>());
  ParticleStore<double, Exec::memory_space> p(1, /*rotation*/ true);
  load(p, std::vector<HostParticle<double>>{{{0.03, 0.0, z0}, {0, 0, 0}, d}});
  const SampledGas gas{{0, 0, 0}, {0, G, 0}};
  auto prm = params<double>(dt, {0, 0, -9.81}, rho_glass, rho_air, mu_air);
  for (int k = 0; k < 800; ++k) {   // 0.8 s: 17 times the approach's time constant 7 / (5 lambda + 2 kappa)
    prm.step = std::uint64_t(k);
    push_particles(Exec(), p, bed, gas, Magnus{}, IntegratorExponential{}, walls, prm);
  }
  const auto st = read(p);
  const double wy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.wy)(0);
  const double kappa = 60.0 * mu_air / (rho_glass * d * d);   // Stokes: Re_r < 1 here
  double v = 0.0;
  for (int it = 0; it < 50; ++it) {
    const double re = rho_air * v * d / mu_air;
    const double lambda = (1.0 + 0.15 * std::pow(re, 0.687)) / tau_p(d);
    v = 0.4 * kappa * R * 0.5 * G / (lambda + 0.4 * kappa);
  }
  REQUIRE(st.status[0] == status_active);
  CHECK(st.impacts[0] == 0u);   // it never leaves the plate
  CHECK(st.p[0].x.x > 0.03);
  CHECK(st.p[0].v.x == Approx(v).epsilon(1e-6));
  CHECK(wy == Approx(st.p[0].v.x / R).epsilon(1e-12));   // rolling: omega_y = v_x / R
  CHECK(std::abs(st.p[0].v.y) < 1e-12);
}

TEST_CASE("forces.magnus is refused where it is not built, with the keys named", "[magnus][scene]") {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml");
  s.magnus = MagnusKind::oesterle_bui_dinh;
  const std::string on_analytic = validation_error(s);
  CHECK(on_analytic.find("forces.magnus") != std::string::npos);
  CHECK(on_analytic.find("gas.model") != std::string::npos);
  s.gas = GasKind::lattice;
  CHECK(validation_error(s).empty());
  s.lattice.coupling = Coupling::two_way;
  CHECK(validation_error(s).find("lattice.coupling") != std::string::npos);
  s.lattice.coupling = Coupling::frozen;
  s.integrator = IntegratorKind::euler;
  CHECK(validation_error(s).find("run.integrator") != std::string::npos);
}

// End to end on a small frozen lattice with fixed walls: Magnus on makes the particles carry spin
// (relaxed towards the gas's half vorticity), moves them, and the result says what ran.
TEST_CASE("a lattice run with Magnus lift carries spin on fixed walls and differs from one without", "[magnus][run]") {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/tests/scenes/wurster_small.toml");
  s.lattice.cells_across = 16;
  s.count = 1000;
  s.steps = 200;
  s.warmup = 0.0;
  s.region = RegionKind::tube;
  RunOptions quiet;
  quiet.quiet = true;
  validate_scene(s);
  REQUIRE(all_walls_fixed(s));
  const RunResult off = run_scene(s, quiet);
  s.magnus = MagnusKind::oesterle_bui_dinh;
  validate_scene(s);
  const RunResult on = run_scene(s, quiet);
  s.lift = LiftKind::saffman_mei;
  validate_scene(s);
  const RunResult both = run_scene(s, quiet);
  CHECK(off.magnus == "none");
  CHECK_FALSE(off.rotation);
  CHECK(on.magnus == "oesterle-bui-dinh");
  CHECK(on.lift == "none");
  CHECK(on.rotation);
  CHECK(both.lift == "saffman-mei");
  for (const RunResult* r : {&off, &on, &both}) {
    CHECK(r->errors == 0);
    CHECK(r->zones[zone_tube].samples > 0);
  }
  CHECK(on.zones[zone_tube].mean_vz != off.zones[zone_tube].mean_vz);
  CHECK(both.zones[zone_tube].mean_vz != on.zones[zone_tube].mean_vz);
}
