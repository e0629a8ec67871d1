// statistics_results.hpp: the run statistics' accumulators (kernels/run_statistics.hpp) turned
// into the results of a run (SI units), on the host. Used by the time loop and by the tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "communicator.hpp"
#include "rank_reduction.hpp"
#include "run_statistics.hpp"
#include "simulation.hpp"
#include "zone_statistics.hpp"

namespace spoutflow {

namespace stats_results_detail {
inline TimeDistribution time_distribution(std::int64_t count, std::int64_t step_sum, const std::vector<std::int64_t>& hist,
                                   double bin_width, double dt) {
  TimeDistribution d;
  d.count = count;
  d.mean = count > 0 ? double(step_sum) * dt / double(count) : 0.0;
  d.bin_width = bin_width;
  d.hist = hist;
  d.median = histogram_median(hist.data(), int(hist.size()), 0.0, bin_width);
  d.median_open = histogram_median_bin(hist.data(), int(hist.size())) == int(hist.size()) - 1;
  if (d.median_open) d.median = double(hist.size() - 1) * bin_width;   // the open bin's edge: a lower bound
  return d;
}

template <class V>
std::vector<std::int64_t> to_vector(const V& v) {
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<std::int64_t> out;
  if constexpr (unsigned(V::rank) == 1) {
    for (std::size_t i = 0; i < h.extent(0); ++i) out.push_back(h(i));
  } else {
    for (std::size_t i = 0; i < h.extent(0); ++i)
      for (std::size_t j = 0; j < h.extent(1); ++j) out.push_back(h(i, j));
  }
  return out;
}

}  // namespace stats_results_detail

// The cycle time's survival function S(t) from every cycle seen, by the life-table (actuarial)
// form of the Kaplan-Meier estimator on the histogram's bins (Kalbfleisch & Prentice, 2002,
// ch. 4; Klein & Moeschberger, 2003, 5.4, with delayed entry 4.6): in bin k of width h,
// n_k at risk at its start, d_k cycles ending in it, c_k open at the end (censored) and a_k
// open when the measured time began, entering the risk set at their age then (left truncation:
// the cycles of their start that ended in the warm-up are not counted, so they may not be
// either); censoring and delayed entry count half in their bin:
//   q_k = d_k / (n_k + a_k/2 - c_k/2),  S((k+1) h) = S(k h) (1 - q_k),  n_{k+1} = n_k + a_k - d_k - c_k.
// `starts`: cycles that began in the measured time (entries), at risk from age 0. The horizon
// ends at the first bin with none at risk or at the open last bin, where S cannot be followed.
inline void cycle_survival(const std::vector<std::int64_t>& d, const std::vector<std::int64_t>& c,
                           const std::vector<std::int64_t>& a, std::int64_t starts, double h, CycleSurvival& out) {
  const int bins = int(d.size()) - 1;   // the last bin is open-ended
  out.survival.assign(1, 1.0);
  out.median_open = true;
  double n = double(starts), S = 1.0, area = 0.0;
  int k = 0;
  for (; k < bins; ++k) {
    const double at_risk = n + 0.5 * double(a[k]) - 0.5 * double(c[k]);
    if (at_risk <= 0.0) break;
    const double q = std::min(1.0, double(d[k]) / at_risk);
    const double S1 = S * (1.0 - q);
    if (out.median_open && S1 <= 0.5) {
      out.median = (double(k) + (S - 0.5) / (S - S1)) * h;
      out.median_open = false;
    }
    area += 0.5 * (S + S1) * h;
    S = S1;
    out.survival.push_back(S);
    n += double(a[k] - d[k] - c[k]);
  }
  out.horizon = double(k) * h;
  out.restricted_mean = area;
  if (out.median_open) out.median = out.horizon;
}

// The circulation results that need the per-particle tracking state at the end (step end_step):
// the open cycles, the particles that never entered, the passes per particle, Little's law
// (every particle is in exactly one cycle at every instant once all circulate, so the
// particle-seconds in cycles per second are N: mean cycle = N / entry rate, Little 1961) and
// the life-table survival of the cycle time. The counts are summed over `ranks` (each holds its
// own particles' tracking arrays).
template <class Mem>
void collect_open_cycles(const RunStatistics<Mem>& st, std::int64_t end_step, CirculationResult& c, const Communicator& ranks) {
  using namespace stats_results_detail;
  const StatisticsLayout& L = st.layout;
  const auto le = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.last_entry);
  const auto np = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.passes);
  CycleSurvival& s = c.survival;
  s.censored_hist.assign(std::size_t(L.cycle_bins + 1), 0);
  c.tracked_particles = std::int64_t(le.extent(0));
  c.never_entered = 0;
  s.open_cycles = s.truncated = 0;
  c.passes_per_particle.clear();
  for (std::size_t i = 0; i < le.extent(0); ++i) {
    if (le(i) < 0) {
      ++c.never_entered;
    } else {
      ++s.open_cycles;
      ++s.censored_hist[std::size_t(stats_detail::time_bin(end_step - le(i), L.dt, L.cycle_max, L.cycle_bins))];
    }
    const std::size_t k = std::size_t(np(i));
    if (c.passes_per_particle.size() <= k) c.passes_per_particle.resize(k + 1, 0);
    ++c.passes_per_particle[k];
  }
  std::int64_t counts[3] = {c.tracked_particles, c.never_entered, s.open_cycles};
  ranks.sum(counts, 3);
  c.tracked_particles = counts[0];
  c.never_entered = counts[1];
  s.open_cycles = counts[2];
  sum_over_ranks(ranks, s.censored_hist);
  sum_over_ranks(ranks, c.passes_per_particle);
  s.truncated_hist = to_vector(st.trunc_hist);
  for (auto v : s.truncated_hist) s.truncated += v;
  const double rate = c.entries_per_s;
  s.little_mean = rate > 0 ? double(c.tracked_particles) / rate : 0.0;
  s.little_mean_entered = rate > 0 ? double(c.tracked_particles - c.never_entered) / rate : 0.0;
  cycle_survival(c.cycle.hist, s.censored_hist, s.truncated_hist, c.entries, L.cycle_max / L.cycle_bins, s);
}

// Mean of fixed-point impact sums (units of istat::unit) over n impacts; 0 when none.
inline double fixed_mean(std::int64_t sum, std::int64_t n) { return n > 0 ? double(sum) * istat::unit / double(n) : 0.0; }

// One row of the impact tables (host mirror `imp`, (rows, fields)) as counts, means and histograms.
template <class HostView>
ImpactSummary impact_summary(const HostView& imp, int row) {
  ImpactSummary s;
  s.impacts = imp(row, istat::count);
  s.mean_impact_speed = fixed_mean(imp(row, istat::vn_sum), s.impacts);
  s.mean_angle_deg = fixed_mean(imp(row, istat::theta_sum), s.impacts) * 180.0 / M_PI;
  s.mean_e_n = fixed_mean(imp(row, istat::en_sum), s.impacts);
  s.mean_e_t = fixed_mean(imp(row, istat::et_sum), s.impacts);
  for (int b = 0; b < istat::angle_bins; ++b) s.angle_hist.push_back(imp(row, istat::angle_hist + b));
  for (int b = 0; b < istat::speed_bins; ++b) s.speed_hist.push_back(imp(row, istat::speed_hist + b));
  return s;
}

// Fills res.zones (samples, mean, std and median of v_z, fraction of the particle-samples, the
// impacts that happened in the zone: speeds, angles, e_n, e_t and histograms) and res.vz_hist
// from the zone moments, the v_z histogram and the impact tables.
template <class Mem>
void collect_zone_results(const RunStatistics<Mem>& st, RunResult& res) {
  const auto hist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.vz_hist);
  const auto imp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.impacts.data);
  __int128 total_active_samples = 0;
  for (int k = 0; k < num_zones; ++k) total_active_samples += st.get_moment(zstat::count + k);
  for (int k = 0; k < num_zones; ++k) {
    ZoneResult& z = res.zones[k];
    const __int128 zcount = st.get_moment(zstat::count + k);
    z.samples = std::int64_t(zcount);
    if (z.samples > 0) {
      const double n = double(zcount);
      z.mean_vz = double(st.get_moment(zstat::vz_sum + k)) * zstat::vz_unit / n;
      const double m2 = double(st.get_moment(zstat::vz2_sum + k)) * zstat::vz2_unit / n;
      z.std_vz = std::sqrt(std::max(0.0, m2 - z.mean_vz * z.mean_vz));
      z.median_vz = histogram_median(&hist(k, 0), zstat::vz_bins, -zstat::vz_range - zstat::vz_bin, zstat::vz_bin);
      const int mb = histogram_median_bin(&hist(k, 0), zstat::vz_bins);
      z.median_vz_open = mb == 0 ? -1 : mb == zstat::vz_bins - 1 ? 1 : 0;
      if (z.median_vz_open != 0) z.median_vz = z.median_vz_open * zstat::vz_range;   // the open bin's edge, a bound
    }
    z.fraction = total_active_samples > 0 ? double(zcount) / double(total_active_samples) : 0.0;
    for (int b = 0; b < zstat::vz_bins; ++b) res.vz_hist.push_back(hist(k, b));
    static_cast<ImpactSummary&>(z) = impact_summary(imp, num_walls + k);
  }
}

// Fills res.circulation and res.profiles; `measured`: s of simulated time after the warm-up,
// which ends at step end_step; diameter and density of the particles give their mass. `ranks`: the
// ranks whose particles' tracking arrays are summed (the accumulators are summed before:
// rank_reduction.hpp).
template <class Mem>
void collect_statistics(const RunStatistics<Mem>& st, double diameter, double density, double measured, std::int64_t end_step,
                        RunResult& res, const Communicator& ranks = Communicator::world()) {
  using namespace stats_results_detail;
  const StatisticsLayout& L = st.layout;
  CirculationResult& c = res.circulation;
  c.tracked = L.tracking;
  c.measured_time = measured;
  c.particle_mass = density * M_PI * diameter * diameter * diameter / 6.0;
  const auto e = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.events);
  c.entries = e(ev::entries);
  auto T = [&e](int from, int to) { return e(ev::transitions + from * num_zones + to); };
  c.bottom_down = T(zone_tube, zone_gap) + T(zone_tube, zone_annulus);
  c.top_up = T(zone_tube, zone_fountain);
  c.top_down = T(zone_fountain, zone_tube);
  c.exits_top = e(ev::exits_top);
  c.exits_bottom = e(ev::exits_bottom);
  c.entries_per_s = measured > 0 ? double(c.entries) / measured : 0.0;
  c.circulation_per_s = measured > 0 ? double(c.entries - c.bottom_down) / measured : 0.0;
  c.top_net_per_s = measured > 0 ? double(c.top_up - c.top_down) / measured : 0.0;
  c.circulation_kg_per_s = c.circulation_per_s * c.particle_mass;
  for (int k = 0; k < num_zones * num_zones; ++k) c.transitions.push_back(e(ev::transitions + k));
  c.cycle = time_distribution(e(ev::cycles), e(ev::cycle_steps), to_vector(st.cycle_hist), L.cycle_max / L.cycle_bins, L.dt);
  c.residence = time_distribution(e(ev::passes), e(ev::pass_steps), to_vector(st.residence_hist),
                                  L.residence_max / L.residence_bins, L.dt);
  if (L.tracking) collect_open_cycles(st, end_step, c, ranks);

  ProfileResult& pr = res.profiles;
  pr.sampled = L.profiles;
  pr.z0 = L.z0; pr.z1 = L.z1; pr.r_vessel = L.r_vessel; pr.height = L.height;
  pr.height_bins = L.height_bins; pr.radius_bins = L.radius_bins; pr.radius_bands = L.radius_bands;
  pr.conc_r_bins = L.conc_r_bins; pr.conc_z_bins = L.conc_z_bins;
  pr.height_count = to_vector(st.height_count);
  const std::vector<std::int64_t> hv = to_vector(st.height_vz);
  pr.radius_count = to_vector(st.radius_count);
  const std::vector<std::int64_t> rv = to_vector(st.radius_vz);
  for (std::size_t k = 0; k < hv.size(); ++k)
    pr.height_mean_vz.push_back(pr.height_count[k] > 0 ? double(hv[k]) * profile_vz_unit / double(pr.height_count[k]) : 0.0);
  for (std::size_t k = 0; k < rv.size(); ++k)
    pr.radius_mean_vz.push_back(pr.radius_count[k] > 0 ? double(rv[k]) * profile_vz_unit / double(pr.radius_count[k]) : 0.0);
  pr.conc_count = to_vector(st.conc_count);
}

}  // namespace spoutflow
