// test_statistics.cpp: the run statistics (kernels/run_statistics.hpp) against known answers:
// a prescribed circulating trajectory gives its cycle time, residence time and circulation
// counts; a linear velocity field gives the analytic bin means; hand-placed particles give the
// concentration map; and the accumulators are identical on Serial and on OpenMP.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "push_harness.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "run_statistics.hpp"
#include "statistics_results.hpp"
#include "summary.hpp"

using namespace spoutflow;
using namespace spoutflow::test;

namespace {

using Mem = Kokkos::DefaultExecutionSpace::memory_space;

StatisticsLayout layout_for(const SpoutBedParams& g, double dt) {
  StatisticsLayout l;
  l.dt = dt;
  l.z0 = g.tube_gap;
  l.z1 = g.tube_gap + g.tube_length;
  l.r_in = 0.5 * g.tube_inner_diameter;
  l.r_vessel = 0.5 * g.vessel_diameter;
  l.height = g.vessel_height;
  return l;
}

// Puts particle positions (and v_z) into the store from the host, all active.
template <class Mem2>
void place(const ParticleStore<double, Mem2>& p, const std::vector<Vec3<double>>& x, const std::vector<double>& vz = {}) {
  auto hx = Kokkos::create_mirror_view(p.x), hy = Kokkos::create_mirror_view(p.y), hz = Kokkos::create_mirror_view(p.z);
  auto hv = Kokkos::create_mirror_view(p.vz);
  auto st = Kokkos::create_mirror_view(p.status);
  for (std::size_t i = 0; i < x.size(); ++i) {
    hx(i) = x[i].x; hy(i) = x[i].y; hz(i) = x[i].z;
    hv(i) = vz.empty() ? 0.0 : vz[i];
    st(i) = status_active;
  }
  Kokkos::deep_copy(p.x, hx); Kokkos::deep_copy(p.y, hy); Kokkos::deep_copy(p.z, hz);
  Kokkos::deep_copy(p.vz, hv); Kokkos::deep_copy(p.status, st);
}

// Where each synthetic particle is at step n (default bed: gap z < 0.015, tube 0.015..0.215
// inside r < 0.025, fountain above 0.215).
const Vec3<double> in_gap{0.0, 0.0, 0.008}, in_tube{0.0, 0.0, 0.1}, in_fountain{0.0, 0.0, 0.3},
    in_annulus{0.05, 0.0, 0.1};
// 0: period 100: gap [0,10), tube [10,40), fountain [40,50), annulus [50,100): out through the top.
// 1: period 50: gap [0,10), tube [10,30), gap [30,50): falls back down.
// 2: period 60: fountain [0,20), tube [20,40) (from above), gap [40,50), annulus [50,60): never enters from below.
Vec3<double> schedule(int particle, std::int64_t n) {
  if (particle == 0) {
    const auto k = n % 100;
    return k < 10 ? in_gap : k < 40 ? in_tube : k < 50 ? in_fountain : in_annulus;
  }
  if (particle == 1) {
    const auto k = n % 50;
    return k < 10 ? in_gap : k < 30 ? in_tube : in_gap;
  }
  const auto k = n % 60;
  return k < 20 ? in_fountain : k < 40 ? in_tube : k < 50 ? in_gap : in_annulus;
}

}  // namespace

TEST_CASE("a prescribed circulation gives its cycle time, residence time and circulation rate", "[statistics]") {
  const SpoutBedParams g;
  const SpoutBed<double> bed(g);
  const double dt = 1e-3;
  StatisticsLayout L = layout_for(g, dt);
  L.cycle_max = 1.0;
  L.cycle_bins = 35;       // 1/35 s bins: 0.1 s falls in bin 3, 0.05 s in bin 1 (both mid-bin)
  L.residence_max = 0.1;
  L.residence_bins = 28;   // 1/280 s bins: 0.03 s in bin 8, 0.02 s in bin 5
  const std::int64_t warm = GENERATE(0, 205);   // also: nothing counted during a warm-up
  const std::int64_t nsteps = 1000;
  ParticleStore<double> p(3);
  const RunStatistics<Mem> st(L, p.size(), tally::size);
  const Kokkos::DefaultExecutionSpace exec;
  place(p, {schedule(0, 0), schedule(1, 0), schedule(2, 0)});
  init_tracking(exec, p, bed, st);
  for (std::int64_t n = 1; n <= nsteps; ++n) {
    place(p, {schedule(0, n), schedule(1, n), schedule(2, n)});
    track_circulation(exec, p, bed, st, n, n > warm);
  }
  // Entries from below: particle 0 at n = 10, 110, ..., 910; particle 1 at n = 10, 60, ..., 960.
  // With warm = 205: both from n = 210 on (8 and 16 entries).
  const std::int64_t e0 = warm == 0 ? 10 : 8, e1 = warm == 0 ? 20 : 16;
  // Cycles end at every entry but a particle's first (the state runs through the warm-up).
  const std::int64_t c0 = warm == 0 ? 9 : 8, c1 = warm == 0 ? 19 : 16;
  // Passes end at n = 40 + 100 k (top) and n = 30 + 50 k (bottom).
  const std::int64_t p0 = warm == 0 ? 10 : 8, p1 = warm == 0 ? 20 : 16;
  const auto e = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.events);
  CHECK(e(ev::entries) == e0 + e1);
  CHECK(e(ev::cycles) == c0 + c1);
  CHECK(e(ev::cycle_steps) == 100 * c0 + 50 * c1);
  CHECK(e(ev::passes) == p0 + p1);
  CHECK(e(ev::pass_steps) == 30 * p0 + 20 * p1);
  CHECK(e(ev::exits_top) == p0);
  CHECK(e(ev::exits_bottom) == p1);
  // Upward crossings of the top plane: particle 0 every pass; particle 2 only moves down through the tube.
  CHECK(e(ev::transitions + zone_tube * num_zones + zone_fountain) == p0);
  const std::int64_t from_above = warm == 0 ? 17 : 13;   // particle 2 enters the tube from the fountain at 20 + 60 k
  CHECK(e(ev::transitions + zone_fountain * num_zones + zone_tube) == from_above);

  const auto ch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.cycle_hist);
  const auto rh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.residence_hist);
  for (int b = 0; b <= L.cycle_bins; ++b) CHECK(ch(b) == (b == 3 ? c0 : b == 1 ? c1 : 0));
  for (int b = 0; b <= L.residence_bins; ++b) CHECK(rh(b) == (b == 8 ? p0 : b == 5 ? p1 : 0));

  RunResult res;
  const double measured = double(nsteps - warm) * dt;
  collect_statistics(st, 1e-3, 2500.0, measured, nsteps, res);
  const CirculationResult& c = res.circulation;
  CHECK(c.cycle.mean == Approx((0.1 * c0 + 0.05 * c1) / double(c0 + c1)).epsilon(1e-12));
  CHECK(c.residence.mean == Approx((0.03 * p0 + 0.02 * p1) / double(p0 + p1)).epsilon(1e-12));
  // Medians, linear inside the median bin: more than half of the cycles (c1 of c0 + c1) are in
  // bin 1 of width 1/35 s, so the median is (1 + ((c0 + c1)/2) / c1) / 35 s; likewise p1 of the
  // passes in residence bin 5 of width 0.1/28 s.
  CHECK(c1 > c0);
  CHECK(p1 > p0);
  CHECK(c.cycle.median == Approx((1.0 + 0.5 * double(c0 + c1) / double(c1)) / 35.0).epsilon(1e-12));
  CHECK(c.residence.median == Approx((5.0 + 0.5 * double(p0 + p1) / double(p1)) * 0.1 / 28.0).epsilon(1e-12));
  CHECK_FALSE(c.cycle.median_open);
  CHECK_FALSE(c.residence.median_open);
  // Net up through the bottom plane: all entries, less particle 1 falling back (p1) and
  // particle 2 falling through the whole tube into the gap (at n = 40 + 60 k: 17 times; after
  // n = 205, 14 times, one more than it came in from above then, at 20 + 60 k).
  const std::int64_t through = warm == 0 ? 17 : 14;
  const double net_bottom = double(e0 + e1 - p1 - through);
  CHECK(c.bottom_down == p1 + through);
  CHECK(c.circulation_per_s == Approx(net_bottom / measured).epsilon(1e-12));
  const double mass = 2500.0 * M_PI * 1e-9 / 6.0;
  CHECK(c.circulation_kg_per_s == Approx(net_bottom / measured * mass).epsilon(1e-12));
  CHECK(c.top_up == p0);
  CHECK(c.top_down == from_above);
  CHECK(c.top_net_per_s == Approx(double(p0 - from_above) / measured).epsilon(1e-12));
  CHECK(c.entries_per_s == Approx(double(e0 + e1) / measured).epsilon(1e-12));
}

namespace {
// Step n's position of a particle that enters the tube from below at the steps in `entries`
// (sorted, some before step 0): the tube for 10 steps, the fountain for 10, then the annulus,
// and the gap for the 5 steps before the next entry (cycles are >= 30 steps).
Vec3<double> renewal_position(const std::vector<std::int64_t>& entries, std::size_t& k, std::int64_t n) {
  while (k + 1 < entries.size() && entries[k + 1] <= n) ++k;
  const std::int64_t age = n - entries[k];
  if (k + 1 < entries.size() && entries[k + 1] - n <= 5) return in_gap;
  return age < 10 ? in_tube : age < 20 ? in_fountain : in_annulus;
}
}  // namespace

TEST_CASE("cycles longer than the measured time: Little's law and the life table recover them, the completed ones do not",
          "[statistics]") {
  const SpoutBedParams g;
  const SpoutBed<double> bed(g);
  const double dt = 0.01;
  const StatisticsLayout L = layout_for(g, dt);   // cycle histogram: 200 bins of 0.05 s over [0, 10) s
  const std::int64_t nsteps = 600, warm = 200;    // 6 s, the last 4 s measured
  const int N = 10000;
  // Each particle a stationary renewal process of cycles of 30 + K steps, K geometric with
  // P(K >= k) = q^k, q = exp(-dt / tau): 0.3 s plus an exponential of tau = 5.7 s, started
  // 60 s (10 mean cycles) before step 0 at a random phase.
  const double tau = 5.7, q = std::exp(-dt / tau);
  const double mean = 0.3 + dt * q / (1.0 - q);     // 5.995 s, longer than the 4 s measured
  const double median = 0.3 + tau * std::log(2.0);  // 4.25 s (S(t) = exp(-(t - 0.3) / tau) beyond 0.3 s)
  std::mt19937_64 rng(20261215);
  std::uniform_int_distribution<int> phase(0, 600);
  std::vector<std::vector<std::int64_t>> entries(N);
  std::vector<std::int64_t> passes(N, 0);
  std::int64_t never = 0;
  for (int i = 0; i < N; ++i) {
    for (std::int64_t t = -6000 - phase(rng); t <= nsteps + 40;) {
      entries[i].push_back(t);
      const double x = std::exponential_distribution<double>(1.0 / tau)(rng);
      t += 30 + std::int64_t(std::floor(x / dt));
    }
    bool entered = false;
    for (auto e : entries[i]) {
      if (e > warm && e <= nsteps) ++passes[i];
      if (e >= 1 && e <= nsteps) entered = true;
    }
    never += entered ? 0 : 1;
  }
  ParticleStore<double> p(N);
  const RunStatistics<Mem> st(L, p.size(), tally::size);
  const Kokkos::DefaultExecutionSpace exec;
  std::vector<std::size_t> at(N, 0);
  std::vector<Vec3<double>> x(N);
  auto move_to = [&](std::int64_t n) {
    for (int i = 0; i < N; ++i) x[i] = renewal_position(entries[i], at[i], n);
    place(p, x);
  };
  move_to(0);
  init_tracking(exec, p, bed, st);
  for (std::int64_t n = 1; n <= nsteps; ++n) {
    move_to(n);
    track_circulation(exec, p, bed, st, n, n > warm);
    if (n == warm) record_open_cycles(exec, st, n);
  }
  RunResult res;
  collect_statistics(st, 1e-3, 2500.0, double(nsteps - warm) * dt, nsteps, res);
  const CirculationResult& c = res.circulation;
  const CycleSurvival& s = c.survival;
  INFO("little " << s.little_mean << " median " << s.median << " restricted " << s.restricted_mean << " completed "
                 << c.cycle.mean << " true mean " << mean << " median " << median);
  // Every cycle at risk leaves it once: it began in the measured time (an entry) or was open when
  // it began; it completed in it or is open at the end.
  CHECK(c.entries + s.truncated == c.cycle.count + s.open_cycles);
  CHECK(c.tracked_particles == N);
  CHECK(c.never_entered == never);
  std::vector<std::int64_t> expect_passes;
  for (auto n : passes) {
    if (expect_passes.size() <= std::size_t(n)) expect_passes.resize(std::size_t(n) + 1, 0);
    ++expect_passes[std::size_t(n)];
  }
  CHECK(c.passes_per_particle == expect_passes);
  // Sampling errors: the entry count of N stationary renewal processes over T has variance
  // ~ N T sigma^2 / mu^3 (Cox 1962): ~1.2 % on the rate here, and Little's mean within 5 %. The
  // life table's S near the median rests on ~1500 cycles at risk: sd(S) ~ 0.01, sd(median)
  // ~ 0.01 / f(median) ~ 0.1 s; within 0.3 s.
  CHECK(s.little_mean == Approx(mean).epsilon(0.05));
  CHECK(s.little_mean_entered <= s.little_mean);
  CHECK(!s.median_open);
  CHECK(s.median == Approx(median).margin(0.3));
  CHECK(s.horizon == Approx(6.0).margin(1e-9));   // the oldest cycle at risk began at step 1
  const double restricted = 0.3 + tau * (1.0 - std::exp(-(s.horizon - 0.3) / tau));
  CHECK(s.restricted_mean == Approx(restricted).epsilon(0.04));
  for (double t : {1.0, 2.0, 3.0, 5.0}) {
    const std::size_t k = std::size_t(std::llround(t / 0.05));
    REQUIRE(k < s.survival.size());
    CHECK(s.survival[k] == Approx(std::exp(-(t - 0.3) / tau)).margin(0.03));
  }
  // The old estimate, the completed cycles' mean, misses the long cycles: far too short.
  CHECK(c.cycle.mean < 0.6 * mean);
  CHECK(c.cycle.count > 0);
}

TEST_CASE("the life table on hand-countable bins: events, censoring, late entry, a median not reached", "[statistics]") {
  const double h = 0.5;
  CycleSurvival s;
  // No censoring: the empirical survival at the bin edges, the mean of bin-uniform lengths.
  cycle_survival({2, 1, 1, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, 4, h, s);
  CHECK(s.survival == std::vector<double>{1.0, 0.5, 0.25, 0.0});
  CHECK(s.median == Approx(h));
  CHECK(!s.median_open);
  CHECK(s.restricted_mean == Approx((2 * 0.5 + 1.5 + 2.5) * h / 4));
  CHECK(s.horizon == Approx(3 * h));
  // One censored in bin 1: q = 1/4, 0 / (3 - 1/2), 1 / 2.
  cycle_survival({1, 0, 1, 0}, {0, 1, 0, 0}, {0, 0, 0, 0}, 4, h, s);
  CHECK(s.survival[1] == Approx(0.75));
  CHECK(s.survival[2] == Approx(0.75));
  CHECK(s.survival[3] == Approx(0.375));
  CHECK(s.median == Approx((2.0 + 0.25 / 0.375) * h));
  // Censored and ending in the same bin: of 3 at risk in bin 1, 2 censored count half, so
  // q = 1 / (3 - 1) = 1/2 (1/3 if censoring were ignored): S = 3/4, then 3/8; none left after.
  cycle_survival({1, 1, 0, 0}, {0, 2, 0, 0}, {0, 0, 0, 0}, 4, h, s);
  CHECK(s.survival == std::vector<double>{1.0, 0.75, 0.375});
  CHECK(s.median == Approx((1.0 + 0.25 / 0.375) * h));
  CHECK(s.horizon == Approx(2 * h));
  // Entering late and ending in the same bin: 2 from age 0 and 2 late entries (half counted),
  // 2 end in bin 0: q = 2 / (2 + 1) = 2/3 (1 if late entries were ignored).
  cycle_survival({2, 0, 0, 0}, {0, 0, 0, 0}, {2, 0, 0, 0}, 2, h, s);
  CHECK(s.survival[1] == Approx(1.0 / 3.0));
  // Two enter late, in bin 0 (half counted there), one ends in bin 1: q = 1 / 2.
  cycle_survival({0, 1, 0, 0, 0}, {0, 0, 0, 1, 0}, {2, 0, 0, 0, 0}, 0, h, s);
  CHECK(s.survival[1] == Approx(1.0));
  CHECK(s.survival[2] == Approx(0.5));
  CHECK(s.median == Approx(2 * h));
  // The risk set empties before S reaches 1/2: the median is open, bounded by the horizon.
  cycle_survival({1, 0, 0, 0}, {0, 3, 0, 0}, {0, 0, 0, 0}, 4, h, s);
  CHECK(s.median_open);
  CHECK(s.horizon == Approx(2 * h));
  CHECK(s.median == Approx(2 * h));
  // A median in a histogram's open last bin is flagged and reported as that bin's edge.
  const std::vector<std::int64_t> hist{1, 0, 4};
  CHECK(histogram_median_bin(hist.data(), 3) == 2);
  RunResult r;
  r.circulation.tracked = true;
  r.circulation.cycle = stats_results_detail::time_distribution(5, 50, hist, 1.0, 0.1);
  CHECK(r.circulation.cycle.median_open);
  CHECK(r.circulation.cycle.median == 2.0);
  std::ostringstream out;
  print_summary(r, out);
  CHECK_THAT(out.str(), Catch::Matchers::Contains("median > 2 s"));
}

TEST_CASE("impacts count after the warm-up only: cores dropped onto an inelastic distributor", "[statistics]") {
  // 200 cores dropped 2-4 mm (centres 2.5-4.5 mm up) onto walls with e_n = 0 in still air: one
  // impact each, within 0.03 s, and then they rest (resting contacts are not impacts).
  const char* text =
      "[run]\ndt = 1e-3\nduration = 0.6\nsample_interval = 0.01\n[gas]\nmodel = \"quiescent\"\n"
      "[particles]\ncount = 200\ndrag = \"none\"\n[injection]\nregion = \"annulus\"\nz_min = 0.0025\nz_max = 0.0045\n"
      "[walls.default]\nmodel = \"fixed\"\ne_n = 0.0\ne_t = 0.9\n[statistics]\nprofiles = \"off\"\n";
  Scene s = parse_scene(text, "drop.toml");
  RunOptions o;
  o.quiet = true;
  for (const double warmup : {0.5, 0.0}) {
    s.warmup = warmup;
    const RunResult r = run_scene(s, o);
    INFO("warmup " << warmup);
    CHECK(r.impacts == 200);   // the push resolved one impact per core either way
    const WallResult& d = r.walls_by_id[wall_distributor];
    std::int64_t in_zones = 0;
    for (const auto& z : r.zones) in_zones += z.impacts;
    if (warmup > 0) {   // all of them in the warm-up: the tables report none
      CHECK(d.impacts == 0);
      CHECK(d.impact_rate == 0.0);
      CHECK(in_zones == 0);
      CHECK(r.impacts_warmup == 200);
    } else {            // without a warm-up the same impacts are the measured ones: the check above can fail
      CHECK(d.impacts == 200);
      CHECK(d.impact_rate == Approx(1.0 / 0.6).epsilon(1e-12));
      CHECK(in_zones == 200);
      CHECK(r.impacts_warmup == 0);
    }
    CHECK(r.measured_time == Approx(0.6 - warmup).epsilon(1e-12));
  }
}

TEST_CASE("a linear velocity field gives the analytic bin means of the v_z profiles", "[statistics]") {
  const SpoutBedParams g;   // tube from z = 0.015 to 0.215, r_in = 0.025, vessel radius 0.075
  const SpoutBed<double> bed(g);
  StatisticsLayout L = layout_for(g, 1e-3);
  L.height_bins = 10;    // 0.02 m bins
  L.radius_bands = 2;    // 0.1 m bands
  L.radius_bins = 15;    // 0.005 m bins
  const double a = 2.0, b = 5.0;       // tube: v_z = a + b z
  const double c = -0.5, k = -1.5;     // annulus: v_z = c + k z
  std::vector<Vec3<double>> x;
  std::vector<double> vz;
  const double dz = 0.02, offsets[4] = {-0.3, -0.1, 0.1, 0.3};   // symmetric about each bin centre
  for (int j = 0; j < L.height_bins; ++j)
    for (double o : offsets) {
      const double z = L.z0 + (j + 0.5 + o) * dz;
      x.push_back({0.0115, 0.0, z}); vz.push_back(a + b * z);    // radial bin 2
      x.push_back({0.0, 0.0515, z}); vz.push_back(c + k * z);    // radial bin 10
    }
  ParticleStore<double> p(x.size());
  place(p, x, vz);
  const RunStatistics<Mem> st(L, p.size(), tally::size);
  const Kokkos::DefaultExecutionSpace exec;
  sample_profiles(exec, p, bed, st);
  sample_profiles(exec, p, bed, st);   // two samples: the means stay, the counts double
  Kokkos::fence();
  RunResult res;
  collect_statistics(st, 1e-3, 2500.0, 1.0, 0, res);
  const ProfileResult& pr = res.profiles;
  for (int j = 0; j < L.height_bins; ++j) {
    const double zc = L.z0 + (j + 0.5) * dz;
    CHECK(pr.height_count[std::size_t(j)] == 8);
    CHECK(pr.height_count[std::size_t(L.height_bins + j)] == 8);
    CHECK(pr.height_mean_vz[std::size_t(j)] == Approx(a + b * zc).margin(1e-6));
    CHECK(pr.height_mean_vz[std::size_t(L.height_bins + j)] == Approx(c + k * zc).margin(1e-6));
  }
  for (int band = 0; band < 2; ++band) {
    const double zc = L.z0 + (band + 0.5) * 0.1;   // mean height of the band's particles
    for (int rb = 0; rb < L.radius_bins; ++rb) {
      const std::size_t i = std::size_t(band * L.radius_bins + rb);
      CHECK(pr.radius_count[i] == (rb == 2 || rb == 10 ? 40 : 0));
      if (rb == 2) CHECK(pr.radius_mean_vz[i] == Approx(a + b * zc).margin(1e-6));
      if (rb == 10) CHECK(pr.radius_mean_vz[i] == Approx(c + k * zc).margin(1e-6));
    }
  }
}

TEST_CASE("the concentration map counts hand-placed particles, per cell and per cubic metre", "[statistics]") {
  const SpoutBedParams g;   // vessel radius 0.075, height 0.6
  const SpoutBed<double> bed(g);
  StatisticsLayout L = layout_for(g, 1e-3);
  L.conc_r_bins = 3;   // 0.025 m
  L.conc_z_bins = 6;   // 0.1 m
  std::vector<Vec3<double>> x;
  for (int i = 0; i < 5; ++i) x.push_back({0.01, 0.001 * i, 0.05});           // cell (0, 0)
  for (int i = 0; i < 2; ++i) x.push_back({0.02 + 0.01 * i, 0.021, 0.35});    // r = 0.029 and 0.035: cell (1, 3)
  x.push_back({-0.05, -0.04, 0.55});                                          // r = 0.064: cell (2, 5)
  ParticleStore<double> p(x.size());
  place(p, x);
  const RunStatistics<Mem> st(L, p.size(), tally::size);
  const Kokkos::DefaultExecutionSpace exec;
  for (int s = 0; s < 4; ++s) sample_profiles(exec, p, bed, st);
  Kokkos::fence();
  RunResult res;
  res.samples = 4;
  collect_statistics(st, 1e-3, 2500.0, 1.0, 0, res);
  std::map<std::pair<int, int>, std::int64_t> expect{{{0, 0}, 5}, {{1, 3}, 2}, {{2, 5}, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) {
      const auto it = expect.find({i, j});
      CHECK(res.profiles.conc_count[std::size_t(i * 6 + j)] == 4 * (it == expect.end() ? 0 : it->second));
    }
  // The table: mean particles per sample over the annular cell volume pi (r1^2 - r0^2) dz.
  std::string csv;
  for (const auto& t : statistics_tables(res))
    if (t.first == "concentration.csv") csv = t.second;
  REQUIRE(!csv.empty());
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  CHECK(line == "r_lo_m,r_hi_m,z_lo_m,z_hi_m,cell_volume_m3,count,mean_particles,particles_per_m3");
  int rows = 0;
  while (std::getline(in, line)) {
    double v[8];
    char comma;
    std::istringstream f(line);
    f >> v[0];
    for (int q = 1; q < 8; ++q) f >> comma >> v[q];
    const int i = rows / 6, j = rows % 6;
    const auto it = expect.find({i, j});
    const double n = it == expect.end() ? 0.0 : double(it->second);
    const double r0 = 0.025 * i, r1 = 0.025 * (i + 1);
    const double vol = M_PI * (r1 * r1 - r0 * r0) * 0.1;
    CHECK(v[4] == Approx(vol).epsilon(1e-8));
    CHECK(v[6] == Approx(n).margin(1e-12));
    CHECK(v[7] == Approx(n / vol).epsilon(1e-8));
    ++rows;
  }
  CHECK(rows == 18);
}

#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
namespace {
// Pushes a cloud through the flagship gas for `steps` steps with every statistic on, on Exec.
// hook: the tracker inside the push (as runs do); else the push, then track_circulation().
template <class Exec>
std::vector<std::vector<std::int64_t>> stats_run(const std::vector<HostParticle<double>>& init, int steps, bool hook) {
  using HMem = Kokkos::HostSpace;
  const SpoutBedParams g;
  const SpoutBed<double> bed(g);
  const SpoutGas<double> gas(SpoutGasParams{0.025, 0.028, 0.075, 0.01, 0.015, 0.215, 10.0, 0.5, 30.0});
  const auto walls = uniform_walls<double>(0.8, 0.9);
  auto prm = params<double>(1e-3, {0, 0, -9.81});
  ParticleStore<double, HMem> p(init.size());
  load(p, init);
  StatisticsLayout L = layout_for(g, 1e-3);
  L.cycle_max = 1.0;
  const RunStatistics<HMem> st(L, p.size(), tally::size);
  const Exec exec;
  init_tracking(exec, p, bed, st);
  for (int n = 1; n <= steps; ++n) {
    prm.step = std::uint64_t(n);
    if (hook) {
      push_particles(exec, p, bed, gas, DragSchillerNaumann{}, IntegratorExponential{}, walls, prm, st.impacts,
                     circulation_tracker(st, bed, n, true));
    } else {
      push_particles(exec, p, bed, gas, DragSchillerNaumann{}, IntegratorExponential{}, walls, prm, st.impacts);
      track_circulation(exec, p, bed, st, n, true);
    }
    if (n % 5 == 0) {
      st.add_zone_sample(sample_zones(exec, p, bed, st.vz_hist));
      sample_profiles(exec, p, bed, st);
    }
  }
  Kokkos::fence();
  std::vector<std::vector<std::int64_t>> out;
  st.for_each_view([&out](const auto& v) { out.push_back(stats_results_detail::to_vector(v)); });
  return out;
}
}  // namespace

TEST_CASE("run statistics are identical on Serial and on OpenMP, tracked in the push or after it", "[statistics][determinism]") {
  REQUIRE(Kokkos::OpenMP().concurrency() >= 2);
  // A bed at rest near the distributor (gap and lower annulus), which the spout picks up.
  const SpoutBed<double> bed{SpoutBedParams{}};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<HostParticle<double>> init;
  while (init.size() < 2000) {
    const Vec3<double> x{0.075 * U(rng), 0.075 * U(rng), 0.03 + 0.03 * U(rng)};
    if (bed.phi(x) > 0.5e-3 * 1.01) init.push_back({x, {0.0, 0.0, 0.0}, 1e-3});
  }
  const auto a = stats_run<Kokkos::Serial>(init, 800, true);
  const auto b = stats_run<Kokkos::OpenMP>(init, 800, true);
  const auto c = stats_run<Kokkos::OpenMP>(init, 800, false);   // the tracker as its own kernel: the same
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() == c.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(a[k] == b[k]);
    CHECK(a[k] == c[k]);
  }
  // The comparison covered real events: entries, completed passes, profile samples.
  const auto& events = a[2];
  CHECK(events[ev::entries] > 100);
  CHECK(events[ev::passes] > 50);
  CHECK(events[ev::exits_top] > 50);   // (cycles take longer than this run: the prescribed-circulation test covers them)
  std::int64_t conc = 0;
  for (auto v : a[12]) conc += v;
  CHECK(conc > 0);
}
#endif

TEST_CASE("the [statistics] table: defaults, ranges and misspelt keys", "[statistics][scene]") {
  using Catch::Matchers::Contains;
  const Scene d = parse_scene("", "x.toml");
  CHECK(d.statistics.tracking);
  CHECK(d.statistics.profiles);
  CHECK(d.statistics.height_bins == 40);
  CHECK(d.statistics.cycle_time_max == 10.0);
  const Scene s = parse_scene("[statistics]\ntracking = \"off\"\nheight_bins = 7\ncycle_time_max = 3.5\n", "x.toml");
  CHECK(!s.statistics.tracking);
  CHECK(s.statistics.profiles);
  CHECK(s.statistics.height_bins == 7);
  CHECK(s.statistics.cycle_time_max == 3.5);
  auto message = [](const char* text) {
    try {
      (void)parse_scene(text, "bad.toml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK_THAT(message("[statistics]\nradius_bins = 0\n"),
             Contains("bad.toml:2:1: statistics.radius_bins = 0: must be >= 1 and <= 10000"));
  CHECK_THAT(message("[statistics]\nheight_bin = 3\n"), Contains("did you mean \"height_bins\""));
  CHECK_THAT(message("[statistics]\nprofiles = \"yes\"\n"), Contains("must be one of \"off\", \"on\""));
  CHECK_THAT(message("[run]\ndt = 1e-3\n[statistics]\nresidence_time_max = 1e-3\n"),
             Contains("residence_time_max must be > dt"));
  CHECK_THAT(message("[run]\ndt = 1e-9\nsteps = 3000000000\n"), Contains("32 bits"));
  CHECK(message("[run]\ndt = 1e-9\nsteps = 3000000000\n[statistics]\ntracking = \"off\"\n") == "accepted");
}

TEST_CASE("per-zone moments accumulate as 128-bit integers in two 64-bit words", "[statistics]") {
  const RunStatistics<Mem> st(StatisticsLayout{}, 0, tally::size);
  ZoneSample z{};
  for (int k = 0; k < zstat::size; ++k) z.v[k] = (k % 2 ? -1 : 1) * (std::int64_t(1) << 62) + k;
  __int128 expect[zstat::size] = {};
  for (int rep = 0; rep < 5; ++rep) {   // 5 * 2^62 overflows 64 bits, both signs
    st.add_zone_sample(z);
    for (int k = 0; k < zstat::size; ++k) expect[k] += z.v[k];
  }
  for (int k = 0; k < zstat::size; ++k) CHECK((st.get_moment(k) == expect[k]));
}

TEST_CASE("zone results from sampled particles: a skewed distribution's interpolated median, mean, std and fraction",
          "[statistics]") {
  // Two samples of 60 particles: 40 in the annulus, skewed (10 at -1.005, 5 at -0.205, 25 at
  // +0.505 m/s: the median sits in the long tail's bin), 20 in the tube at 3.0025 m/s. All mid-bin
  // in the 0.01 m/s histogram. By hand:
  //  annulus median: 40 values, half = 20; 15 lie below the bin [0.50, 0.51) that holds the 25,
  //    so linear inside it: 0.50 + (20 - 15) / 25 x 0.01 = 0.502 m/s (the bin centre would be 0.505);
  //  mean = (10 (-1.005) + 5 (-0.205) + 25 (0.505)) / 40 = 1.55 / 40 = 0.03875 m/s;
  //  sum v^2 per sample = 10 (1.010025) + 5 (0.042025) + 25 (0.255025) = 16.686 (in 1e-6 m^2/s^2:
  //    16686000), mean square 0.41715, std = sqrt(0.41715 - 0.03875^2) = sqrt(0.4156484375);
  //  tube: median in [3.00, 3.01) with half = 10 of 20: 3.005; std 0;
  //  fractions of the particle-samples: 2/3 annulus, 1/3 tube, 0 elsewhere.
  std::vector<Vec3<double>> x;
  std::vector<double> vz;
  auto add = [&](int n, const Vec3<double>& at, double v) { for (int i = 0; i < n; ++i) { x.push_back(at); vz.push_back(v); } };
  add(10, in_annulus, -1.005);
  add(5, in_annulus, -0.205);
  add(25, in_annulus, 0.505);
  add(20, in_tube, 3.0025);
  ParticleStore<double> p(x.size());
  place(p, x, vz);
  const SpoutBed<double> bed{SpoutBedParams{}};
  const RunStatistics<Mem> st(StatisticsLayout{}, 0, tally::size);
  for (int rep = 0; rep < 2; ++rep) st.add_zone_sample(sample_zones(Kokkos::DefaultExecutionSpace(), p, bed, st.vz_hist));
  CHECK((st.get_moment(zstat::vz2_sum + zone_annulus) == 2 * 16686000));
  CHECK((st.get_moment(zstat::vz_sum + zone_annulus) == 2 * 1550000));
  CHECK((st.get_moment(zstat::count + zone_annulus) == 80));
  RunResult res;
  collect_zone_results(st, res);
  const ZoneResult& a = res.zones[zone_annulus];
  const ZoneResult& t = res.zones[zone_tube];
  CHECK(a.samples == 80);
  CHECK(t.samples == 40);
  CHECK(a.median_vz == Approx(0.502).margin(1e-12));
  CHECK(a.median_vz_open == 0);
  CHECK(a.mean_vz == Approx(0.03875).margin(1e-12));
  CHECK(a.std_vz == Approx(std::sqrt(0.4156484375)).margin(1e-12));
  CHECK(t.median_vz == Approx(3.005).margin(1e-12));
  CHECK(t.mean_vz == Approx(3.0025).margin(1e-12));
  // 0: the fixed-point square (9.015006, rounded) minus the mean's square (9.01500625) is < 0
  // and clipped; the resolution of std from 1e-6 m^2/s^2 sums is ~sqrt(1e-6) = 1e-3 m/s
  CHECK(t.std_vz == Approx(0.0).margin(1e-3));
  CHECK(a.fraction == Approx(2.0 / 3.0).margin(1e-15));
  CHECK(t.fraction == Approx(1.0 / 3.0).margin(1e-15));
  CHECK(res.zones[zone_gap].fraction == 0.0);
  CHECK(res.zones[zone_fountain].samples == 0);
  CHECK(res.zones[zone_fountain].median_vz == 0.0);
  // the histogram handed on: the annulus row holds 20, 10 and 50 counts in the three bins
  REQUIRE(res.vz_hist.size() == std::size_t(num_zones * zstat::vz_bins));
  std::int64_t annulus_total = 0;
  for (int b = 0; b < zstat::vz_bins; ++b) annulus_total += res.vz_hist[std::size_t(zone_annulus * zstat::vz_bins + b)];
  CHECK(annulus_total == 80);
  // bin of v: 1 + floor((v + 10) / 0.01): 0.505 -> 1 + 1050 = 1051
  CHECK(res.vz_hist[std::size_t(zone_annulus * zstat::vz_bins + 1051)] == 50);
}

TEST_CASE("fixed-point sums round in double: values that float would move by more than one unit stay exact",
          "[statistics]") {
  // At 33 m/s float's spacing is 3.8e-6, four fixed-point units of 1e-6: rounding through float
  // gives 33333332, not 33333333. The expected integers are the decimal values over the unit.
  CHECK(to_fixed(33.333333, 1e-6) == 33333333);
  CHECK(to_fixed(-40.1234567, 1e-6) == -40123457);
  CHECK(to_fixed(1.25, 0.5) == 3);     // an exact half rounds away from zero, both signs
  CHECK(to_fixed(-1.25, 0.5) == -3);
  // Through the zone pass: v_z = 5.7654321 m/s, v_z^2 = 33.24020729971... m^2/s^2 -> 33240207
  // (float would give 33240208), for each of 3 tube particles.
  ParticleStore<double> p(3);
  place(p, std::vector<Vec3<double>>(3, in_tube), std::vector<double>(3, 5.7654321));
  const SpoutBed<double> bed{SpoutBedParams{}};
  const RunStatistics<Mem> st(StatisticsLayout{}, 0, tally::size);
  st.add_zone_sample(sample_zones(Kokkos::DefaultExecutionSpace(), p, bed, st.vz_hist));
  CHECK((st.get_moment(zstat::vz_sum + zone_tube) == 3 * 5765432));
  CHECK((st.get_moment(zstat::vz2_sum + zone_tube) == 3 * 33240207));
}

TEST_CASE("zone results carry the impacts that happened in each zone: means, histograms and the zones.csv columns",
          "[statistics][impact]") {
  // 10 impacts on the tube's inner wall in the tube at 1.3 m/s and 12.5 degrees (angle bin 2,
  // [10, 15); speed bin 5, [1.25, 1.5)), e_n 0.8, e_t 0.6; 4 on the distributor in the gap at
  // 0.2 m/s and 80 degrees (bins 16 and 0). Means by hand; the angle's fixed-point sum rounds
  // each 12.5 degrees = 0.21816616 rad to 0.218166, so its mean is 12.499991 degrees.
  const RunStatistics<Mem> st(StatisticsLayout{}, 0, tally::size);
  const auto rec = st.impacts;
  Kokkos::parallel_for(
      "test::record_zones", Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace>(0, 14), KOKKOS_LAMBDA(const int k) {
        if (k < 10)
          rec.record(int(wall_tube_inner), int(zone_tube), 1.3, 12.5 * M_PI / 180.0, 0.8, 0.6);
        else
          rec.record(int(wall_distributor), int(zone_gap), 0.2, 80.0 * M_PI / 180.0, 0.5, 0.5);
      });
  Kokkos::fence();
  RunResult res;
  collect_zone_results(st, res);
  const ZoneResult& t = res.zones[zone_tube];
  const ZoneResult& g = res.zones[zone_gap];
  CHECK(t.impacts == 10);
  CHECK(t.mean_impact_speed == Approx(1.3).margin(1e-12));
  CHECK(t.mean_angle_deg == Approx(0.218166 * 180.0 / M_PI).margin(1e-9));
  CHECK(t.mean_e_n == Approx(0.8).margin(1e-12));
  CHECK(t.mean_e_t == Approx(0.6).margin(1e-12));
  REQUIRE(t.angle_hist.size() == std::size_t(istat::angle_bins));
  REQUIRE(t.speed_hist.size() == std::size_t(istat::speed_bins));
  for (int b = 0; b < istat::angle_bins; ++b) CHECK(t.angle_hist[std::size_t(b)] == (b == 2 ? 10 : 0));
  for (int b = 0; b < istat::speed_bins; ++b) CHECK(t.speed_hist[std::size_t(b)] == (b == 5 ? 10 : 0));
  CHECK(g.impacts == 4);
  CHECK(g.mean_impact_speed == Approx(0.2).margin(1e-12));
  CHECK(g.angle_hist[16] == 4);
  CHECK(g.speed_hist[0] == 4);
  CHECK(res.zones[zone_annulus].impacts == 0);
  CHECK(res.zones[zone_annulus].mean_angle_deg == 0.0);
  // zones.csv: the tube row's columns by the header's names
  std::istringstream csv(zones_csv(res));
  std::string header, line;
  std::getline(csv, header);
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
    return out;
  };
  const std::vector<std::string> names = split(header);
  std::map<std::string, std::string> tube;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line);
    REQUIRE(cells.size() == names.size());
    if (cells[0] == "draft_tube")
      for (std::size_t c = 0; c < cells.size(); ++c) tube[names[c]] = cells[c];
  }
  REQUIRE(!tube.empty());
  CHECK(std::stod(tube["mean_impact_normal_speed_m_per_s"]) == Approx(1.3).margin(1e-12));
  CHECK(std::stod(tube["mean_impact_angle_deg"]) == Approx(12.499991).margin(1e-6));
  CHECK(tube["angle_10_15_deg"] == "10");
  CHECK(tube["angle_5_10_deg"] == "0");
  CHECK(tube["speed_1.25_1.5_m_per_s"] == "10");
  CHECK(tube["impacts"] == "10");
}
