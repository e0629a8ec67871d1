// statistics_results.hpp: the run statistics' accumulators (kernels/run_statistics.hpp) turned
// into the results of a run (SI units), on the host. Used by the time loop and by the tests.
#pragma once
#include <cmath>
#include <vector>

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

// Fills res.circulation and res.profiles; `measured`: s of simulated time after the warm-up;
// diameter and density of the particles give their mass.
template <class Mem>
void collect_statistics(const RunStatistics<Mem>& st, double diameter, double density, double measured, RunResult& res) {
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
