// field_average.hpp: how precise a frozen lattice field's time average is, and the rule that
// sets its window (host side, no Kokkos).
//
// Each sample of the window is the gas u_z averaged over each zone's gas cells. Two errors:
//  - noise: the 95 % batch-means interval of the window's mean (steady_state.hpp). The samples
//    (a few lattice steps apart) are strongly correlated, so an interval whose batch means are
//    still correlated is too narrow and never counts as meeting a tolerance;
//  - drift: a window that starts before the gas has settled carries the start-up transient in
//    its mean. MSER-5 (steady_state.hpp) finds where the transient in the window ends; the drift
//    is how far the mean moves when it is cut, |mean(all) - mean(after the cut)|.
// With a tolerance the window grows until every zone's half-width and drift are within it at two
// checks in a row (one check could pass the correlation test by luck; the second, a quarter
// longer, shares most of its samples, so it adds less than an independent draw), and restarts
// (its samples become spin-up) while some zone's drift exceeds it (WindowRule, run_window).
// Limits, measured on AR(1) series like the flagship's gas (correlation time ~40 samples): the
// 95 % interval covers ~78 % at 600 samples, ~88 % at 1350, ~93 % at 3000 (30 batches of about
// a correlation time each are too short; with a correlation time of a few samples it is ~95 %);
// the drift is a lower bound on the start-up bias (the tail MSER leaves in is not in it).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "steady_state.hpp"

namespace spoutflow {

constexpr int gas_average_zones = 4;   // num_zones of spout_bed.hpp: tube, annulus, gap, fountain

// What a frozen field's averaging window measured (stored with the field in gas_field.h5).
struct GasAverage {
  bool present = false;           // false: no averaging (transient, two-way), or a field file without it
  double time = 0.0;              // s, the window averaged
  std::int64_t samples = 0;
  double sample_interval = 0.0;   // s between samples
  double tolerance = 0.0;         // m/s, lattice.average_tolerance (0: the window is lattice.average_time)
  bool met = false;               // every zone: interval valid and uncorrelated, half-width and drift <= tolerance
  int restarts = 0;               // windows given up while the gas still drifted
  double restarted_time = 0.0;    // s of gas time those windows took (spin-up in effect)
  std::array<double, gas_average_zones> zone_uz{};      // m/s, the mean of the samples
  std::array<double, gas_average_zones> half_width{};   // m/s, 95 % batch-means half-width (0 when !valid)
  std::array<double, gas_average_zones> drift{};        // m/s, how far MSER-5's cut moves the mean
  std::array<int, gas_average_zones> batches{};
  std::array<int, gas_average_zones> correlated{};      // 1: batch means still correlated, interval too narrow
  std::array<int, gas_average_zones> valid{};           // 1: enough samples (10) for an interval
  std::vector<double> series;     // m/s, the samples' zone gas u_z, sample-major (samples x zones)

  int widest() const { return largest(half_width); }   // the zone with the widest half-width
  int drifting() const { return largest(drift); }      // the zone with the largest drift

  // f(name, array) for each per-zone array, const or not: the one list that gas_field.h5 and
  // the checkpoint store.
  template <class Self, class F>
  static void zone_arrays(Self& a, F&& f) {
    f("zone_uz", a.zone_uz);
    f("half_width", a.half_width);
    f("drift", a.drift);
    f("batches", a.batches);
    f("correlated", a.correlated);
    f("valid", a.valid);
  }

 private:
  static int largest(const std::array<double, gas_average_zones>& v) {
    return int(std::max_element(v.begin(), v.end()) - v.begin());
  }
};

// The zone gas u_z of each sample of the window, in time order (m/s).
struct ZoneGasSeries {
  std::array<std::vector<double>, gas_average_zones> uz;

  void add(const std::array<double, gas_average_zones>& sample) {
    for (int z = 0; z < gas_average_zones; ++z) uz[z].push_back(sample[z]);
  }
  void clear() {
    for (auto& v : uz) v.clear();
  }
  std::size_t size() const { return uz[0].size(); }

  // MSER-5 needs 4 batches of 5: below 20 samples no drift is known (and no tolerance is met).
  bool drift_known() const { return size() >= 20; }
  // |mean of all samples - mean of the samples after MSER-5's truncation point| of zone z.
  double drift(int z) const {
    const std::vector<double>& x = uz[z];
    const MserResult m = mser(x);
    if (m.truncation == 0 || m.truncation >= x.size()) return 0.0;
    double all = 0.0, rest = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      all += x[k];
      if (k >= m.truncation) rest += x[k];
    }
    return std::fabs(all / double(x.size()) - rest / double(x.size() - m.truncation));
  }

  // The samples, sample-major (GasAverage::series).
  std::vector<double> sample_major() const {
    std::vector<double> out;
    out.reserve(size() * gas_average_zones);
    for (std::size_t k = 0; k < size(); ++k)
      for (int z = 0; z < gas_average_zones; ++z) out.push_back(uz[z][k]);
    return out;
  }

  // The window of `time` s with a sample every `sample_interval` s (without its series: a check
  // of the window needs only the numbers; the kept window takes sample_major() once).
  GasAverage summary(double time, double sample_interval, double tolerance) const {
    GasAverage a;
    a.present = true;
    a.time = time;
    a.samples = std::int64_t(size());
    a.sample_interval = sample_interval;
    a.tolerance = tolerance;
    a.met = tolerance > 0.0 && drift_known();
    const std::vector<double> one(size(), 1.0);
    for (int z = 0; z < gas_average_zones; ++z) {
      const BatchMeans b = batch_means(uz[z], one, 0);
      double sum = 0.0;
      for (double v : uz[z]) sum += v;
      a.zone_uz[z] = size() > 0 ? sum / double(size()) : 0.0;
      a.half_width[z] = b.valid ? b.half_width : 0.0;
      a.drift[z] = drift(z);
      a.batches[z] = b.batches;
      a.correlated[z] = b.correlated ? 1 : 0;
      a.valid[z] = b.valid ? 1 : 0;
      a.met = a.met && b.valid && !b.correlated && b.half_width <= tolerance && a.drift[z] <= tolerance;
    }
    return a;
  }
};

// The window, in lattice steps: `first` (lattice.average_time), then `more` at a time; with a
// tolerance, until it is met at two checks in a row or the steps after the spin-up, given-up
// windows included, reach `last` (lattice.average_time_max). A window whose drift exceeds the
// tolerance restarts, while a whole first window still fits before `last`.
struct WindowRule {
  long long first = 0, more = 0, last = 0;
  double tolerance = 0.0;
  enum Next { done, grow, restart };
  // What follows a window that measured `a` (`met_before`: it met the tolerance at the check
  // before too), `used` steps after the spin-up.
  Next next(const GasAverage& a, bool met_before, long long used) const {
    if (tolerance <= 0.0 || (a.met && met_before) || used >= last) return done;
    double drift = 0.0;
    for (double d : a.drift) drift = std::fmax(drift, d);
    return drift > tolerance && used + first <= last ? restart : grow;
  }
  // The steps to average next, into a window now `window` steps long.
  long long chunk(long long window, long long used) const { return window == 0 ? first : std::min(more, last - used); }

  // Windows of whole samples of `every` steps (evenly spaced samples): average_time rounded up,
  // the cap rounded down (never below the first window); dt: s per step.
  static WindowRule of(double average_time, double time_max, double tolerance, double dt, long long every) {
    WindowRule r;
    r.tolerance = tolerance;
    r.first = (std::llround(average_time / dt) + every - 1) / every * every;
    r.last = tolerance > 0 ? std::max(r.first, std::llround(time_max / dt) / every * every) : r.first;
    r.more = std::max(every, r.first / 4 / every * every);
    return r;
  }
};

// The averaging loop under `rule`, the lattice behind three calls (host side: the rule and what
// it reports are tested without a lattice):
//   advance(n, series)                  n more steps into the mean, their samples into series;
//   restart()                           the mean emptied (a window given up);
//   report(a, gas_time, restarting)     each check's numbers (the progress lines).
// Returns the kept window with its series; `used`: the steps after the spin-up. The tolerance
// counts as met only when the last two checks met it: a window the cap stops after one passing
// check has not.
template <class Advance, class Restart, class Report>
GasAverage run_window(const WindowRule& rule, long long every, double dt, Advance&& advance, Restart&& restart,
                      Report&& report, long long& used) {
  ZoneGasSeries series;
  GasAverage a;
  long long window = 0;
  int restarts = 0;
  bool met_before = false;
  used = 0;
  for (;;) {
    const long long n = rule.chunk(window, used);
    advance(n, series);
    used += n;
    window += n;
    a = series.summary(double(window) * dt, double(every) * dt, rule.tolerance);
    const WindowRule::Next next = rule.next(a, met_before, used);
    report(a, double(used) * dt, next == WindowRule::restart);
    if (next == WindowRule::done) break;
    met_before = a.met;
    if (next == WindowRule::restart) {
      restart();
      series.clear();
      window = 0;   // the kept window starts after the given-up one
      met_before = false;
      ++restarts;
    }
  }
  a.met = a.met && met_before;
  a.series = series.sample_major();
  a.restarts = restarts;
  a.restarted_time = double(used - window) * dt;
  return a;
}

}  // namespace spoutflow
