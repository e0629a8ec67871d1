// test_steady_state.cpp: the steady-state analysis (src/statistics/steady_state.hpp, src/statistics/zone_series.hpp)
// on synthetic series with known answers: MSER-5 on an exponential transient into white noise
// and on stationary noise, Student-t quantiles against the printed table, the coverage of the
// batch-means interval on iid and AR(1) data; and, on runs of the analytic flagship, that it
// circulates and that its time series adds up to the measured window's totals; the paired
// difference of two runs' zone means (src/statistics/model_difference.hpp) and compare's verdicts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "model_difference.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "steady_state.hpp"
#include "summary.hpp"
#include "zone_series.hpp"

using namespace spoutflow;

namespace {

// Standard normal deviates from the standardised mt19937_64 (Box-Muller), the same everywhere.
struct Normal {
  std::mt19937_64 g;
  explicit Normal(std::uint64_t seed) : g(seed) {}
  double uniform() { return (double(g() >> 11) + 0.5) * 0x1p-53; }
  double operator()() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform()); }
};

std::vector<double> ar1(Normal& n, std::size_t size, double phi, double mean) {
  std::vector<double> x(size);
  double y = n() / std::sqrt(1.0 - phi * phi);   // started in the stationary distribution
  for (double& v : x) {
    y = phi * y + n();
    v = mean + y;
  }
  return x;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1))];
}

}  // namespace

TEST_CASE("MSER-5 cuts an exponential transient where its bias has fallen below the noise", "[steady]") {
  // x_t = A exp(-t / tau) + e_t, e_t ~ N(0, 1): the bias falls to the noise level at t = tau ln A
  // (161 observations for A = 5, tau = 100); the truncated mean must be unbiased within its error.
  const double A = 5.0, tau = 100.0;
  const std::size_t n = 2000;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    INFO("seed " << seed);
    Normal e(seed);
    std::vector<double> x(n);
    for (std::size_t t = 0; t < n; ++t) x[t] = A * std::exp(-double(t) / tau) + e();
    const MserResult m = mser(x, 5);
    CHECK(m.settled);
    CHECK(m.truncation % 5 == 0);
    CHECK(double(m.truncation) >= tau);        // at least the first e-folding goes
    CHECK(double(m.truncation) <= 5.0 * tau);  // and not far past the bias's fall below the noise
    double mean = 0.0;
    for (std::size_t t = m.truncation; t < n; ++t) mean += x[t];
    mean /= double(n - m.truncation);
    CHECK(std::fabs(mean) < 4.0 / std::sqrt(double(n - m.truncation)));
  }
}

TEST_CASE("MSER-5 keeps a stationary series (nearly) whole", "[steady]") {
  std::vector<double> cut;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Normal e(100 + seed);
    std::vector<double> x(2000);
    for (double& v : x) v = 3.0 + e();
    const MserResult m = mser(x, 5);
    CHECK(m.settled);
    cut.push_back(double(m.truncation));
  }
  CHECK(quantile(cut, 0.5) == 0.0);
  CHECK(quantile(cut, 0.9) <= 100.0);   // 5 % of the series
  // A constant series: every MSER(d) is 0, the first (d = 0) is kept.
  CHECK(mser(std::vector<double>(100, 2.5)).truncation == 0);
}

TEST_CASE("MSER-5 reports a series that drifts to the end as not settled", "[steady]") {
  Normal e(7);
  std::vector<double> x(2000);
  for (std::size_t t = 0; t < x.size(); ++t) x[t] = 10.0 * double(t) / double(x.size()) + e();
  const MserResult m = mser(x, 5);
  CHECK_FALSE(m.settled);
  CHECK(m.truncation == 5 * (400 / 2));
  const MserResult short_series = mser(std::vector<double>(19, 1.0));   // fewer than 4 batches of 5
  CHECK_FALSE(short_series.settled);
  CHECK(short_series.truncation == 0);
}

TEST_CASE("Student's t 97.5 % quantiles match the printed table", "[steady]") {
  // Abramowitz & Stegun 26.10 / any statistics table, two-sided 95 %.
  const std::vector<std::pair<int, double>> table = {{1, 12.706}, {2, 4.303},  {9, 2.262},  {14, 2.145}, {29, 2.045},
                                                     {30, 2.042}, {40, 2.021}, {60, 2.000}, {120, 1.980}, {100000, 1.960}};
  for (const auto& [df, t] : table) {
    INFO("df " << df);
    CHECK(student_t975(df) == Approx(t).margin(1.5e-3));
  }
}

TEST_CASE("the batch-means 95 % interval covers the mean of iid and of AR(1) data", "[steady]") {
  struct Case { double phi; std::size_t n; int reps; double lo, hi; };
  // AR(1) with phi = 0.9: integrated correlation time (1 + phi) / (1 - phi) = 19 observations,
  // batches of 200: the batch means are close to independent.
  const Case cases[] = {{0.0, 600, 2000, 0.93, 0.97}, {0.9, 6000, 1000, 0.92, 0.975}};
  for (const Case& c : cases) {
    INFO("phi " << c.phi);
    int covered = 0, flagged = 0;
    for (int rep = 0; rep < c.reps; ++rep) {
      Normal e(1000 + std::uint64_t(rep));
      const std::vector<double> x = ar1(e, c.n, c.phi, 3.0);
      const BatchMeans b = batch_means(x, std::vector<double>(c.n, 1.0), 0);
      REQUIRE(b.valid);
      covered += std::fabs(b.mean - 3.0) <= b.half_width;
      flagged += b.correlated;
    }
    const double coverage = double(covered) / c.reps;
    CHECK(coverage >= c.lo);
    CHECK(coverage <= c.hi);
    CHECK(double(flagged) / c.reps < 0.05);
  }
}

TEST_CASE("batch means of too short batches are flagged as correlated", "[steady]") {
  // phi = 0.99: correlation time 199 observations, batches of 20 (30 batches of 600) or 40 (15):
  // the interval would be far too narrow (it covers the mean in about 60 % of the runs). The
  // lag-1 test rejects 30 batches every time, and still flags most runs at 15.
  int flagged = 0;
  for (int rep = 0; rep < 50; ++rep) {
    Normal e(5000 + std::uint64_t(rep));
    const std::vector<double> x = ar1(e, 600, 0.99, 0.0);
    const BatchMeans b = batch_means(x, std::vector<double>(x.size(), 1.0), 0);
    flagged += b.correlated;
    CHECK(b.batches == 15);   // halved once, then no lower than 10
  }
  CHECK(flagged >= 25);
  // The ratio of sums: batches of (num, den) = (2, 1) and (6, 2) have the mean 8 / 3.
  std::vector<double> num, den;
  for (int k = 0; k < 20; ++k) {
    num.push_back(k % 2 ? 6.0 : 2.0);
    den.push_back(k % 2 ? 2.0 : 1.0);
  }
  CHECK(batch_means(num, den, 0, 10, 10).mean == Approx(8.0 / 3.0));
  CHECK_FALSE(batch_means(num, den, 11, 10, 10).valid);   // 9 rows for 10 batches
}

TEST_CASE("batch means sum in double: a mean near 1e6 to 1e-13, its interval by hand", "[steady]") {
  // 300 values, 30 batches of 10: batch j is all 10^6 (j even) or all 10^6 + 0.001 (j odd). A
  // float sum could not tell the two apart (its spacing at 10^6 is 0.0625).
  std::vector<double> x;
  for (int k = 0; k < 300; ++k) x.push_back(1e6 + 0.001 * ((k / 10) % 2));
  const BatchMeans b = batch_means(x, std::vector<double>(x.size(), 1.0), 0);
  REQUIRE(b.batches == 30);   // alternating batch means: lag-1 -1, not correlated
  CHECK(b.mean == Approx(1e6 + 0.0005).epsilon(1e-13));
  // s_b^2 = 30 (0.0005)^2 / 29; half-width t(29) s_b / sqrt(30) = 2.045 x 0.0005 / sqrt(29)
  CHECK(b.half_width == Approx(2.045 * 0.0005 / std::sqrt(29.0)).epsilon(1e-6));
}

TEST_CASE("the series analysis finds a step's end and warns about a window that starts before it", "[steady]") {
  // 400 rows of 10 steps (dt 1e-3: 0.01 s): the tube's mean v_z falls from 4 to 2 m/s at row 100
  // (t = 1 s); noise 0.05 m/s; a measured window from t = 0.5 s.
  const std::int64_t nsteps = 4000, warm = 500;
  const ZoneSeries zs(nsteps, 10);
  Normal e(3);
  for (std::size_t r = 0; r < zs.size(); ++r) {
    ZoneSample z{};
    z.v[zstat::count + zone_tube] = 1000;
    z.v[zstat::count + zone_annulus] = 3000;
    const double vt = (r < 100 ? 4.0 : 2.0) + 0.05 * e();
    const double va = -0.5 + 0.01 * e();
    z.v[zstat::vz_sum + zone_tube] = std::llround(1000 * vt / zstat::vz_unit);
    z.v[zstat::vz_sum + zone_annulus] = std::llround(3000 * va / zstat::vz_unit);
    zs.add_sample(std::int64_t(r) * 10 + 5, z);
  }
  const SteadyStateResult st = analyse_series(zs, nsteps, 1e-3, warm, 0.05, false);
  REQUIRE(st.analysed);
  CHECK(st.complete_rows == 400);
  CHECK(st.rows.size() == 400);
  CHECK(st.transient_end == Approx(1.0).margin(0.051));   // batches of 5 rows: 0.05 s
  CHECK(st.settled);
  CHECK(st.window_start == Approx(0.5));
  REQUIRE(st.series.size() == 3);   // untracked: no entry rates
  CHECK(st.series[0].name == "tube_vz");
  bool before = false;
  for (const std::string& w : st.warnings) before |= w.find("before the steady state") != std::string::npos;
  CHECK(before);
  // From t = 1.5 s the window is steady: no warning about its start, and an interval around 2 m/s.
  const SteadyStateResult late = analyse_series(zs, nsteps, 1e-3, 1500, 0.05, false);
  for (const std::string& w : late.warnings) CHECK(w.find("before the steady state") == std::string::npos);
  CHECK(late.series[0].mean == Approx(2.0).margin(3 * late.series[0].half_width));
  CHECK(late.series[0].half_width < 0.02);
  CHECK(late.series[1].mean == Approx(-0.5).margin(0.01));
}

namespace {
RunResult analytic_flagship(std::int64_t count, double duration, double warmup) {
  Scene s = load_scene(std::string(SPOUTFLOW_SOURCE_DIR) + "/scenes/wurster_analytic.toml");
  s.count = count;
  s.duration = duration;
  s.warmup = warmup;
  validate_scene(s);
  RunOptions o;
  o.quiet = true;
  return run_scene(s, o);
}
}  // namespace

TEST_CASE("the analytic flagship circulates: cores rise in the tube and fall in the annulus", "[steady][analytic]") {
  // Before the spout velocity was made consistent with continuity, 3000 cores over 2.5 s
  // entered the tube 0 times and all rested in the gap.
  const RunResult r = analytic_flagship(2000, 1.0, 0.5);
  CHECK(r.circulation.entries > 0);
  CHECK(r.circulation.circulation_per_s > 0.0);
  CHECK(r.zones[zone_tube].samples > 0);
  CHECK(r.zones[zone_tube].mean_vz > 0.0);
  CHECK(r.zones[zone_annulus].mean_vz < 0.0);
}

TEST_CASE("the time series adds up to the measured window's totals", "[steady]") {
  const RunResult r = analytic_flagship(1000, 0.6, 0.2);   // dt 5e-4, samples every 1e-3 s, rows of 0.01 s
  const SteadyStateResult& st = r.steady;
  REQUIRE(st.rows.size() == 60);
  CHECK(st.row_interval == Approx(0.01));
  std::int64_t samples = 0, entries = 0, down = 0, warm_samples = 0;
  std::array<std::int64_t, 4> count{};
  for (std::size_t k = 0; k < st.rows.size(); ++k) {
    const SeriesRow& row = st.rows[k];
    CHECK(row.samples == 10);   // every row, the warm-up's included
    if (row.t0 < 0.2 - 1e-9) {
      warm_samples += row.samples;
      continue;
    }
    samples += row.samples;
    entries += row.entries;
    down += row.down;
    for (int z = 0; z < 4; ++z) count[std::size_t(z)] += row.count[std::size_t(z)];
  }
  CHECK(warm_samples == 200);
  CHECK(samples == r.samples);
  for (int z = 0; z < 4; ++z) CHECK(count[std::size_t(z)] == r.zones[z].samples);
  CHECK(entries == r.circulation.entries);
  CHECK(down == r.circulation.bottom_down);
  CHECK(entries > 0);
  // tube v_z over the window from the rows = the zone's mean
  double vz = 0.0;
  for (const SeriesRow& row : st.rows)
    if (row.t0 >= 0.2 - 1e-9) vz += row.vz_sum[zone_tube];
  CHECK(vz / double(count[zone_tube]) == Approx(r.zones[zone_tube].mean_vz).epsilon(1e-9));
}

namespace {
// A run's steady-state rows from per-row tube means (1000 particle-samples a row), rows of 0.01 s
// from t = 0, the measured window from `warmup`.
SteadyStateResult rows_of(const std::vector<double>& tube_vz, double warmup) {
  SteadyStateResult s;
  s.row_interval = 0.01;
  s.window_start = warmup;
  s.complete_rows = tube_vz.size();
  for (std::size_t k = 0; k < tube_vz.size(); ++k) {
    SeriesRow r;
    r.t0 = 0.01 * double(k);
    r.t1 = 0.01 * double(k + 1);
    r.count[zone_tube] = 1000;
    r.vz_sum[zone_tube] = 1000.0 * tube_vz[k];
    r.count[zone_annulus] = 500;
    r.vz_sum[zone_annulus] = -100.0;   // -0.2 m/s in every row, in both runs
    s.rows.push_back(r);
  }
  return s;
}
}  // namespace

TEST_CASE("paired batch means of two runs' zone means: the interval by hand, and pairing removes shared noise",
          "[steady][compare]") {
  // 300 rows, measured from 0.5 s (row 50): 250 rows, 30 batches of 8, the first 10 dropped.
  // Run b: strong noise x_k (AR(1), sd 1.05); run a: the same noise, shifted by 0.01 m/s, plus
  // its own small noise e_k (sd 0.002): what the two runs of a comparison look like early on.
  Normal n(77), m(78);
  const std::vector<double> x = ar1(n, 300, 0.3, 2.5);
  std::vector<double> va(300);
  for (std::size_t k = 0; k < 300; ++k) va[k] = x[k] + 0.01 + 0.002 * m();
  const SteadyStateResult a = rows_of(va, 0.5), b = rows_of(x, 0.5);
  CHECK(first_measured_row(a) == 50);

  const ModelDifference d = zone_vz_difference(a, b, zone_tube);
  REQUIRE(d.d.valid);
  CHECK(d.unpaired.empty());
  // By hand: batch j is rows 60 + 8j .. 67 + 8j; every row has the same count, so a batch's
  // difference of ratios is the mean of its rows' differences.
  std::vector<double> z(30, 0.0);
  double all = 0.0;
  for (int j = 0; j < 30; ++j) {
    for (int i = 0; i < 8; ++i) z[std::size_t(j)] += (va[std::size_t(60 + 8 * j + i)] - x[std::size_t(60 + 8 * j + i)]) / 8.0;
    all += z[std::size_t(j)] / 30.0;
  }
  double ss = 0.0;
  for (double v : z) ss += (v - all) * (v - all);
  CHECK(d.d.batches == 30);
  CHECK(d.d.mean == Approx(all).epsilon(1e-12));
  CHECK(d.d.half_width == Approx(2.045 * std::sqrt(ss / 29.0 / 30.0)).epsilon(1e-3));   // t(29) = 2.045
  CHECK(d.significant());
  CHECK_FALSE(d.d.correlated);
  // The same difference judged as if the runs were independent: their own intervals are hundreds
  // of times wider than the paired one, and the shift would not be seen.
  const BatchMeans ia = zone_vz_interval(a, zone_tube), ib = zone_vz_interval(b, zone_tube);
  const double independent = std::sqrt(ia.half_width * ia.half_width + ib.half_width * ib.half_width);
  CHECK(independent > 20.0 * d.d.half_width);
  CHECK(independent > 0.01);
  // A zone whose rows are identical in both runs: difference 0, width 0, not significant.
  const ModelDifference same = zone_vz_difference(a, b, zone_annulus);
  CHECK(same.d.mean == 0.0);
  CHECK_FALSE(same.significant());
}

TEST_CASE("paired differences of runs that do not differ are significant in about 5 % of comparisons", "[steady][compare]") {
  // 600 pairs of independent AR(1) runs with the same mean (and 600 with a 0.05 m/s shift): the
  // verdict's false-positive rate, and the interval's coverage of the true shift, are 5 % and
  // 95 % within binomial noise (sd 0.9 % for 600 trials).
  int false_pos = 0, covered = 0;
  const int reps = 600;
  for (int rep = 0; rep < reps; ++rep) {
    Normal na(9000 + std::uint64_t(rep)), nb(20000 + std::uint64_t(rep));
    const std::vector<double> xa = ar1(na, 400, 0.5, 1.0), xb = ar1(nb, 400, 0.5, 1.0);
    false_pos += zone_vz_difference(rows_of(xa, 1.0), rows_of(xb, 1.0), zone_tube).significant();
    std::vector<double> shifted = xa;
    for (double& v : shifted) v += 0.05;
    const ModelDifference d = zone_vz_difference(rows_of(shifted, 1.0), rows_of(xb, 1.0), zone_tube);
    covered += std::fabs(d.d.mean - 0.05) <= d.d.half_width;
  }
  CHECK(double(false_pos) / reps >= 0.025);
  CHECK(double(false_pos) / reps <= 0.08);
  CHECK(double(covered) / reps >= 0.92);
  CHECK(double(covered) / reps <= 0.975);
}

TEST_CASE("runs with different rows are not paired, and compare prints and writes the verdicts", "[steady][compare]") {
  std::vector<double> flat(300, 2.0), up(300, 2.0);
  Normal n(5), own(6);
  for (std::size_t k = 0; k < 300; ++k) {
    const double e = 0.01 * n();
    flat[k] += e;
    up[k] += e + 0.1 + 0.001 * own();   // the same noise, 0.1 m/s faster: significant
  }
  const SteadyStateResult other_warmup = rows_of(flat, 0.7);
  const ModelDifference u = zone_vz_difference(rows_of(up, 0.5), other_warmup, zone_tube);
  CHECK_FALSE(u.d.valid);
  CHECK_FALSE(u.significant());
  CHECK(u.unpaired.find("different measured rows") != std::string::npos);

  std::vector<RunResult> res(2);
  res[0].steady = rows_of(flat, 0.5);
  res[1].steady = rows_of(up, 0.5);
  res[0].zones[zone_tube].mean_vz = 2.0;
  res[1].zones[zone_tube].mean_vz = 2.1;
  const std::string table = compare_table({"fixed", "walton"}, res);
  INFO(table);
  CHECK(table.find("fixed ") != std::string::npos);
  CHECK(table.find("      ref") != std::string::npos);
  const std::string walton_row = table.substr(table.find("walton"));
  CHECK(walton_row.find("+0.1000*") != std::string::npos);   // tube: 0.1 +- 0.0001, significant
  CHECK(walton_row.find("+0.0000 ") != std::string::npos);   // annulus: the same rows in both, no mark
  const std::string csv = compare_csv({"fixed", "walton"}, res);
  INFO(csv);
  const auto lines = [&] {
    std::vector<std::string> v;
    std::istringstream is(csv);
    for (std::string l; std::getline(is, l);) v.push_back(l);
    return v;
  }();
  REQUIRE(lines.size() == 3);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> v(1);
    for (char c : line) {
      if (c == ',') v.emplace_back();
      else v.back() += c;
    }
    return v;
  };
  const std::vector<std::string> head = cells(lines[0]);
  const auto field = [&](std::size_t row, const std::string& column) {
    const std::vector<std::string> c = cells(lines[row]);
    const auto at = std::find(head.begin(), head.end(), column);
    REQUIRE(at != head.end());
    REQUIRE(c.size() == head.size());
    return c[std::size_t(at - head.begin())];
  };
  CHECK(std::stod(field(2, "tube_diff_vs_first_m_per_s")) == Approx(0.1).margin(5e-4));
  CHECK(std::stod(field(2, "tube_diff_ci95_m_per_s")) < 5e-4);
  CHECK(field(2, "tube_diff_significant") == "1");
  CHECK(field(2, "annulus_diff_significant") == "0");
  CHECK(field(1, "tube_diff_significant").empty());   // the reference row has no difference
  CHECK(std::stod(field(1, "tube_mean_vz_ci95_m_per_s")) > 0.0);
  CHECK(field(1, "tube_mean_vz_batches") == "30");
}
