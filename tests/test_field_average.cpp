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
