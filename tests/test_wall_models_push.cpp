// test_wall_models_push.cpp: the impact models inside the push kernel: the statistics recorder
// on synthetic impacts, no leaks with every model at huge time steps, total kinetic energy with
// friction and spin, resting on the distributor, and determinism with rough walls.
#include <catch2/catch.hpp>

#include <cmath>

#include "push_harness.hpp"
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
    if (beta0 == 1.0) m.friction = 1e6;   // always sticking: the perfectly rough elastic wall (PHYSICS 2.4)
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
