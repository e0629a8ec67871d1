// test_wall_models_push.cpp: the impact models inside the push kernel: the statistics recorder
// on synthetic impacts, no leaks with every model at huge time steps, total kinetic energy with
// friction and spin, resting on the distributor, and determinism with rough walls; sustained
// contact against closed forms (Coulomb sliding and holding, sliding to rolling), the rest speed's
// bounces per landing, and float against double on the flagship.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "push_harness.hpp"
#include "scene.hpp"
#include "sdf_grid.hpp"
#include "simulation.hpp"
#include "zone_statistics.hpp"

using namespace spoutflow;
using namespace spoutflow::test;
using Exec = Kokkos::DefaultExecutionSpace;
using Mem = Exec::memory_space;

namespace {

// Every preset of the scene files, as a WallModel (same parameters as the scene defaults).
WallModel<double> preset(const std::string& name) {
  WallModel<double> m{};
  m.e_n = 0.82;
  m.e_t = 0.9;
  m.friction = 0.3;
  m.beta0 = 0.0;
  m.yield_velocity = 0.3;
  m.power_a = 0.82;
  m.power_b = 0.25;
  if (name == "grant-tabakoff") { m.normal = NormalLaw::grant_tabakoff; m.tangential = TangentialLaw::grant_tabakoff; }
  if (name == "forder") { m.normal = NormalLaw::forder; m.tangential = TangentialLaw::forder; }
  if (name == "thornton-ning") m.normal = NormalLaw::thornton_ning;
  if (name == "power-law") m.normal = NormalLaw::power_law;
  if (name == "hard-sphere") m.tangential = TangentialLaw::friction;
  if (name == "sommerfeld-huber") { m.tangential = TangentialLaw::friction; m.roughness_sigma = 10.0 * M_PI / 180.0; }
  return m;
}

WallModelSet<double> all_walls(const WallModel<double>& m) {
  WallModelSet<double> s{};
  for (auto& w : s.wall) w = m;
  return s;
}

double total_ke(const ParticleStore<double>& p) {   // per unit mass: |v|^2/2 + (1/5) R^2 |w|^2
  double e = 0;
  Kokkos::parallel_reduce(
      "test::ke", Kokkos::RangePolicy<Exec>(0, p.size()),
      KOKKOS_LAMBDA(const std::size_t i, double& s) {
        const double r = 0.5 * p.d(i);
        s += 0.5 * (p.vx(i) * p.vx(i) + p.vy(i) * p.vy(i) + p.vz(i) * p.vz(i)) +
             0.2 * r * r * (p.wx(i) * p.wx(i) + p.wy(i) * p.wy(i) + p.wz(i) * p.wz(i));
      },
      e);
  return e;
}

}  // namespace

TEST_CASE("impact statistics come out exact on synthetic impacts", "[impact][statistics]") {
  // 1000 impacts on the distributor in the gap: speed k*0.01 m/s, angle 5.5 + (k % 9) * 10 degrees,
  // e_n = 0.5, e_t = 0.25; histograms and sums are known in closed form.
  ImpactRecorder<Mem> rec("test");
  const int n = 1000;
  Kokkos::parallel_for(
      "test::record", Kokkos::RangePolicy<Exec>(0, n), KOKKOS_LAMBDA(const int k) {
        const double theta = (5.5 + double(k % 9) * 10.0) * M_PI / 180.0;
        rec.record(int(wall_distributor), int(zone_gap), 0.01 * double(k), theta, 0.5, 0.25);
      });
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rec.data);
  CHECK(h(wall_distributor, istat::count) == n);
  CHECK(h(num_walls + zone_gap, istat::count) == n);
  CHECK(h(wall_vessel, istat::count) == 0);
  // sum of speeds = 0.01 * n (n - 1) / 2 = 4995 m/s, in units of 1e-6
  CHECK(h(wall_distributor, istat::vn_sum) == 4995000000LL);
  CHECK(h(wall_distributor, istat::en_sum) == 500000LL * n);
  CHECK(h(wall_distributor, istat::et_sum) == 250000LL * n);
  // sum of angles: each impact's angle rounded to 1e-6 rad on its own (the fixed-point unit), summed here
  std::int64_t theta_sum = 0;
  for (int k = 0; k < n; ++k) theta_sum += std::llround((5.5 + double(k % 9) * 10.0) * M_PI / 180.0 * 1e6);
  CHECK(h(wall_distributor, istat::theta_sum) == theta_sum);
  // the zone row (the gap) gets the same sums and histograms as the wall row
  const int zr = num_walls + zone_gap;
  CHECK(h(zr, istat::vn_sum) == 4995000000LL);
  CHECK(h(zr, istat::theta_sum) == theta_sum);
  CHECK(h(zr, istat::en_sum) == 500000LL * n);
  CHECK(h(zr, istat::et_sum) == 250000LL * n);
  for (int f = istat::angle_hist; f < istat::fields; ++f) CHECK(h(zr, f) == h(wall_distributor, f));
  for (int r = 0; r < istat::rows; ++r)   // and no other row gets anything
    if (r != wall_distributor && r != zr)
      for (int f = 0; f < istat::fields; ++f) CHECK(h(r, f) == 0);
  // angles 5.5, 15.5, ... 85.5 deg fall in bins 1, 3, 5, ... 17; k % 9 == j for 112 or 111 values of k
  for (int b = 0; b < istat::angle_bins; ++b) {
    const int j = (b - 1) / 2;   // odd bin b = 1 + 2 j holds angle 5.5 + 10 j; j = 0 gets the extra k = 999
    const std::int64_t expect = (b % 2 == 1) ? (j == 0 ? 112 : 111) : 0;
    INFO("angle bin " << b);
    CHECK(h(wall_distributor, istat::angle_hist + b) == expect);
  }
  // speeds 0 .. 9.99 m/s in 0.25 m/s bins: 25 per bin up to 5 m/s, the rest (500) in the open bin
  for (int b = 0; b + 1 < istat::speed_bins; ++b) CHECK(h(wall_distributor, istat::speed_hist + b) == 25);
  CHECK(h(wall_distributor, istat::speed_hist + istat::speed_bins - 1) == 500);
}

TEST_CASE("impact statistics through the push: one core at 2 m/s and 30 degrees onto the distributor", "[impact][statistics]") {
  // v = (sqrt 3, 0, -1): |v| = 2 m/s at 30 degrees to the plate, normal speed exactly 1 m/s. No
  // gravity, no drag: it meets the distributor (the gap zone: r = 10 mm < the tube's 25 mm,
  // below its rim at 15 mm) mid-step. Expected by hand: count 1 in the distributor's row and in
  // the gap's; vn_sum = 1 m/s / 1e-6 = 1000000; theta_sum = round(pi/6 / 1e-6) = 523599; the
  // angle bin 30 / 5 = 6 (5-degree bins from the wall plane), the speed bin 1.0 / 0.25 = 4;
  // e_n, e_t sums 0.9e6 and 0.8e6.
  const double d = 1e-3, r = 0.5 * d, h0 = 0.2e-3;
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  const FixedRestitution<double> w = uniform_walls<double>(0.9, 0.8);
  for (const bool measuring : {true, false}) {
    ParticleStore<double> p(1);
    load(p, {{{0.01, 0.0, r + h0}, {std::sqrt(3.0), 0.0, -1.0}, d}});
    ImpactRecorder<Mem> rec("test");
    const PushTally t = push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, w,
                                       params<double>(1e-3, {0, 0, 0}), rec.measuring(measuring));
    CHECK(t.v[tally::impacts] == 1);   // resolved either way
    const auto hh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rec.data);
    INFO("measuring " << measuring);
    if (!measuring) {   // the warm-up: nothing in the tables
      for (int row = 0; row < istat::rows; ++row)
        for (int f = 0; f < istat::fields; ++f) CHECK(hh(row, f) == 0);
      continue;
    }
    for (const int row : {int(wall_distributor), num_walls + int(zone_gap)}) {
      INFO("row " << row);
      CHECK(hh(row, istat::count) == 1);
      CHECK(hh(row, istat::vn_sum) == 1000000);
      CHECK(hh(row, istat::theta_sum) == std::llround(M_PI / 6.0 * 1e6));
      CHECK(hh(row, istat::en_sum) == 900000);
      CHECK(hh(row, istat::et_sum) == 800000);
      for (int b = 0; b < istat::angle_bins; ++b) CHECK(hh(row, istat::angle_hist + b) == (b == 6 ? 1 : 0));
      for (int b = 0; b < istat::speed_bins; ++b) CHECK(hh(row, istat::speed_hist + b) == (b == 4 ? 1 : 0));
    }
    std::int64_t elsewhere = 0;
    for (int row = 0; row < istat::rows; ++row)
      if (row != wall_distributor && row != num_walls + zone_gap) elsewhere += hh(row, istat::count);
    CHECK(elsewhere == 0);
  }
}

TEST_CASE("zone velocity histogram gives the median of a known distribution", "[statistics]") {
  // 2001 particles in the annulus with v_z = -1 + k * 0.001 m/s: mean 0, median 0.
  const int n = 2001;
  ParticleStore<double> p(n);
  std::vector<HostParticle<double>> init;
  for (int k = 0; k < n; ++k) init.push_back({{0.05, 0.0, 0.05 + 1e-5 * k}, {0, 0, -1.0 + 0.001 * k}, 1e-3});
  load(p, init);
  const SpoutBed<double> bed{SpoutBedParams{}};
  ZoneHistogram<Mem> hist("h", num_zones, zstat::vz_bins);
  const ZoneSample z = sample_zones(Exec(), p, bed, hist);
  CHECK(z.v[zstat::count + zone_annulus] == n);
  CHECK(z.v[zstat::vz_sum + zone_annulus] == 0);
  const auto hh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), hist);
  const double median = histogram_median(&hh(zone_annulus, 0), zstat::vz_bins, -zstat::vz_range - zstat::vz_bin, zstat::vz_bin);
  CHECK(median == Approx(0.0).margin(0.5 * zstat::vz_bin));
}

TEST_CASE("no leaks with every impact model: fast particles, huge time steps, flagship geometry", "[impact][leak]") {
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  for (const char* name : {"fixed", "grant-tabakoff", "forder", "thornton-ning", "power-law", "hard-sphere", "sommerfeld-huber"}) {
    const auto walls = all_walls(preset(name));
    const auto init = fast_cloud(20000, 10.0, 1e-3, 5);   // 5 cm per step: 17 wall thicknesses
    ParticleStore<double> p(init.size(), walls.any_rotation());
    load(p, init);
    auto prm = params<double>(5e-3, {0, 0, -9.81});
    std::int64_t violations = 0, impacts = 0, errors = 0;
    for (int s = 0; s < 100; ++s) {   // 2e6 particle-steps per model, 1.4e7 in all
      prm.step = std::uint64_t(s);
      const PushTally t = push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
      impacts += t.v[tally::impacts];
      errors += t.v[tally::errors];
      violations += count_wall_violations(Exec(), p, bed);
    }
    INFO("model " << name);
    CHECK(violations == 0);
    CHECK(errors == 0);
    CHECK(impacts > 50000);
  }
}

TEST_CASE("friction and spin: total kinetic energy never grows, and is kept with e_n = 1, beta0 = 1", "[impact][energy]") {
  const SpoutBed<double> bed{SpoutBedParams{}};
  const QuiescentGas<double> gas;
  for (const double beta0 : {1.0, 0.0, -0.5}) {
    WallModel<double> m = preset("hard-sphere");
    m.e_n = beta0 == 1.0 ? 1.0 : 0.9;
    m.beta0 = beta0;
    if (beta0 == 1.0) m.friction = 1e6;   // always sticking: the perfectly rough elastic wall (docs/physics.md 2.4)
    const auto walls = all_walls(m);
    ParticleStore<double> p(2000, true);
    load(p, fast_cloud(2000, 10.0, 1e-3, 9));
    auto prm = params<double>(2e-3, {0, 0, 0});
    double ke = total_ke(p);
    const double ke0 = ke;
    bool never_grew = true;
    for (int s = 0; s < 300; ++s) {
      prm.step = std::uint64_t(s);
      push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
      const double e = total_ke(p);
      never_grew = never_grew && e <= ke * (1 + 1e-12);
      ke = e;
    }
    INFO("beta0 = " << beta0);
    CHECK(never_grew);
    if (beta0 == 1.0) CHECK(ke == Approx(ke0).epsilon(1e-9));
    else CHECK(ke < 0.5 * ke0);
  }
}

TEST_CASE("with every model a ball dropped on the distributor stays out of the wall and ends on or above it",
          "[impact][walls]") {
  const SpoutBed<double> bed(tall_bed(1.0));
  const QuiescentGas<double> gas;
  // Thornton-Ning and the capped power law are elastic (e = 1) below a threshold speed, so they
  // bounce for ever; every other model dissipates normal energy and must bring the ball to rest.
  for (const char* name : {"fixed", "grant-tabakoff", "forder", "power-law", "thornton-ning", "hard-sphere", "sommerfeld-huber"}) {
    const bool elastic_at_low_speed = std::string(name) == "power-law" || std::string(name) == "thornton-ning";
    const auto walls = all_walls(preset(name));
    ParticleStore<double> p(1, walls.any_rotation());
    load(p, std::vector<HostParticle<double>>{{{0.05, 0, 0.2}, {0.3, 0.1, 0}, 1e-3}});
    auto prm = params<double>(1e-3, {0, 0, -9.81});
    std::int64_t violations = 0;
    for (int s = 0; s < 8000; ++s) {
      prm.step = std::uint64_t(s);
      push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
      violations += count_wall_violations(Exec(), p, bed);
    }
    const auto o = read(p);
    INFO("model " << name);
    CHECK(violations == 0);
    CHECK(o.status[0] == status_active);
    CHECK(bed.phi(o.p[0].x) >= 0.5e-3);   // the invariant as the kernel evaluates it (z itself may round below r)
    if (!elastic_at_low_speed) CHECK(std::abs(o.p[0].v.z) < 1e-6);
  }
}

#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
TEST_CASE("rough walls: the same particles on 1 thread (Serial) and 2 threads (OpenMP)", "[impact][determinism]") {
  const SpoutBed<double> bed{SpoutBedParams{}};
  const SpoutGas<double> gas(SpoutGasParams{0.025, 0.028, 0.075, 0.01, 0.015, 0.215, 10.0, 0.5, 30.0});
  const auto walls = all_walls(preset("sommerfeld-huber"));
  const auto init = fast_cloud(3000, 3.0, 1e-3, 21);
  auto run = [&](auto exec) {
    using E = decltype(exec);
    ParticleStore<double, typename E::memory_space> p(init.size(), true);
    load(p, init);
    auto prm = params<double>(2e-4, {0, 0, -9.81});
    prm.seed = 77;
    for (int s = 0; s < 300; ++s) {
      prm.step = std::uint64_t(s);
      push_particles(exec, p, bed, gas, DragSchillerNaumann{}, IntegratorExponential{}, walls, prm);
    }
    auto st = read(p);
    auto wx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.wx);
    return std::make_pair(st, std::vector<double>(wx.data(), wx.data() + wx.extent(0)));
  };
  const auto a = run(Kokkos::Serial());
  const auto b = run(Kokkos::OpenMP());
  std::size_t same = 0;
  std::uint64_t impacts = 0;
  for (std::size_t i = 0; i < init.size(); ++i) {
    same += (a.first.p[i].x.x == b.first.p[i].x.x && a.first.p[i].v.z == b.first.p[i].v.z &&
             a.second[i] == b.second[i]) ? 1 : 0;
    impacts += a.first.impacts[i];
  }
  CHECK(same == init.size());
  CHECK(impacts > 1000);
}
#endif

// ---------------------------------------------------------------------------------------------
// Sustained contact (integrators.hpp contact_segment): Coulomb friction while resting or sliding
// on the distributor, against closed-form solutions written out here. A 1 mm glass core sits on
// the distributor (z = r, in the gap under the tube, n = +z), gravity g along -z gives N/m = g;
// a uniform gas along -x with Stokes drag (lambda = 18 mu/(rho_p d^2), constant) drives it.

namespace {

constexpr double g_acc = 9.81;

struct ContactRun {
  std::vector<double> x, vx, wy;   // per step, after it
};

template <class Real = double>
ContactRun slide(double mu, double u, double v0, double d, double dt, int steps, bool spin, bool stokes = true) {
  const double x0 = 0.07;
  const WallModelSet<Real> walls = friction_walls<Real>(mu);
  const SpoutBed<Real> bed(SpoutBedParams{});
  const UniformGas<Real> gas{{Real(u), Real(0), Real(0)}};
  ParticleStore<Real> p(1, spin);
  // on the plate within the contact tolerance, clear of the SDF's rounding: z = r (1 + tol/2)
  const double z0 = 0.5 * d * (1.0 + 0.5 * double(default_contact_tol<Real>()));
  load(p, std::vector<HostParticle<Real>>{{{Real(x0), Real(0), Real(z0)}, {Real(v0), Real(0), Real(0)}, Real(d)}});
  auto prm = params<Real>(dt, {0, 0, -g_acc});
  ContactRun out;
  for (int s = 0; s < steps; ++s) {
    prm.step = std::uint64_t(s);
    if (stokes) push_particles(Exec(), p, bed, gas, DragStokes{}, IntegratorExponential{}, walls, prm);
    else push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    const auto st = read(p);
    INFO("step " << s << ": x " << st.p[0].x.x << " " << st.p[0].x.z << ", v " << st.p[0].v.x << " " << st.p[0].v.z);
    REQUIRE(st.status[0] == status_active);
    REQUIRE(st.impacts[0] == 0u);   // it never leaves the plate: no impacts, only contact
    out.x.push_back(double(st.p[0].x.x));
    out.vx.push_back(double(st.p[0].v.x));
    CHECK(double(st.p[0].x.z) == double(Real(z0)));   // it slides on the plate, neither sinking nor lifting
    CHECK(std::abs(double(st.p[0].v.z)) < 1e-12);
    if (spin) {
      auto wy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.wy);
      out.wy.push_back(double(wy(0)));
    }
  }
  return out;
}

double stokes_rate(double d) { return 18.0 * 1.81e-5 / (2500.0 * d * d); }

}  // namespace

TEST_CASE("Coulomb contact, point mass: a core on the distributor under gas drag slides, decelerates or holds",
          "[impact][contact]") {
  const double d = 1e-3, lam = stokes_rate(d), dt = 1e-3;   // lambda = 0.13 /s
  SECTION("mu g < lambda |u|: slides from rest, v -> u + mu g / lambda (kinetic friction against the motion)") {
    const double mu = 0.01, u = -1.0;   // lambda |u| = 0.130 > mu g = 0.0981
    const auto r = slide(mu, u, 0.0, d, dt, 100, false);
    const double vterm = u + mu * g_acc / lam;   // -0.2472 m/s
    for (int s : {0, 9, 49, 99}) {
      const double t = dt * (s + 1);
      INFO("t = " << t);
      CHECK(r.vx[s] == Approx(vterm * (1 - std::exp(-lam * t))).epsilon(1e-9));
      CHECK(r.x[s] - 0.07 == Approx(vterm * (t - (1 - std::exp(-lam * t)) / lam)).epsilon(1e-8));
    }
  }
  SECTION("lambda |u| < mu g: static friction holds it, bit for bit") {
    const auto r = slide(0.3, -1.0, 0.0, d, dt, 100, false);   // 0.130 < 2.94 m/s^2
    for (std::size_t s = 0; s < r.x.size(); ++s) {
      CHECK(r.x[s] == 0.07);
      CHECK(r.vx[s] == 0.0);
    }
  }
  SECTION("launched at 0.1 m/s against mu g: decelerates as dv/dt = lambda (u - v) + mu g, stops, then holds") {
    const double mu = 0.3, u = -1.0, v0 = -0.1;
    const auto r = slide(mu, u, v0, d, dt, 100, false);
    const double vinf = u + mu * g_acc / lam;   // friction along +x while it moves along -x
    const double t_stop = std::log((vinf - v0) / vinf) / lam;   // 0.0355 s
    const double x_stop = vinf * t_stop + (v0 - vinf) * (1 - std::exp(-lam * t_stop)) / lam;
    for (int s : {4, 19, 29}) {
      const double t = dt * (s + 1);
      INFO("t = " << t);
      CHECK(r.vx[s] == Approx(vinf + (v0 - vinf) * std::exp(-lam * t)).epsilon(1e-9));
    }
    // stopped at the start of the step that would reach t_stop (step 35, reported after it: index
    // 35 is the first at rest), up to |v| dt/2 <= mu g dt^2 short of x_stop
    for (std::size_t s = std::size_t(std::floor(t_stop / dt)); s < r.x.size(); ++s) {
      CHECK(r.vx[s] == 0.0);
      CHECK(r.x[s] == r.x.back());
    }
    CHECK(r.x.back() - 0.07 == Approx(x_stop).margin(mu * g_acc * dt * dt));
  }
  SECTION("float: the same hold and the same sliding velocity to float accuracy") {
    const auto hold = slide<float>(0.3, -1.0, 0.0, d, dt, 50, false);
    CHECK(hold.x.back() == double(0.07f));
    CHECK(hold.vx.back() == 0.0);
    const auto sl = slide<float>(0.01, -1.0, 0.0, d, dt, 100, false);
    const double vterm = -1.0 + 0.01 * g_acc / lam;
    CHECK(sl.vx.back() == Approx(vterm * (1 - std::exp(-lam * 0.1))).epsilon(1e-4));
  }
}

TEST_CASE("Coulomb contact with spin: sliding ends in rolling at 5/7 of the launch speed, drag rolls it, never holds it",
          "[impact][contact]") {
  const double d = 1e-3, R = 0.5 * d;
  SECTION("no gas: v = v0 - mu g t while slipping, then rolling at (5/7) v0 with omega = n x v / R") {
    // A solid sphere launched at v0 without spin: the kinetic friction mu g slows v and spins it up,
    // d(omega_y)/dt = -(5/(2R)) mu g; the slip v - R omega_y ends at t_s = 2 v0 / (7 mu g).
    const double mu = 0.3, v0 = -0.1, dt = 1e-4;
    const double t_s = 2 * std::abs(v0) / (7 * mu * g_acc);   // 9.71 ms
    const auto r = slide(mu, 0.0, v0, d, dt, 200, true, /*stokes*/ false);
    for (int s : {9, 49, 89}) {
      const double t = dt * (s + 1);
      INFO("sliding, t = " << t);
      REQUIRE(t < t_s);
      CHECK(r.vx[s] == Approx(v0 + mu * g_acc * t).epsilon(1e-10));
      CHECK(r.wy[s] == Approx(-2.5 * mu * g_acc * t / R).epsilon(1e-10));
    }
    for (int s : {99, 150, 199}) {
      INFO("rolling, step " << s);
      CHECK(r.vx[s] == Approx(5.0 / 7.0 * v0).epsilon(1e-12));
      CHECK(r.wy[s] == Approx(5.0 / 7.0 * v0 / R).epsilon(1e-12));   // omega_y = v_x / R (n x v / R)
    }
    // distance: the slipping parabola to t_s, then (5/7) v0; the slip's end is placed at a step end
    const double T = 200 * dt;
    const double x_exact = v0 * t_s + 0.5 * mu * g_acc * t_s * t_s + 5.0 / 7.0 * v0 * (T - t_s);
    CHECK(r.x.back() - 0.07 == Approx(x_exact).margin(std::abs(v0) * dt));
  }
  SECTION("uniform gas, Stokes drag and Stokes spin torque: rolls from rest towards (3/7) u at the rate (5/3) lambda") {
    // Rolling (v = R omega_y) with dv/dt = lambda (u - v) + f and (2/5) R^2 d(omega)/dt =
    // -(2/5) R^2 kappa omega - R f, kappa = (10/3) lambda: (7/5) dv/dt = lambda u - (lambda + 2 kappa/5) v,
    // so v = (3/7) u (1 - exp(-(5/3) lambda t)). The friction needed grows towards (4/7) lambda |u| =
    // 1.5 m/s^2 (1.40 by t = 0.1 s) and stays below mu g = 2.94: it rolls, where a point mass is held (lambda |u| = 2.6 < mu g).
    const double dd = 1e-4, lam = stokes_rate(dd), u = -0.2, dt = 1e-3;   // lambda = 13.0 /s
    const auto r = slide(0.3, u, 0.0, dd, dt, 100, true);
    for (int s : {9, 49, 99}) {
      const double t = dt * (s + 1);
      INFO("t = " << t);
      CHECK(r.vx[s] == Approx(3.0 / 7.0 * u * (1 - std::exp(-5.0 / 3.0 * lam * t))).epsilon(1e-9));
      CHECK(r.wy[s] == Approx(r.vx[s] / (0.5 * dd)).epsilon(1e-12));
    }
    const auto held = slide(0.3, u, 0.0, dd, dt, 20, false);   // the same core without spin: held
    CHECK(held.x.back() == 0.07);
  }
}

namespace {

// A 1 mm core on the inside of the vessel wall (radius R = 0.075 m) at +x, a body acceleration
// a = 9.81 m/s^2 along +x, no gas drag, a frictionless wall, launched at v0 along +y: its centre
// moves on the circle rho = R - r, pressed on by a cos(phi) + v^2/rho > 0 wherever it goes (a
// pendulum with "gravity" along +x, or a loop when v0^2 > 5 a rho). Energy per unit mass
// E = v^2/2 - a x is conserved. Records the angle (unwrapped) and checks every step.
struct Swing {
  std::vector<double> t, phi;
};
Swing swing_on_vessel_wall(double v0, double dt, int steps) {
  const double d = 1e-3, r = 0.5 * d, rho = 0.075 - r, a = 9.81;
  const SpoutBed<double> bed(SpoutBedParams{});
  const QuiescentGas<double> gas;
  const auto walls = uniform_walls<double>(0.9, 1.0);
  ParticleStore<double> p(1);
  const double tol = double(default_contact_tol<double>()) * r;
  load(p, std::vector<HostParticle<double>>{{{rho - 0.5 * tol, 0.0, 0.3}, {0.0, v0, 0.0}, d}});
  auto prm = params<double>(dt, {a, 0, 0});
  const double e0 = 0.5 * v0 * v0 - a * (rho - 0.5 * tol);
  Swing out;
  double phi = 0;
  for (int s = 0; s < steps; ++s) {
    prm.step = std::uint64_t(s);
    const PushTally t = push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    const auto st = read(p);
    const Vec3<double> x = st.p[0].x, v = st.p[0].v;
    INFO("v0 " << v0 << ", step " << s << ": x " << x.x << " " << x.y << " " << x.z << ", v " << v.x << " " << v.y);
    REQUIRE(t.v[tally::truncated] == 0);
    REQUIRE(t.v[tally::impacts] == 0);   // contact all the way: no grazing micro-impacts
    REQUIRE(st.status[0] == status_active);
    CHECK(std::hypot(x.x, x.y) <= rho + 1e-15);              // never inside the wall (phi >= r, to rounding)
    CHECK(std::hypot(x.x, x.y) == Approx(rho).margin(tol));   // and never off it
    CHECK(x.z == 0.3);
    // The slide rule keeps the speed through each turn and takes off the work of the lift, so
    // what is left is third order in the 0.2 r advance per re-projection: 1e-4 of v0^2/2 over
    // hundreds of re-projections (without the lift's work: +0.5 % per pendulum swing).
    CHECK(0.5 * dot(v, v) - a * x.x == Approx(e0).margin(1e-4 * 0.5 * v0 * v0));
    const double step_phi = std::remainder(std::atan2(x.y, x.x) - phi, 2 * M_PI);
    phi += step_phi;
    out.t.push_back(dt * (s + 1));
    out.phi.push_back(phi);
  }
  return out;
}

}  // namespace

TEST_CASE("sliding on a curved wall: a core pressed on the vessel wall swings or loops as a frictionless bead",
          "[impact][contact]") {
  const double r = 0.5e-3, rho = 0.075 - r, a = 9.81;
  SECTION("1 m/s: a pendulum, amplitude and period from the complete elliptic integral") {
    // v0^2/2 = a rho (1 - cos phi_max); T = 4 sqrt(rho/a) K(sin(phi_max/2)), K = pi/(2 AGM(1, cos(phi_max/2))).
    // Each 5 ms step slides 5 mm along a wall that curves away from the tangent path by s^2/(2 rho);
    // before the slide rule each 0.2 r advance re-found the wall by bisection and the trace budget
    // ran out in the first step.
    const double v0 = 1.0, dt = 5e-3;
    const double phi_max = std::acos(1 - v0 * v0 / (2 * a * rho));
    double ag = 1.0, gg = std::cos(0.5 * phi_max);
    for (int k = 0; k < 30; ++k) {
      const double an = 0.5 * (ag + gg);
      gg = std::sqrt(ag * gg);
      ag = an;
    }
    const double period = 4 * std::sqrt(rho / a) * M_PI / (2 * ag);   // 0.606 s
    const Swing s = swing_on_vessel_wall(v0, dt, int(std::ceil(1.2 * period / dt)));
    double top = 0, t_back = -1;
    for (std::size_t k = 0; k < s.phi.size(); ++k) {
      top = std::max(top, s.phi[k]);
      if (t_back < 0 && k > 0 && s.phi[k - 1] < 0 && s.phi[k] >= 0)   // back through phi = 0, upwards
        t_back = s.t[k - 1] + (s.t[k] - s.t[k - 1]) * (-s.phi[k - 1]) / (s.phi[k] - s.phi[k - 1]);
    }
    CHECK(top == Approx(phi_max).margin(0.02));   // 71.6 degrees, within 1.1 degrees
    CHECK(t_back == Approx(period).epsilon(0.02));
  }
  SECTION("10 m/s: loops round the vessel, in the time of the energy integral") {
    // v(phi) = sqrt(v0^2 - 2 a rho (1 - cos phi)); one loop takes rho * integral of dphi / v(phi)
    // over 2 pi (Simpson, 2000 intervals). The curvature alone gives the tangent path an inward
    // speed v^2 adv/(v rho) = 2.7 cm/s at the dip, above the rest speed: a slide rule that judged
    // the dip against the new normal stalled here (every step truncated, the core stuck).
    const double v0 = 10.0, dt = 5e-4;
    const int n = 2000;
    double integral = 0;
    for (int k = 0; k <= n; ++k) {
      const double ph = 2 * M_PI * k / n, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      integral += w / std::sqrt(v0 * v0 - 2 * a * rho * (1 - std::cos(ph)));
    }
    const double t_loop = rho * integral * (2 * M_PI / n) / 3;   // 0.0471 s
    const Swing s = swing_on_vessel_wall(v0, dt, int(std::ceil(2.2 * t_loop / dt)));
    double t_two = -1;
    for (std::size_t k = 1; k < s.phi.size() && t_two < 0; ++k)
      if (s.phi[k - 1] < 4 * M_PI && s.phi[k] >= 4 * M_PI)
        t_two = s.t[k - 1] + (s.t[k] - s.t[k - 1]) * (4 * M_PI - s.phi[k - 1]) / (s.phi[k] - s.phi[k - 1]);
    CHECK(t_two == Approx(2 * t_loop).epsilon(0.01));
  }
}

TEST_CASE("Coulomb contact on a curved wall: a core sliding round the vessel wall slows as v0/(1 + mu v0 t/rho)",
          "[impact][contact]") {
  // No gravity, no gas: only the wall holds the core on its circle (rho = R - r), with the normal
  // force N = v^2/rho, so kinetic friction gives dv/dt = -mu v^2/rho and v = v0/(1 + mu v0 t/rho).
  // Without the curvature term in the normal forcing the contact would have N = 0: no friction
  // (and no sustained contact at all, only grazing impacts).
  const double d = 1e-3, r = 0.5 * d, rho = 0.075 - r, mu = 0.3, v0 = 1.0, dt = 1e-3;
  const WallModelSet<double> walls = friction_walls(mu);
  const SpoutBed<double> bed(SpoutBedParams{});
  const QuiescentGas<double> gas;
  ParticleStore<double> p(1);
  const double tol = double(default_contact_tol<double>()) * r;
  load(p, std::vector<HostParticle<double>>{{{rho - 0.5 * tol, 0.0, 0.3}, {0.0, v0, 0.0}, d}});
  auto prm = params<double>(dt, {0, 0, 0});
  for (int s = 0; s < 100; ++s) {
    prm.step = std::uint64_t(s);
    const PushTally t = push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    const auto st = read(p);
    const Vec3<double> x = st.p[0].x, v = st.p[0].v;
    const double time = dt * (s + 1), expect = v0 / (1 + mu * v0 * time / rho);
    INFO("step " << s << ": x " << x.x << " " << x.y << ", |v| " << norm(v) << ", expected " << expect);
    REQUIRE(t.v[tally::truncated] == 0);
    REQUIRE(t.v[tally::impacts] == 0);
    CHECK(std::hypot(x.x, x.y) == Approx(rho).margin(tol));
    CHECK(std::abs(dot(v, x)) <= 0.2 * r / rho * norm(v) * rho);   // along the wall, to the turn of one 0.2 r advance
    // the friction direction is frozen over each 0.2 r advance (1.3 mrad of turn): 1e-3 is ample
    CHECK(norm(v) == Approx(expect).epsilon(1e-3));
  }
}

TEST_CASE("rest threshold is a speed: float and double bounce the same number of times per landing",
          "[impact][contact][float]") {
  // A ball dropped from h0 meets the plate at v0 = sqrt(2 g h0), then at e^k v0: the impacts
  // resolved are those with e^k v0 > rest_speed (the last rebound, below it, ends in contact):
  // k = 0 .. ceil(ln(rest/v0)/ln e) - 1. h0 = 0.1 m, e = 0.7, rest 0.01 m/s: 14 impacts.
  const double h0 = 0.1, e = 0.7, d = 1e-3, r = 0.5 * d;
  const double v0 = std::sqrt(2 * g_acc * h0);
  const int expect = int(std::ceil(std::log(0.01 / v0) / std::log(e)));
  REQUIRE(expect == 14);
  auto drop = [&](auto real, double rest) {
    using Real = decltype(real);
    const SpoutBed<Real> bed(tall_bed(1.0));
    const QuiescentGas<Real> gas;
    auto walls = uniform_walls<Real>(e, 1.0);
    ParticleStore<Real> p(1);
    load(p, std::vector<HostParticle<Real>>{{{Real(0.05), Real(0), Real(r + h0)}, {Real(0), Real(0), Real(0)}, Real(d)}});
    auto prm = params<Real>(1e-3, {0, 0, -g_acc});
    prm.rest_speed = Real(rest);
    for (int s = 0; s < 2000; ++s) push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm);
    const auto st = read(p);
    CHECK(double(st.p[0].v.z) == 0.0);   // at rest on the plate
    return int(st.impacts[0]);
  };
  CHECK(drop(double(0), 0.01) == expect);
  CHECK(drop(float(0), 0.01) == expect);
  // and the threshold is the key's: 0.05 m/s leaves ceil(ln(0.05/v0)/ln 0.7) = 10
  CHECK(drop(double(0), 0.05) == int(std::ceil(std::log(0.05 / v0) / std::log(e))));
  CHECK(drop(float(0), 0.05) == int(std::ceil(std::log(0.05 / v0) / std::log(e))));
}

TEST_CASE("a fast slide round the vessel wall ends its chord bounces at the rest hop height, not the rest speed",
          "[impact][contact][float]") {
  // No gravity, no gas: a core on the vessel wall (its centre on the circle rho = R - r) moving
  // at v_t = 30 m/s round it and leaving it at v0 = 0.85 m/s flies a chord and meets the wall
  // again at v0 (a chord of a circle is symmetric), then at e^k v0. The wall presses the slide on
  // with v_t^2/rho = 1200 g, where the rest threshold is the speed of the hop height
  // rest^2/(2 g0) at 1 g: v_rest = rest sqrt(v_t^2/(rho g0)) = 0.351 m/s. So the impacts are those
  // of the drop test with v_rest: ceil(ln(v_rest/v0)/ln e) = 3 at e = 0.7; a threshold of
  // 0.01 m/s alone gives 13, every ~0.1 ms apart, which ran out of impacts within a step at
  // large steps. Afterwards the core slides on at 30 m/s, held on the circle, never truncated.
  const double d = 1e-3, r = 0.5 * d, rho = 0.075 - r, e = 0.7, vt = 30.0, v0 = 0.85, rest = 0.01;
  const double v_rest = rest * std::sqrt(vt * vt / (rho * 9.80665));
  const int expect = int(std::ceil(std::log(v_rest / v0) / std::log(e)));
  REQUIRE(expect == 3);
  REQUIRE(int(std::ceil(std::log(rest / v0) / std::log(e))) == 13);   // the speed threshold's count
  auto slide = [&](auto real) {
    using Real = decltype(real);
    const SpoutBed<Real> bed{SpoutBedParams{}};
    const QuiescentGas<Real> gas;
    const auto walls = uniform_walls<Real>(e, 1.0);
    const double tol = double(default_contact_tol<Real>()) * r;
    ParticleStore<Real> p(1);
    load(p, std::vector<HostParticle<Real>>{{{Real(rho - 0.5 * tol), Real(0), Real(0.3)}, {Real(-v0), Real(vt), Real(0)}, Real(d)}});
    auto prm = params<Real>(1e-4, {0, 0, 0});
    prm.rest_speed = Real(rest);
    std::int64_t truncated = 0;
    for (int s = 0; s < 30; ++s) truncated += push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm).v[tally::truncated];
    const auto st = read(p);
    const Vec3<double> x{double(st.p[0].x.x), double(st.p[0].x.y), double(st.p[0].x.z)};
    const Vec3<double> v{double(st.p[0].v.x), double(st.p[0].v.y), double(st.p[0].v.z)};
    INFO((sizeof(Real) == 4 ? "float" : "double") << ": x " << x.x << " " << x.y << ", |v| " << norm(v));
    CHECK(truncated == 0);
    CHECK(std::hypot(x.x, x.y) == Approx(rho).margin(2 * tol));   // held on the circle
    CHECK(std::abs(dot(v, x)) <= 1e-3 * norm(v) * rho);            // moving along the wall
    CHECK(norm(v) == Approx(vt).epsilon(1e-3));                    // e_t = 1, frictionless: v_t kept
    return int(st.impacts[0]);
  };
  CHECK(slide(double(0)) == expect);
  CHECK(slide(float(0)) == expect);
}

TEST_CASE("a fast slide round the vessel-distributor corner stays in the crease: no impact, no truncated step",
          "[impact][contact][float]") {
  // Gravity holds the core on the distributor, the turn of the vessel wall (v^2/rho = 8400 m/s^2
  // at 25 m/s) on the vessel: it slides round the corner's circle, frictionless (e_t = 1), at its
  // launch speed. It starts nearer the vessel (tol/2 against tol), so it is held on the vessel
  // alone and falls onto the distributor within its first advances; put back onto the vessel it
  // is then still in the distributor, which must make the crease. Before it did, the slide
  // restarted on the vessel at the same point and stalled with every step truncated (double:
  // 0.1 mm in 40 steps), or broke into grazing impacts (float).
  const double d = 1e-3, r = 0.5 * d, rho = 0.075 - r, vt = 25.0, dt = 5e-4;
  auto slide = [&](auto real) {
    using Real = decltype(real);
    const SpoutBed<Real> bed{SpoutBedParams{}};
    const QuiescentGas<Real> gas;
    const auto walls = uniform_walls<Real>(0.7, 1.0);
    const double tol = double(default_contact_tol<Real>()) * r;
    ParticleStore<Real> p(1);
    load(p, std::vector<HostParticle<Real>>{{{Real(rho - 0.5 * tol), Real(0), Real(r + tol)}, {Real(0), Real(vt), Real(0)}, Real(d)}});
    const auto prm = params<Real>(dt, {0, 0, -g_acc});
    std::int64_t truncated = 0;
    for (int s = 0; s < 40; ++s) truncated += push_particles(Exec(), p, bed, gas, DragNone{}, IntegratorExponential{}, walls, prm).v[tally::truncated];
    const auto st = read(p);
    const Vec3<double> x{double(st.p[0].x.x), double(st.p[0].x.y), double(st.p[0].x.z)};
    const Vec3<double> v{double(st.p[0].v.x), double(st.p[0].v.y), double(st.p[0].v.z)};
    INFO((sizeof(Real) == 4 ? "float" : "double") << ": x " << x.x << " " << x.y << " " << x.z << ", v " << v.x << " " << v.y << " " << v.z);
    CHECK(st.impacts[0] == 0);
    CHECK(truncated == 0);
    CHECK(std::hypot(x.x, x.y) == Approx(rho).margin(2 * tol));   // on the vessel wall
    CHECK(x.z == Approx(r).margin(2 * tol));                       // and on the distributor
    CHECK(norm(v) == Approx(vt).epsilon(1e-3));
    const double turned = std::fmod(vt * 40 * dt / rho, 2 * M_PI);   // 40 steps: 0.5 m round the corner
    CHECK(std::atan2(x.y, x.x) == Approx(turned).margin(0.01));
  };
  slide(double(0));
  slide(float(0));
}

TEST_CASE("a slide's curvature term on the baked SDF: v^2/R of the vessel wall to within 25 % at 9 points in 10",
          "[contact][sdf]") {
  // A core on the vessel wall (its centre at rho = R - r) moving at 25 m/s along the wall at a
  // random angle to the azimuth: the wall turns its path by v_az^2/R (R = 75 mm), which the push
  // reads from the SDF normal ahead of the core. Exact on the analytic SDF (about 1/(R - r/2) for
  // 1/R, the geometry of the probe point below);
  // on the trilinear baked one the normal's tangential gradient jumps at cell faces, so over the
  // core's radius (0.5 mm, half a cell) 6 % of the estimates fell within 25 % (median 0.53,
  // 5 % below -0.06) and a fast slide's rest threshold was a coin toss.
  const double R = 0.075, r = 0.5e-3, v = 25.0;
  const SpoutBedParams g;
  const SpoutBed<double> exact(g);
  const auto baked = bake_spout_bed<double, Kokkos::DefaultHostExecutionSpace>(g, 1e-3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int n = 0, within = 0;
  double worst_exact = 0, sum = 0;
  for (int k = 0; k < 2000; ++k) {
    const double th = 2 * M_PI * U(rng), z = 0.25 + 0.25 * U(rng), a = (M_PI / 2.5) * U(rng);   // cos a > 0.3
    const Vec3<double> x{(R - r) * std::cos(th), (R - r) * std::sin(th), z};
    const Vec3<double> vel = Vec3<double>{-std::sin(th), std::cos(th), 0.0} * (v * std::cos(a)) + Vec3<double>{0, 0, v * std::sin(a)};
    const double expect = -std::pow(v * std::cos(a), 2) / R;
    const double c_exact = push_detail::curvature_forcing(exact, x, exact.query(x).n, vel, r);
    // the normal read r ahead along the tangent, r/2 nearer the wall: turned by atan(r cos a / (R - r/2))
    const double turn = std::sin(std::atan(r * std::cos(a) / (R - 0.5 * r))) / (r * std::cos(a));
    worst_exact = std::max(worst_exact, std::abs(c_exact / expect - R * turn));
    const double ratio = push_detail::curvature_forcing(baked, x, baked.query(x).n, vel, r) / expect;
    ++n;
    within += std::abs(ratio - 1) < 0.25;
    sum += ratio;
  }
  INFO("baked: " << within << " of " << n << " within 25 %, mean ratio " << sum / n);
  CHECK(worst_exact < 1e-9);
  CHECK(within >= 0.9 * n);
  CHECK(sum / n == Approx(1.0).margin(0.02));   // unbiased
}

TEST_CASE("float and double: the same impacts per particle on the distributor and the same zone velocities",
          "[impact][contact][float]") {
  // The flagship with the analytic gas, 3000 cores for 0.75 s (0.25 s warm-up), in each precision.
  // The runs start alike and may part, so they may differ by sampling noise only: zone means
  // within 4 standard errors of the difference, sqrt(2) std_vz / sqrt(particles in the zone) (a
  // bound: every particle is sampled many times); distributor impacts within 10 % (each landing
  // is a burst of ~13 impacts, so ~sqrt(13/impacts) of noise, 2 % here; measured 38 028 and
  // 38 032). Before the rest speed, float's 2e-4 r contact tolerance ended landings after ~18.5
  // impacts against double's ~26 (53 747 and 75 640 impacts here). Truncated particle-steps
  // must be 0 in both: sliding into the vessel-distributor corner once exhausted double's
  // impact budget (each re-contact a new impact) before the crease and re-contact rules.
  auto run = [](Precision prec) {
    Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml");
    s.precision = prec;
    s.count = 3000;
    s.steps = 1500;
    s.warmup = 0.25;
    s.sample_interval = 5e-3;
    s.output_dir = "test-float-double";
    validate_scene(s);
    RunOptions o;
    o.quiet = true;
    return run_scene(s, o);
  };
  const RunResult a = run(Precision::float64), b = run(Precision::float32);
  REQUIRE(a.errors == 0);
  REQUIRE(b.errors == 0);
  const double ia = double(a.walls_by_id[wall_distributor].impacts), ib = double(b.walls_by_id[wall_distributor].impacts);
  INFO("distributor impacts: double " << ia << ", float " << ib << "; resting contacts " << a.resting_contacts << ", "
                                      << b.resting_contacts);
  REQUIRE(ia > 1000);
  CHECK(std::abs(ia - ib) < 0.1 * ia);
  CHECK(a.truncated_steps == 0);   // sliding on curved walls and in corners stays within the budgets
  CHECK(b.truncated_steps == 0);
  // In these 0.75 s the bed falls onto the distributor and slides in the gap (the tube and
  // the fountain stay empty): the landings are what is compared.
  for (int z : {int(zone_annulus), int(zone_gap)}) {
    const ZoneResult& za = a.zones[std::size_t(z)];
    const ZoneResult& zb = b.zones[std::size_t(z)];
    const double n = 0.5 * (za.fraction + zb.fraction) * 3000.0;
    const double se = std::sqrt(2.0) * 0.5 * (za.std_vz + zb.std_vz) / std::sqrt(n);
    INFO("zone " << z << ": mean v_z double " << za.mean_vz << ", float " << zb.mean_vz << ", se " << se);
    REQUIRE(n > 30);
    CHECK(std::abs(za.mean_vz - zb.mean_vz) < 4 * se);
  }
}

TEST_CASE("cores at rest in the vessel-distributor corner of the baked SDF slide on: almost no truncated step",
          "[impact][contact][baked]") {
  // 200 cores placed at rest in the corner (r 72-74.5 mm, z 0-2.5 mm), grant-tabakoff walls,
  // 200 steps of 50 ms in double on the baked SDF. There the trilinear phi's gradient is
  // 0.77-1.00 long; the slide rule's put-back moved a dipped core by (tol/2 - g) as if it were 1,
  // failed for nearly every dip deeper than ~34 tol (17 nm in double), and the bisection left the
  // core at clearance ~0: each re-contact advanced a nanometre, the cores stalled and 16.9 % of
  // the particle-steps were truncated (perf/RESULTS.md 19). With the put-back divided by the
  // slope its first move measured: 9 of 40 000. Bound: 1e-3, 170 times below the stall.
  std::vector<std::string> set = {"run.dt=0.05", "run.sample_interval=0.05", "statistics.series_interval=0.05",
                                  "run.warmup=0", "geometry.sdf=\"baked\"", "output.checkpoint=\"none\"",
                                  "injection.region=\"cylinder\"", "injection.r_min=0.072", "injection.r_max=0.0745",
                                  "injection.z_min=0", "injection.z_max=0.0025", "injection.velocity=[0.0, 0.0, 0.0]"};
  for (int k = 0; k < num_walls; ++k) set.push_back(std::string("walls.") + wall_name(k) + ".model=\"grant-tabakoff\"");
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml", set);
  s.precision = Precision::float64;
  s.count = 200;
  s.steps = 200;
  s.output_dir = "test-baked-corner";
  validate_scene(s);
  RunOptions o;
  o.quiet = true;
  const RunResult res = run_scene(s, o);
  INFO("truncated " << res.truncated_steps << " of " << res.particles * res.steps << ", resting contacts "
                    << res.resting_contacts << ", impacts " << res.impacts);
  REQUIRE(res.errors == 0);
  CHECK(res.wall_violations == 0);
  CHECK(double(res.truncated_steps) < 1e-3 * double(res.particles * res.steps));
}
