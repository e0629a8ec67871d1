// zone_series.hpp: the run's time series, one row per statistics.series_interval from the first
// step (the warm-up included, so the start-up transient shows), and its steady-state analysis
// (steady_state.hpp: MSER-5 for the transient's end, batch means for the intervals).
//
// A row holds integers only (sums of sample_zones results and tube-crossing counts), so it is
// the same on 1 or N threads. Its length follows run.duration, which a restart may change: a
// checkpoint stores the rows up to its step, and the restarted run fills in the rest.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "run_statistics.hpp"
#include "simulation.hpp"
#include "steady_state.hpp"
#include "zone_statistics.hpp"

namespace spoutflow {

// Fields of a row.
namespace zser {
constexpr int samples = 0;                  // sample instants in the row
constexpr int count = 1;                    // [num_zones] particle-samples per zone
constexpr int vz_sum = 1 + num_zones;       // [num_zones] sum v_z, units of zstat::vz_unit
constexpr int entries = 1 + 2 * num_zones;  // tube entries from below since step 1, at the row's last update (cumulative)
constexpr int down = entries + 1;           // tube -> gap/annulus since step 1 (cumulative)
constexpr int fields = down + 1;
}  // namespace zser

struct ZoneSeries {
  std::int64_t row_steps = 1;   // steps per row, a multiple of the sampling cadence
  Kokkos::View<std::int64_t**, Kokkos::LayoutRight, Kokkos::HostSpace> rows;   // (rows, zser::fields)

  ZoneSeries() = default;
  ZoneSeries(std::int64_t nsteps, std::int64_t steps_per_row)
      : row_steps(steps_per_row), rows("spoutflow::series", std::size_t((nsteps + steps_per_row - 1) / steps_per_row), zser::fields) {}

  std::size_t row_of(std::int64_t step) const { return std::size_t((step - 1) / row_steps); }
  std::size_t size() const { return rows.extent(0); }

  void add_sample(std::int64_t step, const ZoneSample& z) const {
    const std::size_t r = row_of(step);
    rows(r, zser::samples) += 1;
    for (int k = 0; k < num_zones; ++k) {
      rows(r, zser::count + k) += z.v[zstat::count + k];
      rows(r, zser::vz_sum + k) += z.v[zstat::vz_sum + k];
    }
  }
  // The tube-crossing counters since step 1 (RunStatistics::events), read after `step`.
  void set_crossings(std::int64_t step, std::int64_t entries_total, std::int64_t down_total) const {
    const std::size_t r = row_of(step);
    rows(r, zser::entries) = entries_total;
    rows(r, zser::down) = down_total;
  }

  // Copies the two ev::series_* counters of RunStatistics::events (device) into the row of `step`.
  template <class Events>
  void record_crossings(std::int64_t step, const Events& events) const {
    const auto both = Kokkos::subview(events, std::make_pair(ev::series_entries, ev::series_entries + 2));
    static_assert(ev::series_down == ev::series_entries + 1, "the two series counters are adjacent");
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), both);
    set_crossings(step, h(0), h(1));
  }

  // Checkpoint: the rows up to the one holding `step` (io after the step is known).
  template <class Archive>
  void io(Archive& ar, std::int64_t step) const {
    const std::size_t n = std::min(size(), row_of(step) + 1);
    ar.io_array("series/rows", rows.data(), n * std::size_t(zser::fields));
  }
};

// Steps per row for a scene: the sampling cadence times the whole number of samples nearest
// to series_interval (at least one).
inline std::int64_t series_row_steps(double dt, std::int64_t sample_every, double series_interval) {
  const std::int64_t m = std::max<std::int64_t>(1, std::llround(series_interval / (double(sample_every) * dt)));
  return m * sample_every;
}

// The series of a scene's whole run: rows of statistics.series_interval on the sampling cadence.
inline ZoneSeries zone_series_of(const Scene& s) {
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(s.sample_interval / s.dt));
  return ZoneSeries(s.total_steps(), series_row_steps(s.dt, every, s.statistics.series_interval));
}

namespace series_detail {
inline std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g %%", 100.0 * v);
  return buf;
}
inline std::string seconds(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", v);
  return buf;
}
}  // namespace series_detail

// Rows as results (timeseries.csv), the transient's end (max of the MSER-5 truncation points of
// tube v_z, annulus v_z, annulus share and, tracked, the entry rate), and the 95 % intervals of
// the measured window's means with the warnings the summary prints. Complete rows only.
inline SteadyStateResult analyse_series(const ZoneSeries& zs, std::int64_t nsteps, double dt, std::int64_t warm_steps,
                                        double precision, bool tracked) {
  using namespace series_detail;
  SteadyStateResult out;
  out.row_interval = double(zs.row_steps) * dt;
  out.window_start = double(warm_steps) * dt;
  out.precision = precision;
  const std::size_t filled = std::min(zs.size(), std::size_t((nsteps + zs.row_steps - 1) / zs.row_steps));
  std::int64_t prev_e = 0, prev_d = 0;
  for (std::size_t r = 0; r < filled; ++r) {
    SeriesRow row;
    row.t0 = double(std::int64_t(r) * zs.row_steps) * dt;
    row.t1 = double(std::min<std::int64_t>(nsteps, std::int64_t(r + 1) * zs.row_steps)) * dt;
    row.samples = zs.rows(r, zser::samples);
    for (int k = 0; k < num_zones; ++k) {
      row.count[k] = zs.rows(r, zser::count + k);
      row.vz_sum[k] = double(zs.rows(r, zser::vz_sum + k)) * zstat::vz_unit;
    }
    row.entries = zs.rows(r, zser::entries) - prev_e;
    row.down = zs.rows(r, zser::down) - prev_d;
    prev_e = zs.rows(r, zser::entries);
    prev_d = zs.rows(r, zser::down);
    out.rows.push_back(row);
  }
  const std::size_t complete = std::min(filled, std::size_t(nsteps / zs.row_steps));
  out.complete_rows = complete;
  const std::size_t first = std::size_t((warm_steps + zs.row_steps - 1) / zs.row_steps);   // first row after the warm-up

  // Per-row numerators and denominators of each series.
  struct Def { const char* name; const char* label; const char* unit; bool mser; std::vector<double> num, den; };
  std::vector<Def> defs = {{"tube_vz", "tube v_z", "m/s", true, {}, {}},
                           {"annulus_vz", "annulus v_z", "m/s", true, {}, {}},
                           {"annulus_share", "annulus share", "", true, {}, {}}};
  if (tracked) {   // particles per second through the tube's bottom plane: gross up, and net
    defs.push_back({"entry_rate", "entry rate", "1/s", true, {}, {}});
    defs.push_back({"circulation_rate", "circulation rate", "1/s", false, {}, {}});
  }
  for (std::size_t r = 0; r < complete; ++r) {
    const SeriesRow& row = out.rows[r];
    double all = 0.0;
    for (int k = 0; k < num_zones; ++k) all += double(row.count[k]);
    defs[0].num.push_back(row.vz_sum[zone_tube]);
    defs[0].den.push_back(double(row.count[zone_tube]));
    defs[1].num.push_back(row.vz_sum[zone_annulus]);
    defs[1].den.push_back(double(row.count[zone_annulus]));
    defs[2].num.push_back(double(row.count[zone_annulus]));
    defs[2].den.push_back(all);
    if (tracked) {
      defs[3].num.push_back(double(row.entries));
      defs[3].den.push_back(row.t1 - row.t0);
      defs[4].num.push_back(double(row.entries - row.down));
      defs[4].den.push_back(row.t1 - row.t0);
    }
  }
  out.settled = true;
  std::string unsettled;
  for (const Def& d : defs) {
    SteadySeries s;
    s.name = d.name;
    s.label = d.label;
    s.unit = d.unit;
    s.mser = d.mser;
    if (d.mser) {
      std::vector<double> x(d.num.size());
      for (std::size_t r = 0; r < x.size(); ++r) x[r] = d.den[r] != 0.0 ? d.num[r] / d.den[r] : 0.0;
      const MserResult m = mser(x, 5);
      s.transient_end = double(m.truncation) * out.row_interval;
      s.settled = m.settled;
      out.transient_end = std::max(out.transient_end, s.transient_end);
      if (!m.settled) {
        out.settled = false;
        unsettled += (unsettled.empty() ? "" : ", ") + s.label;
      }
    }
    const BatchMeans b = batch_means(d.num, d.den, std::min(first, d.num.size()));
    s.valid = b.valid;
    s.mean = b.mean;
    s.half_width = b.half_width;
    s.batches = b.batches;
    s.lag1 = b.lag1;
    s.correlated = b.correlated;
    out.series.push_back(s);
  }
  out.analysed = complete >= 20;   // MSER-5 needs 4 batches of 5 rows
  const double window = double(complete > first ? complete - first : 0) * out.row_interval;
  out.window_length = window;
  if (!out.analysed) {
    out.warnings.push_back("the run is too short to find its steady state: " + std::to_string(complete) + " rows of " +
                           seconds(out.row_interval) + " (statistics.series_interval), MSER-5 needs 20");
    return out;
  }
  if (!out.settled)
    out.warnings.push_back(unsettled + " still drifting at the end of the run (MSER-5 cut at the edge of its search, "
                           "the first half): the run does not reach a steady state; run longer");
  if (out.window_start < out.transient_end)
    out.warnings.push_back("the measured window starts at t = " + seconds(out.window_start) +
                           ", before the steady state (t = " + seconds(out.transient_end) +
                           "): its means include the start-up transient; set run.warmup >= " + seconds(out.transient_end));
  for (const SteadySeries& s : out.series) {
    if (!s.valid) {
      out.warnings.push_back(s.label + ": the measured window (" + seconds(window) + ") is too short for a batch-means interval");
      continue;
    }
    const double rel = s.mean != 0.0 ? s.half_width / std::fabs(s.mean) : INFINITY;
    if (rel > precision)
      out.warnings.push_back(s.label + ": the 95 % interval is +-" + percent(rel) + " of the mean, more than statistics.precision = " +
                             percent(precision) + ": about " + seconds(window * rel * rel / (precision * precision)) +
                             " of measured time would reach it (" + seconds(window) + " here)");
    if (s.correlated)
      out.warnings.push_back(s.label + ": its batch means are still correlated (lag-1 " + std::to_string(s.lag1).substr(0, 5) +
                             " over " + std::to_string(s.batches) + " batches): the interval is too narrow; run longer");
  }
  return out;
}

}  // namespace spoutflow
