// test_push.cpp: the particle push against analytic references: terminal velocity (Schiller-
// Naumann, solved independently), exact relaxation (Stokes + gravity), explicit Euler's first
// order, bounce-height decay, oblique fixed-coefficient impacts, no leaks at huge time steps (and
// at the corners and edges),
// energy conservation with e = 1, the NaN watchdog, and the same particles on 1 and 2 threads.
#include <catch2/catch.hpp>

#include <cmath>

#include "push_harness.hpp"
#include "two_way_coupling.hpp"

using namespace spoutflow;
using namespace spoutflow::test;
using Exec = Kokkos::DefaultExecutionSpace;

namespace {

constexpr double g0 = 9.81, rho_air = 1.205, mu_air = 1.81e-5;

// Terminal velocity with Schiller-Naumann, solved here by bisection on the force balance
// 3 rho_f C_D(Re) v^2 / (4 (rho_p - rho_f) g d) = 1, independently of the engine's drag code.
double terminal_velocity_sn(double rho_p, double d) {
  auto residual = [&](double v) {
    const double re = rho_air * v * d / mu_air;
    const double cd = re <= 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
    return 3.0 * rho_air * cd * v * v / (4.0 * (rho_p - rho_air) * g0 * d) - 1.0;
  };
  double lo = 1e-9, hi = 100.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

template <class Real, class Drag, class Integrator, class Gas, class E = Exec>
HostState<Real> run_steps(std::vector<HostParticle<Real>> init, const SpoutBed<Real>& bed, const Gas& gas,
                          const FixedRestitution<Real>& walls, const PushParams<Real>& prm, int steps,
                          std::int64_t* violations = nullptr) {
  ParticleStore<Real, typename E::memory_space> p(init.size());
  load(p, init);
  for (int s = 0; s < steps; ++s) {
    push_particles(E(), p, bed, gas, Drag{}, Integrator{}, walls, prm);
    if (violations) *violations += count_wall_violations(E(), p, bed);
  }
  return read(p);
}

// Collects what deposit_drag gives the gas (sum of the forces, N) and where.
struct CaptureDeposit {
  Kokkos::View<double[6], Exec::memory_space> f;   // force x, y, z; position x, y, z of the last deposit
  KOKKOS_INLINE_FUNCTION void deposit(const Vec3<double>& x, const Vec3<double>& F) const {
    Kokkos::atomic_add(&f(0), F.x);
    Kokkos::atomic_add(&f(1), F.y);
    Kokkos::atomic_add(&f(2), F.z);
    f(3) = x.x; f(4) = x.y; f(5) = x.z;
  }
};

}  // namespace

TEST_CASE("deposit_drag gives the gas minus the particle's drag impulse over the step, sign and size", "[push][drag][two-way]") {
  // A 1 mm glass core (2500 kg/m^3) at rest in air blowing at u = 1 m/s along z, Stokes drag
  // (lambda = 18 mu / (rho_p d^2)), no gravity, dt = 1 ms. Free flight from rest:
  // v(dt) = u (1 - e^{-lambda dt}), so the particle gains m u (1 - e^{-lambda dt}) per step and
  // the gas receives minus that per dt: F = -m u (1 - e^{-lambda dt}) / dt = -1.705774e-07 N.
  const double d = 1e-3, rho_p = 2500.0, dt = 1e-3;
  const double m = rho_p * M_PI / 6.0 * d * d * d;
  const double lambda = 18.0 * mu_air / (rho_p * d * d);
  const Vec3<double> x0{0.01, -0.02, 0.3};
  auto deposited = [&](const auto& gas, Vec3<double> accel, double step) {
    ParticleStore<double> p(1);
    load(p, {{x0, {0, 0, 0}, d}});
    CaptureDeposit dep{Kokkos::View<double[6], Exec::memory_space>("dep")};
    deposit_drag(Exec(), p, gas, DragStokes{}, params<double>(step, accel, rho_p, rho_air, mu_air), dep);
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dep.f);
    CHECK(h(3) == x0.x);   // at the particle's start position
    CHECK(h(4) == x0.y);
    CHECK(h(5) == x0.z);
    return Vec3<double>{h(0), h(1), h(2)};
  };
  const Vec3<double> F = deposited(UniformGas<double>{{0.0, 0.0, 1.0}}, {0, 0, 0}, dt);
  const double expect = -m * 1.0 * (1.0 - std::exp(-lambda * dt)) / dt;
  CHECK(expect == Approx(-1.705774e-07).epsilon(1e-6));
  CHECK(F.z == Approx(expect).epsilon(1e-7));
  CHECK(F.x == 0.0);
  CHECK(F.y == 0.0);
  // Still air and gravity a = -9.81 m/s^2: v(t) = (a / lambda)(1 - e^{-lambda t}); the drag
  // impulse per unit mass is v(dt) - a dt, so the gas gets F = m (a dt - v(dt)) / dt, downward
  // (a falling core drags the air down). A 50 um core and 10 ms: lambda dt = 0.52.
  const double d2 = 50e-6, dt2 = 1e-2, a = -9.81;
  const double m2 = rho_p * M_PI / 6.0 * d2 * d2 * d2, l2 = 18.0 * mu_air / (rho_p * d2 * d2);
  ParticleStore<double> p(1);
  load(p, {{x0, {0, 0, 0}, d2}});
  CaptureDeposit dep{Kokkos::View<double[6], Exec::memory_space>("dep")};
  deposit_drag(Exec(), p, QuiescentGas<double>{}, DragStokes{}, params<double>(dt2, {0, 0, a}, rho_p, rho_air, mu_air), dep);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dep.f);
  const double v_dt = a / l2 * (1.0 - std::exp(-l2 * dt2));
  CHECK(h(2) < 0.0);
  CHECK(h(2) == Approx(m2 * (a * dt2 - v_dt) / dt2).epsilon(1e-7));
}

TEST_CASE("terminal velocity with Schiller-Naumann matches the independent force balance", "[push][drag]") {
  // docs/physics.md V2 table, (rho_p, d, v_t): the independent solver must reproduce it first.
  const double table[][3] = {{2500, 50e-6, 0.1707}, {2500, 200e-6, 1.415}, {2500, 1000e-6, 6.819},
                             {1500, 500e-6, 2.651}, {2500, 2000e-6, 11.10}};
  for (const auto& row : table) {
    const double rho_p = row[0], d = row[1];
    const double vt = terminal_velocity_sn(rho_p, d);
    CHECK(vt == Approx(row[2]).epsilon(1e-3));
    // Gas blowing upward at exactly v_t: the particle must come to rest, |u - v| = v_t.
    const SpoutBed<double> bed(tall_bed(1000.0));
    const UniformGas<double> gas{{0.0, 0.0, vt}};
    const double accel = -g0 * (1.0 - rho_air / rho_p);
    const double tau = rho_p * d * d / (18 * mu_air);
    const auto prm = params<double>(tau / 20, {0, 0, accel}, rho_p, rho_air, mu_air);
    const auto out = run_steps<double, DragSchillerNaumann, IntegratorExponential>(
        {{{0.05, 0.0, 500.0}, {0.0, 0.0, 0.5}, d}}, bed, gas, uniform_walls<double>(1, 1), prm, 2000);
    INFO("rho_p = " << rho_p << ", d = " << d);
    CHECK(std::abs(gas.u.z - out.p[0].v.z) == Approx(vt).epsilon(1e-6));
  }
}

TEST_CASE("float push reaches the same terminal velocity to float accuracy", "[push][drag][float]") {
  const double rho_p = 2500, d = 200e-6;
  const double vt = terminal_velocity_sn(rho_p, d);
  const SpoutBed<float> bed(tall_bed(1000.0));
  const UniformGas<float> gas{{0.f, 0.f, float(vt)}};
  const auto prm = params<float>(0.01, {0, 0, -g0 * (1.0 - rho_air / rho_p)}, rho_p);
  const auto out = run_steps<float, DragSchillerNaumann, IntegratorExponential>(
      {{{0.05f, 0.f, 500.f}, {0.f, 0.f, 0.f}, float(d)}}, bed, gas, uniform_walls<float>(1, 1), prm, 1000);
  CHECK(double(gas.u.z - out.p[0].v.z) == Approx(vt).epsilon(2e-5));
}

TEST_CASE("exponential integrator is exact for Stokes drag with gravity at any time step", "[push][integrator]") {
  // docs/physics.md V1: d = 50 um, rho_p = 2500, Stokes drag, no buoyancy, quiescent gas, from rest.
  const double d = 50e-6, rho_p = 2500;
  const double tau = rho_p * d * d / (18 * mu_air), vt = g0 * tau;
  auto v_exact = [&](double t) { return vt * (1 - std::exp(-t / tau)); };
  auto z_drop = [&](double t) { return vt * (t - tau * (1 - std::exp(-t / tau))); };
  CHECK(tau == Approx(0.019184).epsilon(1e-4));
  CHECK(v_exact(tau) == Approx(0.11896).epsilon(1e-4));
  CHECK(z_drop(tau) == Approx(1.3281e-3).epsilon(1e-4));
  const SpoutBed<double> bed(tall_bed(10.0));
  const QuiescentGas<double> gas;
  const double z0 = 5.0;
  for (const double dt : {tau, tau / 7, 0.1}) {
    const int steps = int(std::lround(0.1 / dt));
    const double t = steps * dt;
    const auto prm = params<double>(dt, {0, 0, -g0}, rho_p);
    const auto out = run_steps<double, DragStokes, IntegratorExponential>({{{0.05, 0, z0}, {0, 0, 0}, d}}, bed, gas,
                                                                           uniform_walls<double>(1, 1), prm, steps);
    INFO("dt = " << dt << ", t = " << t);
    CHECK(-out.p[0].v.z == Approx(v_exact(t)).epsilon(1e-12));
    CHECK(z0 - out.p[0].x.z == Approx(z_drop(t)).epsilon(1e-11));
  }
  // A step change of gas velocity, no gravity: v -> u with the same exponential.
  const UniformGas<double> wind{{1.5, 0.0, 0.0}};
  const auto prm = params<double>(tau / 3, {0, 0, 0}, rho_p);
  const auto out = run_steps<double, DragStokes, IntegratorExponential>({{{0.0, 0.05, z0}, {0, 0, 0}, d}}, bed, wind,
                                                                         uniform_walls<double>(1, 1), prm, 6);
  CHECK(out.p[0].v.x == Approx(1.5 * (1 - std::exp(-2.0))).epsilon(1e-12));
}

TEST_CASE("explicit Euler converges to the exact solution at first order", "[push][integrator]") {
  const double d = 50e-6, rho_p = 2500;
  const double tau = rho_p * d * d / (18 * mu_air), vt = g0 * tau;
  const double t_end = 2 * tau;
  const double v_exact = vt * (1 - std::exp(-t_end / tau));
  const SpoutBed<double> bed(tall_bed(10.0));
  const QuiescentGas<double> gas;
  double err[3];
  const int n0 = 50;
  for (int k = 0; k < 3; ++k) {
    const int steps = n0 << k;
    const auto prm = params<double>(t_end / steps, {0, 0, -g0}, rho_p);
    const auto out = run_steps<double, DragStokes, IntegratorEuler>({{{0.05, 0, 5.0}, {0, 0, 0}, d}}, bed, gas,
                                                                     uniform_walls<double>(1, 1), prm, steps);
    err[k] = std::abs(-out.p[0].v.z - v_exact);
  }
  const double order1 = std::log2(err[0] / err[1]), order2 = std::log2(err[1] / err[2]);
  CHECK(order1 == Approx(1.0).margin(0.05));
  CHECK(order2 == Approx(1.0).margin(0.05));
  CHECK(err[2] / v_exact < 5e-3);   // small-dt Euler agrees with the exact (and exponential) answer
}

// A gas whose velocity grows linearly with height, u_z = k z: with Stokes drag and no gravity
// z'' + lambda z' - lambda k z = 0, solved exactly by exponentials (independent of the code).
struct LinearGas {
  double k;
  KOKKOS_INLINE_FUNCTION Vec3<double> velocity(const Vec3<double>& p) const { return {0.0, 0.0, k * p.z}; }
};

TEST_CASE("gas varying along the path: start-of-step sampling is first order, the midpoint rule second",
          "[push][integrator]") {
  const double d = 100e-6, rho_p = 2500;
  const double lambda = 18 * mu_air / (rho_p * d * d), k = 20.0;   // 1/s
  const double z0 = 1.0, t_end = 0.1;
  const double disc = std::sqrt(lambda * lambda + 4 * lambda * k);
  const double r1 = 0.5 * (-lambda + disc), r2 = 0.5 * (-lambda - disc);
  // z(0) = z0, z'(0) = 0
  const double A = -r2 * z0 / (r1 - r2), B = r1 * z0 / (r1 - r2);
  const double z_exact = A * std::exp(r1 * t_end) + B * std::exp(r2 * t_end);
  const SpoutBed<double> bed(tall_bed(1e6));
  const LinearGas gas{k};
  auto error = [&](auto integrator, int steps) {
    using I = decltype(integrator);
    const auto prm = params<double>(t_end / steps, {0, 0, 0}, rho_p);
    const auto out = run_steps<double, DragStokes, I>({{{0.05, 0, z0}, {0, 0, 0}, d}}, bed, gas,
                                                      uniform_walls<double>(1, 1), prm, steps);
    return std::abs(out.p[0].x.z - z_exact) / z_exact;
  };
  const double e1 = error(IntegratorExponential{}, 40), e2 = error(IntegratorExponential{}, 80);
  const double m1 = error(IntegratorExponentialMidpoint{}, 40), m2 = error(IntegratorExponentialMidpoint{}, 80);
  INFO("exponential " << e1 << " -> " << e2 << ", midpoint " << m1 << " -> " << m2);
  CHECK(std::log2(e1 / e2) == Approx(1.0).margin(0.1));
  CHECK(std::log2(m1 / m2) == Approx(2.0).margin(0.15));
  CHECK(m2 < 0.1 * e2);
}

TEST_CASE("tau_p/dt = 1e-6: the exponential update relaxes to the gas, explicit Euler is caught by the watchdog",
          "[push][integrator][extreme]") {
  // d = 0.1 um glass: tau_p = 7.7e-8 s; dt = 0.077 s gives tau_p / dt = 1e-6.
  const double d = 1e-7, rho_p = 2500;
  const double tau = rho_p * d * d / (18 * mu_air);
  const SpoutBed<double> bed(tall_bed(10.0));
  const UniformGas<double> gas{{0.03, -0.02, 0.1}};
  const auto prm = params<double>(tau * 1e6, {0, 0, -g0}, rho_p);
  const auto exp_out = run_steps<double, DragStokes, IntegratorExponential>({{{0.0, 0, 5.0}, {4, 0, -3}, d}}, bed, gas,
                                                                             uniform_walls<double>(1, 1), prm, 3);
  CHECK(exp_out.status[0] == status_active);
  CHECK(exp_out.p[0].v.x == Approx(0.03).epsilon(1e-9));
  CHECK(exp_out.p[0].v.z == Approx(0.1 - g0 * tau).epsilon(1e-9));
  const auto eul_out = run_steps<double, DragStokes, IntegratorEuler>({{{0.0, 0, 5.0}, {4, 0, -3}, d}}, bed, gas,
                                                                       uniform_walls<double>(1, 1), prm, 200);
  CHECK(eul_out.status[0] == status_error);   // overflowed: flagged, frozen at its last finite state
  CHECK(std::isfinite(eul_out.p[0].v.x));
  CHECK(std::isfinite(eul_out.p[0].x.z));
}

TEST_CASE("bouncing ball: apex heights decay as e_n^(2k) and the ball comes to rest without jitter", "[push][walls]") {
  // docs/physics.md V4: h0 = 1 m, e = 0.9, no drag; heights measured from the contact height z = r.
  const double e = 0.9, h0 = 1.0, d = 1e-3, r = 0.5 * d;
  const SpoutBed<double> bed(tall_bed(3.0));
  const QuiescentGas<double> gas;
  auto walls = uniform_walls<double>(1, 1);
  walls.e_n[wall_distributor] = e;
  const double dt = 1e-3;
  const auto prm = params<double>(dt, {0, 0, -g0});
  ParticleStore<double> p(1);
  load(p, std::vector<HostParticle<double>>{{{0.05, 0, r + h0}, {0, 0, 0}, d}});
  std::vector<double> apex;
  std::uint32_t seen = 0;
  int first_impact_step = -1;
  const double t0 = std::sqrt(2 * h0 / g0);
  for (int s = 1; s <= 9000 && apex.size() < 8; ++s) {
    push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    const auto st = read(p);
    if (st.impacts[0] > seen) {
      seen = st.impacts[0];
      if (first_impact_step < 0) first_impact_step = s;
      // energy height right after the bounce: exact for the ballistic path
      apex.push_back(st.p[0].x.z - r + st.p[0].v.z * st.p[0].v.z / (2 * g0));
    }
  }
  CHECK(first_impact_step == int(std::ceil(t0 / dt)));   // t0 = 0.45152 s
  REQUIRE(apex.size() >= 5);
  for (std::size_t k = 0; k < apex.size(); ++k) {
    INFO("bounce " << k + 1);
    CHECK(apex[k] == Approx(std::pow(e, 2.0 * double(k + 1)) * h0).margin(1e-7));
  }
  CHECK(apex[0] == Approx(0.81).margin(1e-7));
  CHECK(apex[4] == Approx(0.3486784401).margin(1e-7));
  // Total time to rest T = t0 (1 + e)/(1 - e) = 8.5789 s; by 10 s it must rest on the plate.
  for (int s = 0; s < 10000; ++s) push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
  const auto rest = read(p);
  CHECK(rest.p[0].x.z - r >= 0.0);
  CHECK(rest.p[0].x.z - r < 1e-6);
  CHECK(std::abs(rest.p[0].v.z) < 1e-9);
  for (int s = 0; s < 1000; ++s) push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
  const auto later = read(p);
  CHECK(later.p[0].x.z == rest.p[0].x.z);   // no jitter, no energy gain, no leak
  CHECK(later.impacts[0] == rest.impacts[0]);
}

TEST_CASE("oblique impact with fixed e_n, e_t (docs/physics.md V6)", "[push][walls]") {
  // v = 2 m/s at 30 deg to the distributor, e_n = 0.9, e_t = 0.8: v'_t = 1.3856, v'_n = 0.9 m/s.
  const double th = 30.0 * M_PI / 180.0, d = 1e-3, r = 0.5 * d;
  const FixedRestitution<double> w = uniform_walls<double>(0.9, 0.8);
  const Vec3<double> v{2 * std::cos(th), 0, -2 * std::sin(th)};
  const Vec3<double> out = w.rebound(v, {0, 0, 1}, wall_distributor);
  CHECK(out.x == Approx(1.3856406).epsilon(1e-7));
  CHECK(out.z == Approx(0.9).epsilon(1e-12));
  CHECK(std::atan2(out.z, out.x) * 180 / M_PI == Approx(33.0).margin(0.01));
  CHECK(dot(out, out) / 4.0 == Approx(0.6825).epsilon(1e-4));
  // The same through the kernel: no gravity, no drag, the particle hits the plate mid-step.
  const SpoutBed<double> bed(tall_bed(1.0));
  const QuiescentGas<double> gas;
  const double dt = 1e-3, h = 0.2e-3;   // reaches the plate after h / v_n = 0.2 ms
  const auto o = run_steps<double, DragNone, IntegratorExponential>({{{0.05, 0, r + h}, v, d}}, bed, gas, w,
                                                                     params<double>(dt, {0, 0, 0}), 1);
  CHECK(o.impacts[0] == 1);
  CHECK(o.p[0].v.x == Approx(1.3856406).epsilon(1e-7));
  CHECK(o.p[0].v.z == Approx(0.9).epsilon(1e-9));
  const double t_hit = h / (2 * std::sin(th));
  CHECK(o.p[0].x.z - r == Approx(0.9 * (dt - t_hit)).margin(1e-9));
  // grazing: theta -> 0 keeps e_t v_t, the particle slides on instead of sticking or tunnelling
  const Vec3<double> graze{2.0, 0, -1e-7};
  const auto og = run_steps<double, DragNone, IntegratorExponential>({{{0.04, 0, r + 1e-11}, graze, d}}, bed, gas, w,
                                                                      params<double>(1e-4, {0, 0, 0}), 3);
  CHECK(og.p[0].x.z - r >= 0.0);
  CHECK(og.p[0].x.x > 0.04 + 2.0 * 1e-4);   // kept moving along the plate
}

TEST_CASE("a specular bounce off the curved vessel wall matches the analytic contact point", "[push][walls]") {
  // A particle on the x axis moving at angle a in the xy plane hits r = R_v - r_p; solve the quadratic.
  const double d = 1e-3, rp = 0.5 * d;
  const SpoutBedParams gp;
  const SpoutBed<double> bed(gp);
  const QuiescentGas<double> gas;
  const double Rc = 0.5 * gp.vessel_diameter - rp;
  const Vec3<double> x0{0.05, 0.0, 0.3}, v{3.0, 4.0, 0.0};
  // |x0 + v t|^2 = Rc^2 in the horizontal plane (v has no z part)
  const double A = v.x * v.x + v.y * v.y, B = 2 * (x0.x * v.x + x0.y * v.y), C = x0.x * x0.x + x0.y * x0.y - Rc * Rc;
  const double t_hit = (-B + std::sqrt(B * B - 4 * A * C)) / (2 * A);
  const Vec3<double> xc = x0 + v * t_hit;
  const Vec3<double> n{-xc.x / Rc, -xc.y / Rc, 0.0};
  const Vec3<double> vr = v - n * (2 * dot(v, n));
  const double dt = 2 * t_hit;
  const auto o = run_steps<double, DragNone, IntegratorExponential>({{x0, v, d}}, bed, gas, uniform_walls<double>(1, 1),
                                                                     params<double>(dt, {0, 0, 0}), 1);
  const Vec3<double> x_expected = xc + vr * (dt - t_hit);
  CHECK(o.impacts[0] == 1);
  CHECK(o.p[0].v.x == Approx(vr.x).margin(1e-9));
  CHECK(o.p[0].v.y == Approx(vr.y).margin(1e-9));
  CHECK(o.p[0].x.x == Approx(x_expected.x).margin(1e-9));
  CHECK(o.p[0].x.y == Approx(x_expected.y).margin(1e-9));
}


TEST_CASE("no particle leaks through a wall at huge time steps", "[push][walls][leak]") {
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  for (const double en : {1.0, 0.5, 0.0}) {
    std::int64_t violations = 0;
    // 50 m/s with dt = 5 ms: 0.25 m per step, 80 wall thicknesses
    const auto o = run_steps<double, DragNone, IntegratorExponential>(fast_cloud(4000, 50.0, 1e-3, 7), bed, gas,
                                                                       uniform_walls<double>(en, 1.0),
                                                                       params<double>(5e-3, {0, 0, -g0}), 40, &violations);
    INFO("e_n = " << en);
    CHECK(violations == 0);
    for (auto s : o.status) CHECK(s == status_active);
  }
  // Particles inside the tube fired radially at the tube wall, horizontally: the only way out is
  // through the wall, so every one must still be inside the tube (r < R_i) at the same height.
  std::vector<HostParticle<double>> radial;
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    radial.push_back({{0.01 * std::cos(a), 0.01 * std::sin(a), 0.1}, {80 * std::cos(a), 80 * std::sin(a), 0}, 1e-3});
  }
  std::int64_t violations = 0;
  const auto o = run_steps<double, DragNone, IntegratorExponential>(radial, bed, gas, uniform_walls<double>(1.0, 1.0),
                                                                     params<double>(0.02, {0, 0, 0}), 25, &violations);
  CHECK(violations == 0);
  for (const auto& q : o.p) {
    CHECK(std::hypot(q.x.x, q.x.y) < 0.025);
    CHECK(q.x.z == Approx(0.1).margin(1e-12));
  }
}

namespace {

// n particles of diameter d in the gas within `reach` of the point (r_t, z_t) of the r-z plane, at
// random azimuths, each fired at that point (at its own azimuth) at `speed`.
std::vector<HostParticle<double>> aimed_at(double r_t, double z_t, std::size_t n, double speed, double d, double reach,
                                           std::uint64_t seed) {
  const SpoutBed<double> bed{SpoutBedParams{}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0), A(0.0, 2.0 * M_PI);
  std::vector<HostParticle<double>> out;
  while (out.size() < n) {
    const double r = r_t + reach * U(rng), z = z_t + reach * U(rng), a = A(rng);
    if (r < 0.0 || z < 0.0) continue;
    const Vec3<double> x{r * std::cos(a), r * std::sin(a), z}, t{r_t * std::cos(a), r_t * std::sin(a), z_t};
    if (bed.phi(x) < 0.5 * d * 1.01 || norm(t - x) < 1e-4) continue;
    out.push_back({x, (t - x) * (speed / norm(t - x)), d});
  }
  return out;
}

}  // namespace

TEST_CASE("corners and edges: particles fired into the rim gap, at the tube's four edges and into the vessel's corners never leak",
          "[push][walls][leak]") {
  // The flagship bed: the tube wall is r 25..28 mm, z 15..215 mm (its lower rims 15 mm over the
  // distributor), the vessel r 75 mm, z 0..600 mm. Each target is a concave corner (vessel and
  // plate, vessel and lid) or a convex edge (the tube's rims), where a gradient is ambiguous and a
  // step can meet two walls; every particle starts within 12 mm of it, so its first step reaches it.
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  struct Target { const char* name; double r, z; };
  const Target targets[] = {{"gap under the rim, inner edge", 0.025, 0.015}, {"gap under the rim, outer edge", 0.028, 0.015},
                            {"top rim, inner edge", 0.025, 0.215},           {"top rim, outer edge", 0.028, 0.215},
                            {"vessel and distributor", 0.075, 0.0},          {"vessel and lid", 0.075, 0.6},
                            {"gap: distributor below the rim", 0.0265, 0.0}};
  for (const double dt : {5e-3, 2e-2}) {
    for (const double en : {1.0, 0.5}) {
      for (const Target& t : targets) {
        INFO(t.name << ", dt = " << dt << " s, e_n = " << en);
        std::int64_t violations = 0;
        ParticleStore<double> p(2000);
        load(p, aimed_at(t.r, t.z, 2000, 50.0, 1e-3, 0.012, 17));
        const auto prm = params<double>(dt, {0, 0, -g0});
        std::size_t missed = 0;
        for (int step = 0; step < 20; ++step) {
          push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, uniform_walls<double>(en, 1.0), prm);
          violations += count_wall_violations(Exec(), p, bed);
          if (step == 0)   // each met a wall within 17 mm of the corner (its path) in its first step
            for (auto n : read(p).impacts) missed += n == 0 ? 1 : 0;
        }
        CHECK(violations == 0);
        CHECK(missed == 0);
        for (auto s : read(p).status) CHECK(s == status_active);
      }
    }
  }
}

TEST_CASE("kinetic energy is conserved with e_n = e_t = 1, no gas and no gravity", "[push][walls][energy]") {
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  auto init = fast_cloud(5000, 20.0, 1e-3, 11);
  ParticleStore<double> p(init.size());
  load(p, init);
  const auto prm = params<double>(1e-3, {0, 0, 0});
  const auto walls = uniform_walls<double>(1.0, 1.0);
  std::int64_t impacts = 0, violations = 0;
  for (int s = 0; s < 1200; ++s) {
    const PushTally t = push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    impacts += t.v[tally::impacts];
    violations += count_wall_violations(Exec(), p, bed);
  }
  const auto o = read(p);
  CHECK(impacts > 1000000);
  CHECK(violations == 0);
  double worst = 0;
  for (const auto& q : o.p) worst = std::max(worst, std::abs(norm(q.v) / 20.0 - 1.0));
  CHECK(worst < 1e-9);
  for (auto s : o.status) CHECK(s == status_active);   // a particle frozen in error keeps its speed
}

#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
TEST_CASE("the same particles on 1 thread (Serial) and on 2 threads (OpenMP)", "[push][determinism]") {
  REQUIRE(Kokkos::OpenMP().concurrency() >= 2);
  const SpoutBedParams gp;
  const SpoutBed<double> bed(gp);
  const SpoutGas<double> gas(SpoutGasParams{0.025, 0.028, 0.075, 0.01, 0.015, 0.215, 10.0, 0.5, 30.0});
  const auto walls = uniform_walls<double>(0.8, 0.9);
  const auto prm = params<double>(2e-4, {0, 0, -g0});
  const auto init = fast_cloud(3000, 2.0, 1e-3, 3);
  const auto a = run_steps<double, DragSchillerNaumann, IntegratorExponential, SpoutGas<double>, Kokkos::Serial>(
      init, bed, gas, walls, prm, 400);
  const auto b = run_steps<double, DragSchillerNaumann, IntegratorExponential, SpoutGas<double>, Kokkos::OpenMP>(
      init, bed, gas, walls, prm, 400);
  std::size_t same = 0;
  for (std::size_t i = 0; i < init.size(); ++i) {
    const bool eq = a.p[i].x.x == b.p[i].x.x && a.p[i].x.y == b.p[i].x.y && a.p[i].x.z == b.p[i].x.z &&
                    a.p[i].v.x == b.p[i].v.x && a.p[i].v.y == b.p[i].v.y && a.p[i].v.z == b.p[i].v.z &&
                    a.impacts[i] == b.impacts[i];
    same += eq ? 1 : 0;
  }
  CHECK(same == init.size());
  std::uint64_t total_impacts = 0;
  for (auto k : a.impacts) total_impacts += k;
  CHECK(total_impacts > 1000);   // the comparison covered many wall impacts
}
#else
TEST_CASE("repeatable particles on the only host backend of this Kokkos build", "[push][determinism]") {
  WARN("this Kokkos lacks Serial or OpenMP: 1-vs-2-thread determinism is checked by ctest cli.small_run only (--threads 1 against 2)");
  const SpoutBed<double> bed{SpoutBedParams{}};
  const SpoutGas<double> gas(SpoutGasParams{0.025, 0.028, 0.075, 0.01, 0.015, 0.215, 10.0, 0.5, 30.0});
  const auto init = fast_cloud(3000, 2.0, 1e-3, 3);
  const auto prm = params<double>(2e-4, {0, 0, -g0});
  const auto a = run_steps<double, DragSchillerNaumann, IntegratorExponential>(init, bed, gas, uniform_walls<double>(0.8, 0.9), prm, 400);
  const auto b = run_steps<double, DragSchillerNaumann, IntegratorExponential>(init, bed, gas, uniform_walls<double>(0.8, 0.9), prm, 400);
  for (std::size_t i = 0; i < init.size(); ++i) CHECK(a.p[i].x.z == b.p[i].x.z);
}
#endif
