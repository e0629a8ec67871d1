// summary.cpp: JSON and table output of a run, and atomic file writes.
#include "summary.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "atomic_file.hpp"
#include "json_text.hpp"
#include "impact_statistics.hpp"
#include "model_difference.hpp"
#include "spout_bed.hpp"
#include "zone_statistics.hpp"

namespace spoutflow {

namespace {

using json::num;
using json::quoted;

std::string int_list(const std::vector<std::int64_t>& v) {
  std::string out = "[";
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + std::to_string(v[k]);
  return out + "]";
}

// An impact row's means and histograms (a wall's or a zone's), as the JSON members after "impacts".
std::string impact_json(const ImpactSummary& m) {
  return ", \"mean_impact_normal_speed_m_per_s\": " + num(m.mean_impact_speed) + ", \"mean_impact_angle_deg\": " +
         num(m.mean_angle_deg) + ", \"mean_e_n\": " + num(m.mean_e_n) + ", \"mean_e_t\": " + num(m.mean_e_t) +
         ",\n      \"angle_histogram\": " + int_list(m.angle_hist) + ",\n      \"speed_histogram\": " + int_list(m.speed_hist);
}

// The histogram columns of impacts.csv and zones.csv: 5-degree angle bins, then 0.25 m/s
// normal-speed bins (the last one open).
std::string impact_histogram_header() {
  std::string h;
  for (int b = 0; b < istat::angle_bins; ++b)
    h += ",angle_" + num(b * istat::angle_bin_deg) + "_" + num((b + 1) * istat::angle_bin_deg) + "_deg";
  for (int b = 0; b < istat::speed_bins; ++b)
    h += ",speed_" + num(b * istat::speed_bin) + "_" + (b + 1 < istat::speed_bins ? num((b + 1) * istat::speed_bin) : "inf") +
         "_m_per_s";
  return h;
}
std::string impact_histogram_cells(const ImpactSummary& m) {
  std::string c;
  for (auto n : m.angle_hist) c += "," + std::to_string(n);
  for (auto n : m.speed_hist) c += "," + std::to_string(n);
  return c;
}

// The steady-state analysis (src/statistics/zone_series.hpp) as a JSON object.
std::string steady_state_json(const SteadyStateResult& st) {
  std::ostringstream o;
  o << "{\"method\": \"MSER-5 truncation (max over the series marked mser), 95 % batch-means intervals\", "
    << "\"analysed\": " << (st.analysed ? "true" : "false") << ", \"series_interval_s\": " << num(st.row_interval)
    << ", \"complete_rows\": " << st.complete_rows << ", \"transient_end_s\": " << num(st.transient_end)
    << ", \"settled\": " << (st.settled ? "true" : "false") << ", \"measured_window_start_s\": " << num(st.window_start)
    << ", \"measured_window_length_s\": " << num(st.window_length) << ", \"precision\": " << num(st.precision)
    << ",\n    \"series\": {";
  for (std::size_t k = 0; k < st.series.size(); ++k) {
    const SteadySeries& x = st.series[k];
    o << (k ? "," : "") << "\n      " << quoted(x.name) << ": {\"unit\": " << quoted(x.unit)
      << ", \"mser\": " << (x.mser ? "true" : "false") << ", \"transient_end_s\": " << num(x.transient_end)
      << ", \"settled\": " << (x.settled ? "true" : "false") << ", \"interval_valid\": " << (x.valid ? "true" : "false")
      << ", \"mean\": " << num(x.mean) << ", \"half_width_95\": " << num(x.half_width) << ", \"batches\": " << x.batches
      << ", \"batch_lag1\": " << num(x.lag1) << ", \"batches_correlated\": " << (x.correlated ? "true" : "false") << "}";
  }
  o << "},\n    \"warnings\": [";
  for (std::size_t k = 0; k < st.warnings.size(); ++k) o << (k ? ", " : "") << quoted(st.warnings[k]);
  o << "]}";
  return o.str();
}

// timeseries.csv: one row per series_interval from t = 0, the warm-up included.
std::string timeseries_csv(const SteadyStateResult& st) {
  std::ostringstream o;
  o << "t_start_s,t_end_s,samples";
  for (int z = 0; z < num_zones; ++z) o << "," << zone_name(z) << "_share";
  for (int z = 0; z < num_zones; ++z) o << "," << zone_name(z) << "_mean_vz_m_per_s";
  o << ",tube_entries,bottom_plane_down,tube_entries_per_s,circulation_rate_particles_per_s\n";
  for (const SeriesRow& row : st.rows) {
    double all = 0.0;
    for (auto c : row.count) all += double(c);
    const double span = row.t1 - row.t0;
    o << num(row.t0) << "," << num(row.t1) << "," << row.samples;
    for (int z = 0; z < num_zones; ++z) o << "," << num(all > 0 ? double(row.count[z]) / all : 0.0);
    for (int z = 0; z < num_zones; ++z) o << "," << num(row.count[z] > 0 ? row.vz_sum[z] / double(row.count[z]) : 0.0);
    o << "," << row.entries << "," << row.down << "," << num(span > 0 ? double(row.entries) / span : 0.0) << ","
      << num(span > 0 ? double(row.entries - row.down) / span : 0.0) << "\n";
  }
  return o.str();
}

// The summary's steady-state lines: where the transient ends, the window's intervals, warnings.
void print_steady_state(const SteadyStateResult& st, std::ostream& os) {
  char line[320];
  std::string names;
  for (const SteadySeries& x : st.series)
    if (x.mser) names += (names.empty() ? "" : ", ") + x.label;
  if (st.analysed) {
    std::snprintf(line, sizeof line, "\nsteady state from t = %.3g s (MSER-5 on %s; rows of %.3g s)%s; measured window starts at %.3g s\n",
                  st.transient_end, names.c_str(), st.row_interval, st.settled ? "" : " or later: not settled", st.window_start);
    os << line;
    std::snprintf(line, sizeof line, "  95 %% batch-means intervals of the measured window's means (%.3g s):\n", st.window_length);
    os << line;
    for (const SteadySeries& x : st.series) {
      if (!x.valid) continue;
      const bool share = x.unit.empty();
      const double f = share ? 100.0 : 1.0;
      std::snprintf(line, sizeof line, "    %-17s %+11.5g +- %-10.3g %-4s (%.2g %%, %d batches)\n", x.label.c_str(), f * x.mean,
                    f * x.half_width, share ? "%" : x.unit.c_str(),
                    x.mean != 0.0 ? 100.0 * x.half_width / std::fabs(x.mean) : 0.0, x.batches);
      os << line;
    }
  }
  for (const std::string& w : st.warnings) os << "WARNING: " << w << "\n";
}

std::string num_list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + num(v[k]);
  return out + "]";
}

const char* boolean(bool b) { return b ? "true" : "false"; }

// A median for a table: a value in an open-ended end bin only bounds it (open: -1 below, +1 above).
std::string median_text(double v, int open, const char* format) {
  char buf[32];
  if (open != 0) std::snprintf(buf, sizeof buf, open < 0 ? "< %.4g" : "> %.4g", v);
  else std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string formatted(const char* format, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Right-aligned in `width` columns (printf's %10s counts bytes, and the dash is 3 in UTF-8).
std::string aligned_right(const std::string& text, std::size_t width) {
  std::size_t cols = 0;
  for (const char c : text) cols += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return std::string(cols < width ? width - cols : 0, ' ') + text;
}

// "—" (U+2014) for a value that does not exist, such as the mean velocity of an empty zone.
std::string dash(std::size_t width) { return aligned_right("\u2014", width); }

// The frozen field's averaging window: per zone, the gas u_z and its 95 % half-width.
std::string average_json(const GasAverage& a) {
  if (!a.present) return "null";
  std::ostringstream o;
  o << "{\"window_s\": " << num(a.time) << ", \"samples\": " << a.samples << ", \"sample_interval_s\": "
    << num(a.sample_interval) << ", \"tolerance_m_per_s\": " << num(a.tolerance) << ", \"tolerance_met\": "
    << (a.tolerance > 0 ? boolean(a.met) : "null") << ", \"restarts\": " << a.restarts << ", \"restarted_s\": "
    << num(a.restarted_time) << ", \"zones\": {";
  for (int z = 0; z < gas_average_zones; ++z)
    o << (z ? ", " : "") << quoted(zone_name(z)) << ": {\"gas_uz_m_per_s\": " << num(a.zone_uz[z])
      << ", \"half_width_95_m_per_s\": " << num(a.half_width[z]) << ", \"drift_m_per_s\": " << num(a.drift[z])
      << ", \"batches\": " << a.batches[z] << ", \"interval_valid\": " << boolean(a.valid[z] != 0)
      << ", \"batches_correlated\": " << boolean(a.correlated[z] != 0) << "}";
  o << "}}";
  return o.str();
}

// The same as lines of the summary, with what the tolerance came to.
std::string average_text(const GasAverage& a) {
  if (!a.present) return "";
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "     averaged %.3g s (%lld samples)", a.time, (long long)a.samples);
  o << line;
  if (a.restarts > 0) {
    std::snprintf(line, sizeof line, ", after %d window%s given up (%.3g s) while the gas still drifted", a.restarts,
                  a.restarts == 1 ? "" : "s", a.restarted_time);
    o << line;
  }
  o << "\n     gas u_z and 95 % half-width, m/s:";
  bool correlated = false;
  for (int z = 0; z < gas_average_zones; ++z) {
    std::snprintf(line, sizeof line, " %s %+.3f +- %.3f%s", zone_name(z), a.zone_uz[z], a.half_width[z],
                  a.valid[z] ? (a.correlated[z] ? "*" : "") : " (too few samples)");
    o << line << (z + 1 < gas_average_zones ? "," : "\n");
    correlated = correlated || a.correlated[z];
  }
  if (correlated) o << "     (* batch means still correlated: that interval is too narrow; average longer)\n";
  const int d = a.drifting();
  std::snprintf(line, sizeof line,
                "     drift (the mean's move when MSER-5 cuts the window's start): %.3g m/s at most (%s)%s\n", a.drift[d],
                zone_name(d),
                a.tolerance <= 0 && a.drift[d] > a.half_width[d]
                    ? ": more than its interval, lengthen lattice.spinup_time or set lattice.average_tolerance"
                    : "");
  o << line;
  if (a.tolerance > 0) {
    std::snprintf(line, sizeof line, "     tolerance %.3g m/s: %s\n", a.tolerance,
                  a.met ? "met" : "NOT met by lattice.average_time_max (raise it, or loosen lattice.average_tolerance)");
    o << line;
  }
  return o.str();
}

// Mean passes per particle from the passes-per-particle histogram.
double mean_passes(const CirculationResult& c) {
  double n = 0, sum = 0;
  for (std::size_t k = 0; k < c.passes_per_particle.size(); ++k) {
    n += double(c.passes_per_particle[k]);
    sum += double(k) * double(c.passes_per_particle[k]);
  }
  return n > 0 ? sum / n : 0.0;
}

double fraction(std::int64_t part, std::int64_t whole) { return whole > 0 ? double(part) / double(whole) : 0.0; }

}  // namespace

namespace {
// The cycle time from every cycle (CycleSurvival), the particles that never entered, the passes per particle.
std::string survival_json(const CirculationResult& c) {
  const CycleSurvival& s = c.survival;
  std::ostringstream o;
  o << "{\"little_mean_s\": " << num(s.little_mean) << ", \"little_mean_entered_s\": " << num(s.little_mean_entered)
    << ", \"km_median_s\": " << num(s.median) << ", \"km_median_open\": " << boolean(s.median_open)
    << ", \"km_restricted_mean_s\": " << num(s.restricted_mean) << ", \"km_horizon_s\": " << num(s.horizon)
    << ", \"open_cycles_at_end\": " << s.open_cycles << ", \"open_cycles_at_start\": " << s.truncated
    << ",\n      \"tracked_particles\": " << c.tracked_particles << ", \"never_entered\": " << c.never_entered
    << ", \"never_entered_fraction\": " << num(fraction(c.never_entered, c.tracked_particles))
    << ", \"mean_passes_per_particle\": " << num(mean_passes(c))
    << ",\n      \"passes_per_particle\": " << int_list(c.passes_per_particle)
    << ",\n      \"km_survival_at_bin_edges\": " << num_list(s.survival) << "}";
  return o.str();
}
}  // namespace

std::string summary_json(const RunResult& r) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"spoutflow_version\": " << quoted(r.version) << ",\n";
  o << "  \"scene\": " << quoted(r.scene) << ",\n";
  o << "  \"backend\": " << quoted(r.backend) << ",\n  \"threads\": " << r.threads << ",\n";
  // Ranks and the load balance: the split, not the physics (a run's tables are the same on any ranks).
  const GasReport& gr = r.gas_report;
  o << "  \"ranks\": {\"count\": " << r.ranks << ", \"particles_min\": " << r.rank_particles_min
    << ", \"particles_max\": " << r.rank_particles_max << ", \"imbalance\": " << num(r.rank_imbalance)
    << ", \"bytes_sent_per_step\": " << num(r.rank_bytes_per_step)
    << ", \"collectives_per_step\": " << num(r.rank_collectives_per_step)
    << ", \"messages_per_step\": " << num(r.rank_messages_per_step);
  if (gr.slab_cells_max > 0)   // the lattice's spin-up on slabs
    o << ", \"lattice_cells_min\": " << gr.slab_cells_min << ", \"lattice_cells_max\": " << gr.slab_cells_max
      << ", \"lattice_imbalance\": " << num(double(gr.slab_cells_max) * r.ranks / double(gr.nx * std::int64_t(gr.ny) * gr.nz))
      << ", \"spinup_bytes_per_lattice_step\": " << num(gr.slab_bytes_per_step);
  o << "},\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"precision\": " << quoted(r.precision) << ",\n  \"integrator\": " << quoted(r.integrator)
    << ",\n  \"drag\": " << quoted(r.drag) << ",\n  \"lift\": " << quoted(r.lift) << ",\n  \"magnus\": " << quoted(r.magnus) << ",\n  \"gas\": " << quoted(r.gas) << ",\n";
  o << "  \"wall_path\": " << quoted(r.walls) << ",\n  \"rotation\": " << (r.rotation ? "true" : "false") << ",\n";
  o << "  \"particles\": " << r.particles << ",\n  \"steps\": " << r.steps << ",\n";
  o << "  \"restart_step\": " << r.restart_step << ",\n";   // the checkpoint's step a restart continued from; 0: fresh
  o << "  \"dt_s\": " << num(r.dt) << ",\n  \"simulated_time_s\": " << num(r.simulated_time) << ",\n";
  o << "  \"warmup_s\": " << num(r.warmup) << ",\n  \"measured_time_s\": " << num(r.measured_time)
    << ",\n  \"statistics_samples\": " << r.samples << ",\n";
  o << "  \"wall_clock_s\": " << num(r.wall_seconds) << ",\n";
  o << "  \"statistics_wall_clock_s\": " << num(r.stats_seconds) << ",\n";
  o << "  \"sort_wall_clock_s\": " << num(r.sort_seconds) << ",\n";
  o << "  \"particle_steps_per_s\": " << num(r.particle_steps_per_second) << ",\n";
  // > 1: a one-pass sweep's member, whose wall-clock numbers above are the whole pass's
  o << "  \"pass_members\": " << r.pass_members << ",\n";
  o << "  \"bytes_per_particle\": " << r.bytes_per_particle << ",\n";
  o << "  \"fates\": {\"active\": " << r.active << ", \"error\": " << r.errors << "},\n";
  o << "  \"wall_violations\": " << r.wall_violations << ",\n";
  o << "  \"impacts\": " << r.impacts << ",\n  \"impacts_warmup\": " << r.impacts_warmup << ",\n";
  o << "  \"truncated_particle_steps\": " << r.truncated_steps << ",\n";
  o << "  \"resting_contacts\": " << r.resting_contacts << ",\n";
  o << "  \"zones\": {\n";
  for (int z = 0; z < num_zones; ++z) {
    const ZoneResult& zr = r.zones[z];
    o << "    " << quoted(zone_name(z)) << ": {\"particle_samples\": " << zr.samples
      << ", \"fraction\": " << num(zr.fraction) << ", \"mean_vz_m_per_s\": " << num(zr.mean_vz)
      << ", \"median_vz_m_per_s\": " << num(zr.median_vz) << ", \"median_vz_open\": " << boolean(zr.median_vz_open != 0)
      << ", \"std_vz_m_per_s\": " << num(zr.std_vz) << ", \"gas_mean_uz_m_per_s\": " << num(r.gas_report.zone_uz[z])
      << ",\n      \"impacts\": " << zr.impacts << impact_json(zr) << "}" << (z + 1 < num_zones ? "," : "") << "\n";
  }
  o << "  },\n";
  const GasReport& g = r.gas_report;
  if (g.lattice) {
    o << "  \"lattice\": {\"coupling\": " << quoted(g.coupling) << ", \"collision\": " << quoted(g.collision)
      << ", \"cells\": [" << g.nx << ", " << g.ny << ", " << g.nz
      << "], \"fluid_cells\": " << g.fluid_cells << ", \"dx_m\": " << num(g.dx) << ", \"dt_s\": " << num(g.dt)
      << ", \"substeps_per_particle_step\": " << g.substeps << ", \"tau\": " << num(g.tau) << ", \"nu_lattice\": "
      << num(g.nu_lb) << ", \"inlet_u_lattice\": " << num(g.u_lb) << ", \"mach\": " << num(g.mach) << ", \"nozzle_reynolds\": " << num(g.reynolds)
      << ", \"spinup_steps\": " << g.spinup_steps << ", \"average_steps\": " << g.average_steps
      << ", \"converged\": " << (g.converged ? "true" : "false") << ", \"residual\": " << num(g.residual)
      << ", \"spinup_wall_s\": " << num(g.spinup_seconds) << ", \"spinup_mlups\": " << num(g.mlups)
      << ", \"field_file\": " << quoted(g.field_from) << ",\n    \"average\": " << average_json(g.average)
      << ",\n    \"inlet_flow_m3_per_s\": {\"nozzle_specified\": "
      << num(g.nozzle_flow_specified) << ", \"nozzle_delivered\": " << num(g.nozzle_flow_delivered)
      << ", \"nozzle_velocity_scale\": " << num(g.nozzle_scale) << ", \"distributor_specified\": "
      << num(g.distributor_flow_specified) << ", \"distributor_delivered\": " << num(g.distributor_flow_delivered)
      << ", \"distributor_velocity_scale\": " << num(g.distributor_scale) << "}},\n";
  }
  o << "  \"impact_histograms\": {\"angle_bin_deg\": " << num(istat::angle_bin_deg)
    << ", \"speed_bin_m_per_s\": " << num(istat::speed_bin) << ", \"last_speed_bin_open\": true},\n";
  const CirculationResult& c = r.circulation;
  auto dist = [](const TimeDistribution& d) {
    return "{\"count\": " + std::to_string(d.count) + ", \"mean_s\": " + num(d.mean) + ", \"median_s\": " + num(d.median) +
           ", \"median_open\": " + boolean(d.median_open) + ", \"bin_width_s\": " + num(d.bin_width) + ", \"last_bin_open\": true, \"histogram\": " + int_list(d.hist) + "}";
  };
  o << "  \"circulation\": {\"tracked\": " << (c.tracked ? "true" : "false") << ", \"measured_time_s\": " << num(c.measured_time)
    << ", \"particle_mass_kg\": " << num(c.particle_mass) << ",\n    \"tube_entries_from_below\": " << c.entries
    << ", \"tube_entries_per_s\": " << num(c.entries_per_s) << ", \"bottom_plane_crossings_down\": " << c.bottom_down
    << ", \"top_plane_crossings_up\": " << c.top_up << ", \"top_plane_crossings_down\": " << c.top_down
    << ", \"top_plane_net_up_per_s\": " << num(c.top_net_per_s) << ",\n    \"circulation_rate_particles_per_s\": " << num(c.circulation_per_s)
    << ", \"circulation_rate_kg_per_s\": " << num(c.circulation_kg_per_s) << ",\n    \"passes_exit_top\": " << c.exits_top
    << ", \"passes_exit_bottom\": " << c.exits_bottom << ",\n    \"cycle_time\": " << dist(c.cycle)
    << ",\n    \"cycle_time_all\": " << survival_json(c)
    << ",\n    \"residence_time_tube\": " << dist(c.residence) << ",\n    \"zone_transitions\": {";
  for (int a = 0; a < num_zones && !c.transitions.empty(); ++a) {
    o << (a ? ", " : "") << quoted(zone_name(a)) << ": {";
    for (int b = 0; b < num_zones; ++b)
      o << (b ? ", " : "") << quoted(zone_name(b)) << ": " << c.transitions[std::size_t(a * num_zones + b)];
    o << "}";
  }
  o << "}},\n";
  o << "  \"profiles\": {\"sampled\": " << (r.profiles.sampled ? "true" : "false") << ", \"height_bins\": " << r.profiles.height_bins
    << ", \"radius_bins\": " << r.profiles.radius_bins << ", \"radius_bands\": " << r.profiles.radius_bands
    << ", \"concentration_bins_r_z\": [" << r.profiles.conc_r_bins << ", " << r.profiles.conc_z_bins << "]},\n";
  o << "  \"steady_state\": " << steady_state_json(r.steady) << ",\n";
  o << "  \"tables\": [\"zones.csv\", \"impacts.csv\"";
  for (const auto& t : statistics_tables(r)) o << ", " << quoted(t.first);
  o << "],\n";
  o << "  \"walls\": {\n";
  for (int w = 0; w < num_walls; ++w) {
    const WallResult& wr = r.walls_by_id[w];
    o << "    " << quoted(wall_name(w)) << ": {\"model\": " << quoted(wr.model) << ", \"impacts\": " << wr.impacts
      << ", \"impacts_per_particle_per_s\": " << num(wr.impact_rate) << impact_json(wr) << "}"
      << (w + 1 < num_walls ? "," : "") << "\n";
  }
  o << "  }\n}\n";
  return o.str();
}

std::string impacts_csv(const RunResult& r) {
  std::ostringstream o;
  o << "wall,model,impacts,impacts_per_particle_per_s,mean_impact_normal_speed_m_per_s,mean_impact_angle_deg,mean_e_n,mean_e_t"
    << impact_histogram_header() << "\n";
  for (int w = 0; w < num_walls; ++w) {
    const WallResult& wr = r.walls_by_id[w];
    o << wall_name(w) << "," << wr.model << "," << wr.impacts << "," << num(wr.impact_rate) << "," << num(wr.mean_impact_speed)
      << "," << num(wr.mean_angle_deg) << "," << num(wr.mean_e_n) << "," << num(wr.mean_e_t) << impact_histogram_cells(wr)
      << "\n";
  }
  return o.str();
}

std::string zones_csv(const RunResult& r) {
  std::ostringstream o;
  o << "zone,particle_samples,fraction,mean_vz_m_per_s,median_vz_m_per_s,std_vz_m_per_s,impacts,mean_e_n,mean_e_t,"
       "gas_mean_uz_m_per_s,median_vz_open,mean_impact_normal_speed_m_per_s,mean_impact_angle_deg"
    << impact_histogram_header() << "\n";
  for (int z = 0; z < num_zones; ++z) {
    const ZoneResult& zr = r.zones[z];
    o << zone_name(z) << "," << zr.samples << "," << num(zr.fraction) << "," << num(zr.mean_vz) << "," << num(zr.median_vz)
      << "," << num(zr.std_vz) << "," << zr.impacts << "," << num(zr.mean_e_n) << "," << num(zr.mean_e_t) << ","
      << num(r.gas_report.zone_uz[z]) << "," << zr.median_vz_open << "," << num(zr.mean_impact_speed) << ","
      << num(zr.mean_angle_deg) << impact_histogram_cells(zr) << "\n";
  }
  return o.str();
}

std::vector<std::pair<std::string, std::string>> statistics_tables(const RunResult& r) {
  std::vector<std::pair<std::string, std::string>> out;
  {
    std::ostringstream o;
    o << "vz_lo_m_per_s,vz_hi_m_per_s";
    for (int z = 0; z < num_zones; ++z) o << "," << zone_name(z) << "_count";
    o << "\n";
    for (int b = 0; b < zstat::vz_bins && r.vz_hist.size() == std::size_t(num_zones * zstat::vz_bins); ++b) {
      const double lo = -zstat::vz_range + (b - 1) * zstat::vz_bin;
      o << (b == 0 ? "-inf" : num(lo)) << "," << (b + 1 == zstat::vz_bins ? "inf" : num(lo + zstat::vz_bin));
      for (int z = 0; z < num_zones; ++z) o << "," << r.vz_hist[std::size_t(z * zstat::vz_bins + b)];
      o << "\n";
    }
    out.emplace_back("vz_histogram.csv", o.str());
  }
  const ProfileResult& p = r.profiles;
  if (p.sampled) {
    std::ostringstream o;
    o << "z_lo_m,z_hi_m,tube_count,tube_vz_mean_m_per_s,annulus_count,annulus_vz_mean_m_per_s\n";
    const double dz = (p.z1 - p.z0) / p.height_bins;
    for (int b = 0; b < p.height_bins; ++b) {
      const std::size_t t = std::size_t(b), a = std::size_t(p.height_bins + b);
      o << num(p.z0 + b * dz) << "," << num(p.z0 + (b + 1) * dz) << "," << p.height_count[t] << ","
        << num(p.height_mean_vz[t]) << "," << p.height_count[a] << "," << num(p.height_mean_vz[a]) << "\n";
    }
    out.emplace_back("profile_height.csv", o.str());
    std::ostringstream q;
    q << "band,z_lo_m,z_hi_m,r_lo_m,r_hi_m,count,vz_mean_m_per_s\n";
    const double bz = (p.z1 - p.z0) / p.radius_bands, dr = p.r_vessel / p.radius_bins;
    for (int k = 0; k < p.radius_bands; ++k)
      for (int b = 0; b < p.radius_bins; ++b) {
        const std::size_t i = std::size_t(k * p.radius_bins + b);
        q << k << "," << num(p.z0 + k * bz) << "," << num(p.z0 + (k + 1) * bz) << "," << num(b * dr) << "," << num((b + 1) * dr)
          << "," << p.radius_count[i] << "," << num(p.radius_mean_vz[i]) << "\n";
      }
    out.emplace_back("profile_radius.csv", q.str());
    std::ostringstream c;
    c << "r_lo_m,r_hi_m,z_lo_m,z_hi_m,cell_volume_m3,count,mean_particles,particles_per_m3\n";
    const double cr = p.r_vessel / p.conc_r_bins, cz = p.height / p.conc_z_bins;
    const double samples = double(r.samples);
    for (int i = 0; i < p.conc_r_bins; ++i)
      for (int j = 0; j < p.conc_z_bins; ++j) {
        const std::int64_t n = p.conc_count[std::size_t(i * p.conc_z_bins + j)];
        const double r0 = i * cr, r1 = (i + 1) * cr;
        const double vol = M_PI * (r1 * r1 - r0 * r0) * cz;   // the annular cell, walls included
        const double mean = samples > 0 ? double(n) / samples : 0.0;
        c << num(r0) << "," << num(r1) << "," << num(j * cz) << "," << num((j + 1) * cz) << "," << num(vol) << "," << n << ","
          << num(mean) << "," << num(mean / vol) << "\n";
      }
    out.emplace_back("concentration.csv", c.str());
  }
  const CirculationResult& cc = r.circulation;
  if (cc.tracked) {
    auto hist = [](const TimeDistribution& d, const char* name) {
      std::ostringstream o;
      o << name << "_lo_s," << name << "_hi_s,count\n";
      for (std::size_t b = 0; b < d.hist.size(); ++b)
        o << num(double(b) * d.bin_width) << "," << (b + 1 < d.hist.size() ? num(double(b + 1) * d.bin_width) : "inf") << ","
          << d.hist[b] << "\n";
      return o.str();
    };
    {
      const CycleSurvival& sv = cc.survival;
      std::ostringstream o;
      o << "cycle_time_lo_s,cycle_time_hi_s,count,open_at_end,open_at_start,km_survival_at_lo\n";
      for (std::size_t b = 0; b < cc.cycle.hist.size(); ++b)
        o << num(double(b) * cc.cycle.bin_width) << ","
          << (b + 1 < cc.cycle.hist.size() ? num(double(b + 1) * cc.cycle.bin_width) : "inf") << "," << cc.cycle.hist[b] << ","
          << (b < sv.censored_hist.size() ? sv.censored_hist[b] : 0) << ","
          << (b < sv.truncated_hist.size() ? sv.truncated_hist[b] : 0) << ","
          << (b < sv.survival.size() ? num(sv.survival[b]) : "") << "\n";
      out.emplace_back("cycle_time.csv", o.str());
      std::ostringstream q;
      q << "passes,particles\n";
      for (std::size_t k = 0; k < cc.passes_per_particle.size(); ++k) q << k << "," << cc.passes_per_particle[k] << "\n";
      out.emplace_back("passes_per_particle.csv", q.str());
    }
    out.emplace_back("residence_time.csv", hist(cc.residence, "residence_time"));
    std::ostringstream o;
    o << "measured_time_s,tube_entries_from_below,tube_entries_per_s,bottom_plane_crossings_down,top_plane_crossings_up,"
         "top_plane_crossings_down,top_plane_net_up_per_s,circulation_rate_particles_per_s,"
         "circulation_rate_kg_per_s,cycles,cycle_time_mean_s,cycle_time_median_s,passes,residence_time_mean_s,"
         "residence_time_median_s,passes_exit_top,passes_exit_bottom,cycle_time_median_open,residence_time_median_open,"
         "cycle_time_little_s,cycle_time_little_entered_s,cycle_time_km_median_s,cycle_time_km_median_open,"
         "cycle_time_km_restricted_mean_s,cycle_time_km_horizon_s,open_cycles_at_end,open_cycles_at_start,tracked_particles,"
         "never_entered_fraction,mean_passes_per_particle\n";
    o << num(cc.measured_time) << "," << cc.entries << "," << num(cc.entries_per_s) << "," << cc.bottom_down << "," << cc.top_up
      << "," << cc.top_down << "," << num(cc.top_net_per_s) << ","
      << num(cc.circulation_per_s) << "," << num(cc.circulation_kg_per_s) << "," << cc.cycle.count << "," << num(cc.cycle.mean)
      << "," << num(cc.cycle.median) << "," << cc.residence.count << "," << num(cc.residence.mean) << ","
      << num(cc.residence.median) << "," << cc.exits_top << "," << cc.exits_bottom << "," << int(cc.cycle.median_open) << ","
      << int(cc.residence.median_open) << "," << num(cc.survival.little_mean) << "," << num(cc.survival.little_mean_entered)
      << "," << num(cc.survival.median) << "," << int(cc.survival.median_open) << "," << num(cc.survival.restricted_mean) << ","
      << num(cc.survival.horizon) << "," << cc.survival.open_cycles << "," << cc.survival.truncated << ","
      << cc.tracked_particles << "," << num(fraction(cc.never_entered, cc.tracked_particles)) << "," << num(mean_passes(cc))
      << "\n";
    out.emplace_back("circulation.csv", o.str());
  }
  if (!r.steady.rows.empty()) out.emplace_back("timeseries.csv", timeseries_csv(r.steady));
  return out;
}

namespace {
// The unbiased cycle time (every cycle, open ones censored), the particles that never entered,
// the passes per particle.
void print_cycle_survival(const CirculationResult& c, std::ostream& os) {
  const CycleSurvival& s = c.survival;
  char line[256];
  if (c.entries > 0)
    std::snprintf(line, sizeof line, "  cycle time        mean %.4g s (Little: %lld particles / %.4g entries per s; %.4g s for the entered only)\n",
                  s.little_mean, (long long)c.tracked_particles, c.entries_per_s, s.little_mean_entered);
  else
    std::snprintf(line, sizeof line, "  cycle time        no entries in %.3g s measured (run longer)\n", c.measured_time);
  os << line;
  if (c.entries + s.truncated == 0) return;   // no cycle seen: no life table
  std::snprintf(line, sizeof line, "                    median %s s, mean up to %.3g s %.4g s  (life table; %lld open at the end, %lld at the start)\n",
                median_text(s.median, s.median_open ? 1 : 0, "%.4g").c_str(), s.horizon, s.restricted_mean,
                (long long)s.open_cycles, (long long)s.truncated);
  os << line;
  const auto& pp = c.passes_per_particle;
  auto share = [&](std::size_t k) { return k < pp.size() ? 100.0 * fraction(pp[k], c.tracked_particles) : 0.0; };
  std::int64_t more = 0;
  for (std::size_t k = 3; k < pp.size(); ++k) more += pp[k];
  std::snprintf(line, sizeof line, "  passes/particle   mean %.3g; 0: %.1f%%  1: %.1f%%  2: %.1f%%  3+: %.1f%%   never entered since t = 0: %.1f%%\n",
                mean_passes(c), share(0), share(1), share(2), 100.0 * fraction(more, c.tracked_particles),
                100.0 * fraction(c.never_entered, c.tracked_particles));
  os << line;
}
}  // namespace

void print_summary(const RunResult& r, std::ostream& os) {
  char line[512];   // the lattice line carries a file name
  std::snprintf(line, sizeof line, "spoutflow %s  %s  %lld particles  %lld steps of %.3g s  (%.4g s simulated, %s, %s)\n",
                r.version.c_str(), r.scene.c_str(), (long long)r.particles, (long long)r.steps, r.dt, r.simulated_time,
                r.precision.c_str(), r.integrator.c_str());
  os << line;
  if (r.lift != "none") os << "lift " << r.lift << " (forces.lift)\n";
  if (r.magnus != "none") os << "magnus " << r.magnus << " (forces.magnus; spin relaxed by the gas torque)\n";
  std::snprintf(line, sizeof line, "backend %s x %d   %.3g particle-steps/s   %.2f s wall   %llu B/particle%s\n",
                r.backend.c_str(), r.threads, r.particle_steps_per_second, r.wall_seconds,
                (unsigned long long)r.bytes_per_particle, r.rotation ? "   (spin tracked)" : "");
  os << line;
  if (r.ranks > 1) {
    std::snprintf(line, sizeof line, "%d ranks: %lld to %lld particles each (imbalance %.3f), %.3g B sent per step\n", r.ranks,
                  (long long)r.rank_particles_min, (long long)r.rank_particles_max, r.rank_imbalance, r.rank_bytes_per_step);
    os << line;
    const GasReport& g = r.gas_report;
    if (g.slab_cells_max > 0) {
      std::snprintf(line, sizeof line, "lattice spin-up on %d z slabs: %lld to %lld cells each, %.3g B sent per lattice step\n",
                    r.ranks, (long long)g.slab_cells_min, (long long)g.slab_cells_max, g.slab_bytes_per_step);
      os << line;
    }
  }
  if (r.sort_seconds > 0) {
    std::snprintf(line, sizeof line, "particle sorts by gas cell: %.2f s of the wall time (%.1f %%)\n", r.sort_seconds,
                  100.0 * r.sort_seconds / r.wall_seconds);
    os << line;
  }
  os << "\n";
  const GasReport& g = r.gas_report;
  if (g.lattice) {
    std::snprintf(line, sizeof line,
                  // u_lb is what lattice.mach_limit bounds; the Mach number u/c_s is 1.73 times it, so
                  // the two are printed under their own names.
                  "gas: lattice %dx%dx%d (dx %.3g m, dt %.3g s, %d per particle step), %s%s, tau %.6f, "
                  "inlet u_lb %.3g (lattice.mach_limit %.3g; Mach u/c_s %.3g), nozzle Re %.3g\n"
                  "     spin-up %lld steps%s in %.1f s (%.3g MLUPS)%s%s\n",
                  g.nx, g.ny, g.nz, g.dx, g.dt, g.substeps, g.coupling.c_str(),
                  g.collision == "trt" ? "" : (", " + g.collision + " collision").c_str(), g.tau, g.u_lb, g.mach_limit, g.mach,
                  g.reynolds,
                  (long long)g.spinup_steps, g.converged ? " (steady)" : "", g.spinup_seconds, g.mlups,
                  g.average_steps > 0 ? ", then averaged" : "",
                  g.field_from.empty() ? "" : (", field from " + g.field_from).c_str());
    os << line << average_text(g.average);
    std::snprintf(line, sizeof line,
                  "     inflow: nozzle %.4g m^3/s (specified %.4g, velocity x %.4f), distributor %.4g m^3/s "
                  "(specified %.4g, x %.4f)\n\n",
                  g.nozzle_flow_delivered, g.nozzle_flow_specified, g.nozzle_scale, g.distributor_flow_delivered,
                  g.distributor_flow_specified, g.distributor_scale);
    os << line;
  } else {
    os << "gas: " << r.gas << " field\n\n";
  }
  std::snprintf(line, sizeof line, "vertical particle velocity (after %.3g s warm-up, %lld samples), and the gas's\n",
                r.warmup, (long long)r.samples);
  os << line;
  std::snprintf(line, sizeof line, "  %-12s %8s %10s %10s %9s %10s %7s %7s %10s\n", "zone", "share", "mean v_z", "median",
                "std", "impacts", "e_n", "e_t", "gas u_z");
  os << line;
  for (int z = 0; z < num_zones; ++z) {
    const ZoneResult& zr = r.zones[z];
    // A zone no particle was sampled in has no velocity statistics, one without impacts no mean
    // coefficients: a dash, where 0.000 would read as a measured value.
    const bool sampled = zr.samples > 0, hit = zr.impacts > 0;
    std::snprintf(line, sizeof line, "  %-12s %7.1f%% %s %s %s %10lld %s %s %+10.4f\n", zone_name(z), 100.0 * zr.fraction,
                  sampled ? formatted("%+10.4f", zr.mean_vz).c_str() : dash(10).c_str(),
                  sampled ? aligned_right(median_text(zr.median_vz, zr.median_vz_open, "%+.4f"), 10).c_str() : dash(10).c_str(),
                  sampled ? formatted("%9.4f", zr.std_vz).c_str() : dash(9).c_str(), (long long)zr.impacts,
                  hit ? formatted("%7.3f", zr.mean_e_n).c_str() : dash(7).c_str(),
                  hit ? formatted("%7.3f", zr.mean_e_t).c_str() : dash(7).c_str(), g.zone_uz[z]);
    os << line;
  }
  os << "  (velocities in m/s; gas u_z: mean over the zone's gas volume; e_n, e_t: mean coefficients applied at the\n"
        "   impacts in the zone)\n\n";
  std::snprintf(line, sizeof line, "wall impacts (after the warm-up; %lld more in it)\n", (long long)r.impacts_warmup);
  os << line;
  std::snprintf(line, sizeof line, "  %-12s %-17s %11s %10s %10s %9s %7s %7s\n", "wall", "model", "impacts", "per p per s",
                "|v_n| m/s", "angle deg", "e_n", "e_t");
  os << line;
  for (int w = 0; w < num_walls; ++w) {
    const WallResult& wr = r.walls_by_id[w];
    std::snprintf(line, sizeof line, "  %-12s %-17s %11lld %10.4g %10.4f %9.2f %7.3f %7.3f\n", wall_name(w), wr.model.c_str(),
                  (long long)wr.impacts, wr.impact_rate, wr.mean_impact_speed, wr.mean_angle_deg, wr.mean_e_n, wr.mean_e_t);
    os << line;
  }
  const CirculationResult& c = r.circulation;
  if (c.tracked) {
    std::snprintf(line, sizeof line, "\ncirculation through the draft tube (%.3g s measured)\n", c.measured_time);
    os << line;
    std::snprintf(line, sizeof line, "  circulation rate  %.4g particles/s  %.4g kg/s   (net up through the tube's bottom plane)\n",
                  c.circulation_per_s, c.circulation_kg_per_s);
    os << line;
    std::snprintf(line, sizeof line, "  top plane         %.4g up, %.4g down per s  (net %.4g/s; fountain fall-back is re-entrained)\n",
                  c.measured_time > 0 ? double(c.top_up) / c.measured_time : 0.0,
                  c.measured_time > 0 ? double(c.top_down) / c.measured_time : 0.0, c.top_net_per_s);
    os << line;
    if (c.cycle.count > 0)
      std::snprintf(line, sizeof line, "  completed cycles  mean %.4g s  median %s s  (%lld cycles; short ones only: biased low)\n",
                    c.cycle.mean, median_text(c.cycle.median, c.cycle.median_open, "%.4g").c_str(), (long long)c.cycle.count);
    else
      std::snprintf(line, sizeof line, "  completed cycles  none in %.3g s measured\n", c.measured_time);
    os << line;
    print_cycle_survival(c, os);
    if (c.residence.count > 0)
      std::snprintf(line, sizeof line, "  tube residence    mean %.4g s  median %.4g s  (%lld passes: %lld out the top, %lld back down)\n",
                    c.residence.mean, c.residence.median, (long long)c.residence.count, (long long)c.exits_top,
                    (long long)c.exits_bottom);
    else
      std::snprintf(line, sizeof line, "  tube residence    no pass through the tube in %.3g s measured\n", c.measured_time);
    os << line;
  }
  print_steady_state(r.steady, os);
  std::snprintf(line, sizeof line, "\nfates: %lld active, %lld error   particles inside walls: %lld   truncated particle-steps: %lld\n",
                (long long)r.active, (long long)r.errors, (long long)r.wall_violations, (long long)r.truncated_steps);
  os << line;
}

namespace {
// impacts per particle per measured second (after the warm-up), over all walls
double total_rate(const RunResult& r) {
  std::int64_t n = 0;
  for (const auto& w : r.walls_by_id) n += w.impacts;
  return r.measured_time > 0 ? double(n) / (double(r.particles) * r.measured_time) : 0.0;
}
}  // namespace

namespace {
// One zone's block of a compare row: mean, its 95 % interval, the difference from the first
// model with its verdict (model_difference.hpp), median, e_n, e_t.
std::string compare_zone_cells(const RunResult& r, const RunResult& first, bool is_first, int zone) {
  const ZoneResult& z = r.zones[std::size_t(zone)];
  const BatchMeans ci = zone_vz_interval(r.steady, zone);
  char hw[16], vs[16], cell[96];
  if (ci.valid) std::snprintf(hw, sizeof hw, "%6.4f", ci.half_width);
  else std::snprintf(hw, sizeof hw, "%6s", "n/a");
  if (is_first) {
    std::snprintf(vs, sizeof vs, "%9s", "ref");
  } else {
    const ModelDifference d = zone_vz_difference(r.steady, first.steady, zone);
    if (!d.d.valid) std::snprintf(vs, sizeof vs, "%9s", "n/a");
    else std::snprintf(vs, sizeof vs, "%+8.4f%c", d.d.mean, d.d.correlated ? '?' : d.significant() ? '*' : ' ');
  }
  std::snprintf(cell, sizeof cell, "%+7.3f %s %s %+7.3f %5.3f %5.3f", z.mean_vz, hw, vs, z.median_vz, z.mean_e_n,
                z.mean_e_t);
  return cell;
}
}  // namespace

std::string compare_table(const std::vector<std::string>& models, const std::vector<RunResult>& results) {
  std::ostringstream o;
  char line[400];
  std::snprintf(line, sizeof line, "\n%-17s | %-44s | %-44s | %11s |\n", "", "draft tube v_z", "annulus v_z", "impacts");
  o << line;
  std::snprintf(line, sizeof line, "%-17s | %7s %6s %9s %7s %5s %5s | %7s %6s %9s %7s %5s %5s | %11s | %9s\n", "wall model",
                "mean", "+-95%", "vs first", "median", "e_n", "e_t", "mean", "+-95%", "vs first", "median", "e_n", "e_t",
                "per p per s", "p-steps/s");
  o << line << std::string(146, '-') << "\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const RunResult& r = results[k];
    std::snprintf(line, sizeof line, "%-17s | %s | %s | %11.4g | %9.3g\n", models[k].c_str(),
                  compare_zone_cells(r, results[0], k == 0, zone_tube).c_str(),
                  compare_zone_cells(r, results[0], k == 0, zone_annulus).c_str(), total_rate(r),
                  r.particle_steps_per_second);
    o << line;
  }
  o << "(v_z in m/s. +-95%: the batch-means 95 % interval of the mean over the measured window. vs first: the mean\n"
       " minus the first model's, paired batch means over the same rows (same seed); * significant at 5 % (its\n"
       " interval excludes 0), ? its batch means are still correlated, so the verdict is not to be trusted: run\n"
       " longer; no mark: not significant. e_n, e_t: mean coefficients applied at impacts in the zone.)\n";
  return o.str();
}

std::string compare_csv(const std::vector<std::string>& models, const std::vector<RunResult>& results) {
  std::ostringstream o;
  o << "wall_model,tube_mean_vz_m_per_s,tube_median_vz_m_per_s,tube_std_vz_m_per_s,tube_mean_e_n,tube_mean_e_t,"
       "annulus_mean_vz_m_per_s,annulus_median_vz_m_per_s,annulus_std_vz_m_per_s,annulus_mean_e_n,annulus_mean_e_t,"
       "impacts_per_particle_per_s,particle_steps_per_s";
  for (const char* z : {"tube", "annulus"})
    o << "," << z << "_mean_vz_ci95_m_per_s," << z << "_mean_vz_batches," << z << "_diff_vs_first_m_per_s," << z
      << "_diff_ci95_m_per_s," << z << "_diff_significant," << z << "_diff_correlated";
  o << "\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const RunResult& r = results[k];
    const ZoneResult& t = r.zones[zone_tube];
    const ZoneResult& a = r.zones[zone_annulus];
    o << models[k] << "," << num(t.mean_vz) << "," << num(t.median_vz) << "," << num(t.std_vz) << "," << num(t.mean_e_n) << ","
      << num(t.mean_e_t) << "," << num(a.mean_vz) << "," << num(a.median_vz) << "," << num(a.std_vz) << "," << num(a.mean_e_n)
      << "," << num(a.mean_e_t) << "," << num(total_rate(r)) << "," << num(r.particle_steps_per_second);
    for (int z : {int(zone_tube), int(zone_annulus)}) {
      const BatchMeans ci = zone_vz_interval(r.steady, z);
      o << "," << (ci.valid ? num(ci.half_width) : "") << "," << ci.batches;
      const ModelDifference d = zone_vz_difference(r.steady, results[0].steady, z);
      if (k == 0 || !d.d.valid) o << ",,,,";   // the reference row, or no interval (too short, unpaired)
      else o << "," << num(d.d.mean) << "," << num(d.d.half_width) << "," << int(d.significant()) << "," << int(d.d.correlated);
    }
    o << "\n";
  }
  return o.str();
}

void prepare_output_dir(const std::string& dir) {
  if (dir.empty()) throw IoError("no output folder given (output.dir, --out)");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create the output folder: " + ec.message());
  const std::string probe = dir + "/.spoutflow-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw IoError(dir + ": the output folder is not writable: " + std::strerror(errno));
  }
  std::remove(probe.c_str());
  // temporary files of killed runs (write_file_atomic, H5Out), here and in snapshots/
  for (const std::string& d : {dir, dir + "/snapshots"})
    for (const std::string& f : remove_stale_temporaries(d))
      std::fprintf(stderr, "spoutflow: removed %s, left by a run that was killed while writing\n", f.c_str());
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = temporary_name(path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(tmp + ": cannot open for writing: " + std::strerror(errno));
    f << text;
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw IoError(path + ": write failed: " + std::strerror(errno));
    }
  }
  replace_durably(tmp, path);
}

}  // namespace spoutflow
