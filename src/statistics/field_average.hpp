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
// checks in a row (one check could pass the correlation test by luck: each check is another
// draw), and restarts (its samples become spin-up) while some zone's drift exceeds it (WindowRule).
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

  // The zone with the widest half-width.
  int widest() const {
    int w = 0;
    for (int z = 1; z < gas_average_zones; ++z)
      if (half_width[z] > half_width[w]) w = z;
    return w;
  }
  // The zone with the largest drift.
  int drifting() const {
    int w = 0;
    for (int z = 1; z < gas_average_zones; ++z)
      if (drift[z] > drift[w]) w = z;
    return w;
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

  // The window of `time` s with a sample every `sample_interval` s.
  GasAverage summary(double time, double sample_interval, double tolerance) const {
    GasAverage a;
    a.present = true;
    a.time = time;
    a.samples = std::int64_t(size());
    a.sample_interval = sample_interval;
    a.tolerance = tolerance;
    a.met = tolerance > 0.0 && drift_known();
    a.series.reserve(size() * gas_average_zones);
    for (std::size_t k = 0; k < size(); ++k)
      for (int z = 0; z < gas_average_zones; ++z) a.series.push_back(uz[z][k]);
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
};

}  // namespace spoutflow
