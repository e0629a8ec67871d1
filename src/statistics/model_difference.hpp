// model_difference.hpp: how precise a zone's mean v_z is, and whether two runs of one scene that
// differ only in their walls (`spoutflow compare`) give different means (host side).
//
// Both come from the runs' own time series (SeriesRow: per row, each zone's particle-samples and
// sum of v_z) over the measured window, by batch means (steady_state.hpp):
//  - one run: the zone mean sum v_z / samples batched as a ratio of sums;
//  - two runs: the difference of their zone means, batched row range by row range (paired batch
//    means; Law, "Simulation Modeling and Analysis", 5th ed., 10.2.1, the paired-t interval on
//    batch means). The runs of a comparison share the scene, the seed and so the injection and
//    the rows: their row means are positively correlated early on, and pairing removes what they
//    share, where an interval for independent runs (Welch) would count it twice. Pairing stays
//    valid when the runs decorrelate; it then costs nothing but the degrees of freedom.
// A difference is significant at 5 % when its 95 % interval excludes 0. When the batch means of
// the difference are still correlated after halving to 15 batches, the interval is too narrow
// and the verdict is not to be trusted (`correlated`): the run should be longer.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "simulation.hpp"
#include "spout_bed.hpp"
#include "steady_state.hpp"

namespace spoutflow {

// The index of the first row of the measured window: the first that starts at or after
// run.warmup (rows are [t0, t1) from t = 0; a row that straddles the warm-up is not measured).
inline std::size_t first_measured_row(const SteadyStateResult& s) {
  const std::size_t n = std::min(s.complete_rows, s.rows.size());
  std::size_t k = 0;
  while (k < n && s.rows[k].t0 < s.window_start - 1e-9 * s.row_interval) ++k;
  return k;
}

// The mean v_z of `zone` over the rows [begin, end) of s: sum v_z / particle-samples.
inline double zone_vz_over(const SteadyStateResult& s, int zone, std::size_t begin, std::size_t end) {
  double sum = 0.0, count = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    sum += s.rows[i].vz_sum[std::size_t(zone)];
    count += double(s.rows[i].count[std::size_t(zone)]);
  }
  return count > 0.0 ? sum / count : 0.0;
}

// The 95 % batch-means interval of one run's zone mean v_z over its measured window.
inline BatchMeans zone_vz_interval(const SteadyStateResult& s, int zone) {
  const std::size_t n = std::min(s.complete_rows, s.rows.size());
  return batch_means_of(n, first_measured_row(s), [&](std::size_t b, std::size_t e) { return zone_vz_over(s, zone, b, e); });
}

struct ModelDifference {
  BatchMeans d;          // mean: the difference a - b of the zone means, m/s; half_width its 95 % interval
  std::string unpaired;  // why no interval: the runs' measured rows differ ("" when paired)
  bool significant() const { return d.valid && std::fabs(d.mean) > d.half_width; }
};

// Zone mean v_z of run a minus run b, paired row by row over their common measured window.
inline ModelDifference zone_vz_difference(const SteadyStateResult& a, const SteadyStateResult& b, int zone) {
  ModelDifference r;
  const std::size_t n = std::min(a.complete_rows, a.rows.size());
  const std::size_t first = first_measured_row(a);
  if (n != std::min(b.complete_rows, b.rows.size()) || first != first_measured_row(b)) {
    r.unpaired = "the runs have different measured rows (statistics.series_interval, run.warmup or run.time differ)";
    return r;
  }
  for (std::size_t i = first; i < n; ++i)
    if (std::fabs(a.rows[i].t0 - b.rows[i].t0) > 1e-9 * a.row_interval ||
        std::fabs(a.rows[i].t1 - b.rows[i].t1) > 1e-9 * a.row_interval) {
      r.unpaired = "the runs' rows cover different times";
      return r;
    }
  r.d = batch_means_of(n, first, [&](std::size_t lo, std::size_t hi) {
    return zone_vz_over(a, zone, lo, hi) - zone_vz_over(b, zone, lo, hi);
  });
  return r;
}

}  // namespace spoutflow
