// test_field_average.cpp: the frozen field's averaging uncertainty: batch-means intervals of a
// zone's gas samples that cover the true mean as often as they claim, a tolerance that only an
// uncorrelated interval meets, and zone means of a lattice field over each zone's gas cells
// (against fields whose zone means are known in closed form, and the zones' geometric volumes).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "field_average.hpp"
#include "lattice_geometry.hpp"
#include "lattice_zone_means.hpp"
#include "scene.hpp"

using namespace spoutflow;

namespace {

// n samples per zone: mean mu[z] plus AR(1) noise of stationary std sigma, x_k = phi x_{k-1} + e_k.
ZoneGasSeries ar1_series(std::mt19937_64& rng, std::size_t n, double phi, double sigma,
                         const std::array<double, gas_average_zones>& mu) {
  std::normal_distribution<double> normal(0.0, sigma * std::sqrt(1.0 - phi * phi));
  std::array<double, gas_average_zones> x{};
  std::normal_distribution<double> start(0.0, sigma);
  for (double& v : x) v = start(rng);
  ZoneGasSeries s;
  for (std::size_t k = 0; k < n; ++k) {
    std::array<double, gas_average_zones> sample{};
    for (int z = 0; z < gas_average_zones; ++z) {
      x[z] = phi * x[z] + normal(rng);
      sample[z] = mu[z] + x[z];
    }
    s.add(sample);
  }
  return s;
}

const std::array<double, gas_average_zones> zone_mu = {12.8, 0.04, -0.3, 3.1};

}  // namespace

TEST_CASE("The averaging window's 95 % intervals cover the true zone means 95 % of the time", "[field_average]") {
  std::mt19937_64 rng(20261223);
  const std::size_t n = 300;
  const double sigma = 0.1;
  int covered = 0, tried = 0;
  double hw_sum = 0.0;
  for (int rep = 0; rep < 400; ++rep) {
    const GasAverage a = ar1_series(rng, n, 0.0, sigma, zone_mu).summary(1.0, 1e-4, 0.0);
    for (int z = 0; z < gas_average_zones; ++z) {
      REQUIRE(a.valid[z] == 1);
      covered += std::abs(a.zone_uz[z] - zone_mu[z]) <= a.half_width[z] ? 1 : 0;
      hw_sum += a.half_width[z];
      ++tried;
    }
  }
  // 1600 intervals: the binomial standard deviation of the coverage is 0.55 %.
  const double coverage = double(covered) / double(tried);
  CHECK(coverage > 0.93);
  CHECK(coverage < 0.97);
  // Independent samples: the half-width is t_{0.975} sigma / sqrt(n) (30 batches: t = 2.045), on average
  // (s_b's mean is 0.99 sigma_b for 29 degrees of freedom).
  const double expected = 2.045 * sigma / std::sqrt(double(n));
  CHECK(hw_sum / double(tried) == Approx(expected).epsilon(0.05));
}

TEST_CASE("A tolerance is met only by valid, uncorrelated intervals no wider than it", "[field_average]") {
  std::mt19937_64 rng(7);
  const GasAverage iid = ar1_series(rng, 600, 0.0, 0.1, zone_mu).summary(0.5, 1e-4, 0.0);
  const double widest = iid.half_width[iid.widest()];
  for (int z = 0; z < gas_average_zones; ++z) CHECK(iid.half_width[z] <= widest);
  CHECK_FALSE(iid.met);   // tolerance 0: no tolerance asked, none met
  std::mt19937_64 again(7);
  const ZoneGasSeries same = ar1_series(again, 600, 0.0, 0.1, zone_mu);
  CHECK(same.summary(0.5, 1e-4, 1.01 * widest).met);
  CHECK_FALSE(same.summary(0.5, 1e-4, 0.99 * widest).met);
  CHECK(same.summary(0.5, 1e-4, 1.0).time == 0.5);
  CHECK(same.summary(0.5, 1e-4, 1.0).samples == 600);
  CHECK(same.summary(0.5, 1e-4, 1.0).sample_interval == 1e-4);

  SECTION("a field still swinging over the window (half of one slow oscillation): flagged, never met") {
    ZoneGasSeries slow;
    for (int k = 0; k < 300; ++k) {
      std::array<double, gas_average_zones> sample = zone_mu;
      for (double& v : sample) v += 0.1 * std::sin(3.14159265358979323846 * k / 300.0);
      slow.add(sample);
    }
    const GasAverage a = slow.summary(0.5, 1e-4, 10.0);   // a tolerance far wider than any interval here
    for (int z = 0; z < gas_average_zones; ++z) {
      CHECK(a.valid[z] == 1);
      CHECK(a.correlated[z] == 1);
      CHECK(a.batches[z] == 15);   // halved once, from 30, and still correlated
      CHECK(a.half_width[z] < 10.0);
    }
    CHECK_FALSE(a.met);
  }
  SECTION("15 samples give intervals but no drift (MSER-5 needs 20): no tolerance is met") {
    const GasAverage a = ar1_series(rng, 15, 0.0, 0.1, zone_mu).summary(0.01, 1e-4, 10.0);
    for (int z = 0; z < gas_average_zones; ++z) CHECK(a.valid[z] == 1);
    CHECK_FALSE(a.met);
  }
  SECTION("fewer than 10 samples give no interval") {
    const GasAverage a = ar1_series(rng, 9, 0.0, 0.1, zone_mu).summary(0.01, 1e-4, 10.0);
    for (int z = 0; z < gas_average_zones; ++z) {
      CHECK(a.valid[z] == 0);
      CHECK(a.half_width[z] == 0.0);
    }
    CHECK_FALSE(a.met);
  }
}

TEST_CASE("Zone means of a lattice field are means over each zone's gas cells", "[field_average][lattice]") {
  using Mem = Kokkos::DefaultExecutionSpace::memory_space;
  const Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster.toml");
  const SpoutBedParams& g = s.geometry;
  const SpoutBed<double> bed(g);
  const double dx = g.vessel_diameter / 50.0;   // 3 mm: the gap is 5 cells, the tube 66.7
  const LatticeBox box = LatticeBox::around(g, dx);
  const LatticeDims dims{box.n[0], box.n[1], box.n[2]};
  Kokkos::View<std::uint8_t*, Mem> flags("flags", std::size_t(dims.ncell()));
  Kokkos::deep_copy(flags, std::uint8_t(lattice_boundary));
  const LatticeZoneMeans<Mem> m = make_lattice_zone_means<Mem>(bed, dims, box.origin, dx, flags);

  // Each zone's cells fill its gas volume (the tube wall is in no zone).
  const double pi = 3.14159265358979323846, cell = dx * dx * dx;
  const double ri = 0.5 * g.tube_inner_diameter, ro = ri + g.tube_wall_thickness, R = 0.5 * g.vessel_diameter;
  const double z1 = g.tube_gap + g.tube_length;
  CHECK(double(m.cells[zone_tube]) * cell == Approx(pi * ri * ri * g.tube_length).epsilon(0.03));
  CHECK(double(m.cells[zone_annulus]) * cell == Approx(pi * (R * R - ro * ro) * g.tube_length).epsilon(0.03));
  CHECK(double(m.cells[zone_gap]) * cell == Approx(pi * R * R * g.tube_gap).epsilon(0.03));
  CHECK(double(m.cells[zone_fountain]) * cell == Approx(pi * R * R * (g.vessel_height - z1)).epsilon(0.03));

  // u_z = a(zone) + b x: the odd part cancels over each zone's mirror-symmetric cells, exactly.
  Kokkos::View<double**, Kokkos::LayoutLeft, Mem> u("u", std::size_t(dims.ncell()), 3);
  const auto zone = m.zone;
  const double ox = box.origin[0];
  const int nx = dims.nx;
  Kokkos::parallel_for(
      "fill", Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace>(0, int(dims.ncell())), KOKKOS_LAMBDA(const int c) {
        const double x = ox + (c % nx + 0.5) * dx;
        u(c, 0) = 0.3;
        u(c, 1) = -0.2;
        u(c, 2) = (zone(c) < 0 ? 5.0 : 0.01 * (zone(c) + 1)) + 0.004 * x / dx;
      });
  const auto mean = m(Kokkos::DefaultExecutionSpace(), u, 1.0);
  for (int z = 0; z < num_zones; ++z) CHECK(mean[z] == Approx(0.01 * (z + 1)).margin(1e-9));

  SECTION("a solid cell inside a zone's gas reads as gas at rest") {
    Kokkos::deep_copy(flags, std::uint8_t(lattice_solid));
    const auto zero = m(Kokkos::DefaultExecutionSpace(), u, 1.0);
    for (int z = 0; z < num_zones; ++z) CHECK(zero[z] == 0.0);
  }
  SECTION("values beyond the bound are clamped, not wrapped") {
    Kokkos::deep_copy(u, 50.0);
    const auto clamped = m(Kokkos::DefaultExecutionSpace(), u, 1.0);
    for (int z = 0; z < num_zones; ++z) CHECK(clamped[z] == Approx(1.0));
  }
}

TEST_CASE("A window that starts in the start-up transient reports its drift", "[field_average]") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.002);
  // zone z relaxes from mu + 0.3 (z + 1) toward mu with a time constant of 200 samples, over 2000 samples
  ZoneGasSeries s;
  std::array<double, gas_average_zones> bias{};
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    std::array<double, gas_average_zones> sample{};
    for (int z = 0; z < gas_average_zones; ++z) {
      const double transient = 0.3 * (z + 1) * std::exp(-k / 200.0);
      sample[z] = zone_mu[z] + transient + noise(rng);
      bias[z] += transient / n;
    }
    s.add(sample);
  }
  const GasAverage a = s.summary(0.2, 1e-4, 0.01);
  for (int z = 0; z < gas_average_zones; ++z) {
    INFO("zone " << z << " bias of the whole window's mean " << bias[z]);
    // the cut removes the transient all but its noise-level tail: the drift is the bias
    CHECK(a.drift[z] == Approx(bias[z]).epsilon(0.1));
    CHECK(a.zone_uz[z] - zone_mu[z] == Approx(bias[z]).epsilon(0.05));
  }
  CHECK(a.drifting() == 3);
  CHECK_FALSE(a.met);   // drift 0.03-0.12 m/s > 0.01

  SECTION("a steady window's drift is within its noise") {
    std::mt19937_64 r2(12);
    const GasAverage steady = ar1_series(r2, 2000, 0.9, 0.01, zone_mu).summary(0.2, 1e-4, 0.0);
    for (int z = 0; z < gas_average_zones; ++z) CHECK(steady.drift[z] <= steady.half_width[z]);
  }
}

TEST_CASE("The averaging window grows, restarts while drifting, and stops at its cap", "[field_average]") {
  WindowRule rule;
  rule.first = 1000;
  rule.more = 250;
  rule.last = 4000;
  rule.tolerance = 0.02;
  GasAverage a;
  a.met = false;
  CHECK(rule.chunk(0, 0) == 1000);
  CHECK(rule.chunk(1000, 1000) == 250);
  CHECK(rule.chunk(1000, 3900) == 100);   // never past the cap
  CHECK(rule.next(a, false, 1000) == WindowRule::grow);
  a.drift = {0.0, 0.03, 0.0, 0.0};
  CHECK(rule.next(a, false, 1000) == WindowRule::restart);
  CHECK(rule.next(a, false, 3000) == WindowRule::restart);   // a whole first window still fits
  CHECK(rule.next(a, false, 3001) == WindowRule::grow);      // it would not: keep what there is
  CHECK(rule.next(a, false, 4000) == WindowRule::done);      // the cap
  a.met = true;
  a.drift = {};
  CHECK(rule.next(a, false, 1000) == WindowRule::grow);      // met once: one more check
  CHECK(rule.next(a, true, 1250) == WindowRule::done);       // met twice in a row
  CHECK(rule.next(a, false, 4000) == WindowRule::done);      // met at the cap
  rule.tolerance = 0.0;
  a.met = false;
  CHECK(rule.next(a, false, 1000) == WindowRule::done);      // no tolerance: one window of `first`
}

namespace {

// A scripted gas for run_window: sample k of the whole averaging (given-up windows included) is
// value(k) in the tube and value(k) + z in zone z; it counts the loop's calls.
struct ScriptedGas {
  double (*value)(long long);
  long long taken = 0;
  int restarts = 0, checks = 0;
  GasAverage run(const WindowRule& rule, long long& used) {
    return run_window(
        rule, 5, 1e-3,
        [this](long long n, ZoneGasSeries& s) {
          for (long long k = 0; k < n; k += 5, ++taken) {
            const double v = value(taken);
            s.add({v, v + 1.0, v + 2.0, v + 3.0});
          }
        },
        [this] { ++restarts; }, [this](const GasAverage&, double, bool) { ++checks; }, used);
  }
};

WindowRule rule_of(long long first, long long more, long long last, double tolerance) {
  WindowRule r;
  r.first = first;
  r.more = more;
  r.last = last;
  r.tolerance = tolerance;
  return r;
}

}  // namespace

TEST_CASE("run_window: met only at two checks in a row, and a restart starts the window anew", "[field_average]") {
  long long used = 0;
  SECTION("a steady gas stops at the second passing check") {
    ScriptedGas g{[](long long) { return 14.0; }};
    const GasAverage a = g.run(rule_of(100, 25, 1000, 0.01), used);
    CHECK(g.checks == 2);
    CHECK(used == 125);
    CHECK(a.met);
    CHECK(a.samples == 25);
    CHECK(a.time == Approx(0.125));
    CHECK(a.restarts == 0);
    CHECK(a.restarted_time == 0.0);
    REQUIRE(a.series.size() == 25u * gas_average_zones);
    CHECK(a.series[4 * 7 + 2] == 16.0);   // sample-major: sample 7, zone 2
  }
  SECTION("checks that could not pass (no drift known below 20 samples) do not count toward the two") {
    ScriptedGas g{[](long long) { return 14.0; }};
    const GasAverage a = g.run(rule_of(50, 25, 1000, 0.01), used);   // checks at 10, 15, 20, 25 samples
    CHECK(g.checks == 4);
    CHECK(used == 125);
    CHECK(a.met);
  }
  SECTION("a cap that leaves one check: the tolerance is not met, however well that check went") {
    ScriptedGas g{[](long long) { return 14.0; }};
    const GasAverage a = g.run(rule_of(100, 25, 100, 0.01), used);
    CHECK(g.checks == 1);
    CHECK(used == 100);
    CHECK_FALSE(a.met);
    CHECK(a.half_width[0] == 0.0);   // the one check itself passed
  }
  SECTION("a start-up transient is given up, and the kept window is only what follows") {
    // 20 samples of a decaying transient (drift ~0.25 m/s > 0.01), then steady
    ScriptedGas g{[](long long k) { return k < 20 ? 14.0 + 2.0 * std::exp(-0.5 * double(k)) : 14.0; }};
    const GasAverage a = g.run(rule_of(100, 25, 1000, 0.01), used);
    CHECK(g.restarts == 1);
    CHECK(a.restarts == 1);
    CHECK(used == 225);                         // the given-up window, then two checks
    CHECK(a.samples == 25);
    CHECK(a.time == Approx(0.125));             // the kept window alone
    CHECK(a.restarted_time == Approx(0.100));   // the given-up one
    CHECK(a.met);
    CHECK(a.zone_uz[0] == 14.0);                // none of the transient left in the mean
  }
  SECTION("no tolerance: one window of the first length, never met") {
    ScriptedGas g{[](long long) { return 14.0; }};
    const GasAverage a = g.run(rule_of(100, 25, 100, 0.0), used);
    CHECK(g.checks == 1);
    CHECK(used == 100);
    CHECK_FALSE(a.met);
  }
}

TEST_CASE("WindowRule::of: windows of whole samples, the cap rounded down but never below the first", "[field_average]") {
  const double dt = 1e-3;
  const WindowRule r = WindowRule::of(0.0523, 0.2, 0.02, dt, 5);   // 52.3 steps -> 55; cap 200
  CHECK(r.first == 55);
  CHECK(r.more == 10);   // 55 / 4 = 13.75 -> whole samples: 10
  CHECK(r.last == 200);
  CHECK(WindowRule::of(0.0523, 0.0564, 0.02, dt, 5).last == 55);   // 56 -> 55, not below first
  CHECK(WindowRule::of(0.0523, 0.2, 0.0, dt, 5).last == 55);       // no tolerance: one window
  CHECK(WindowRule::of(0.001, 0.2, 0.02, dt, 5).more == 5);        // at least one sample more
}
