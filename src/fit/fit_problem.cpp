// fit_problem.cpp: parsing the fit's targets and free parameters, observing them in a run, and
// the fit's files (fit_problem.hpp).
#include "fit_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "json_text.hpp"
#include "model_difference.hpp"
#include "scene.hpp"
#include "scene_settings.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

namespace {

using json::num;
using json::quoted;
using json::read_number;
using json::shortest;

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// "draft_tube" (or "tube"), "annulus", "gap", "fountain" as a Zone; -1 for anything else.
int zone_of(const std::string& name) {
  if (name == "tube") return zone_tube;
  for (int z = 0; z < num_zones; ++z)
    if (name == zone_name(z)) return z;
  return -1;
}

std::string zone_list() {
  std::string out;
  for (int z = 0; z < num_zones; ++z) out += (z ? ", " : "") + std::string(zone_name(z));
  return out;
}

// VALUE+-SIGMA or VALUE±SIGMA.
bool split_value_sigma(const std::string& text, double& value, double& sigma) {
  for (const std::string sep : {"+-", "\xC2\xB1"}) {
    const std::size_t at = text.find(sep);
    if (at != std::string::npos)
      return read_number(text.substr(0, at), value) && read_number(text.substr(at + sep.size()), sigma);
  }
  return false;
}

// The closed range [lo, hi] of a key as `spoutflow keys` states it (">= 0 and <= 1"); false for
// an open or one-sided range.
bool closed_range(const std::string& key, double& lo, double& hi) {
  const std::size_t dot = key.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string table = key.substr(0, dot), name = key.substr(dot + 1);
  for (const bool fallback : {false, true})
    for (const SceneKeyDoc& d : scene_key_docs()) {
      const bool here = fallback ? (table.rfind("walls.", 0) == 0 && d.table == "walls.default") : d.table == table;
      if (!here || d.key != name) continue;
      return std::sscanf(d.range.c_str(), ">= %lf and <= %lf", &lo, &hi) == 2;
    }
  return false;
}

// The run's profile v_z of `zone` at height z: linear between the centres of the bins with
// samples, the end bins' values out to the profile's ends.
bool profile_at(const ProfileResult& p, int zone, double z, double& vz) {
  if (!p.sampled || p.height_bins <= 0 || z < p.z0 || z > p.z1) return false;
  const std::size_t row = std::size_t(zone == zone_tube ? 0 : 1) * std::size_t(p.height_bins);
  const double dz = (p.z1 - p.z0) / p.height_bins;
  double z_lo = 0, v_lo = 0, z_hi = 0, v_hi = 0;
  bool lo = false, hi = false;
  for (int b = 0; b < p.height_bins; ++b) {
    if (p.height_count[row + std::size_t(b)] == 0) continue;
    const double zc = p.z0 + (b + 0.5) * dz, v = p.height_mean_vz[row + std::size_t(b)];
    if (zc <= z) { lo = true; z_lo = zc; v_lo = v; }
    if (zc >= z && !hi) { hi = true; z_hi = zc; v_hi = v; }
  }
  if (!lo && !hi) return false;
  if (!lo || !hi || z_hi == z_lo) vz = lo ? v_lo : v_hi;
  else vz = v_lo + (v_hi - v_lo) * (z - z_lo) / (z_hi - z_lo);
  return true;
}

// A 95 % half-width for tables and comments: 1.96 standard errors, 3 digits.
std::string ci95_text(double std_error) {
  if (!std::isfinite(std_error)) return "(not determined)";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", 1.959963985 * std_error);
  return buf;
}

}  // namespace

FitQuantity parse_fit_target(const std::string& arg) {
  const std::string said = "--target " + arg;
  const std::size_t eq = arg.find('='), dot = arg.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw SceneError(said + ": must be ZONE.QUANTITY=VALUE+-SIGMA (e.g. annulus.mean_vz=-0.26+-0.02, m/s)");
  FitQuantity q;
  q.where = said;
  q.zone = zone_of(arg.substr(0, dot));
  if (q.zone < 0) throw SceneError(said + ": zone '" + arg.substr(0, dot) + "': one of " + zone_list());
  const std::string what = arg.substr(dot + 1, eq - dot - 1);
  if (what == "mean_vz") q.kind = FitQuantity::mean_vz;
  else if (what == "median_vz") q.kind = FitQuantity::median_vz;
  else if (what == "std_vz") q.kind = FitQuantity::std_vz;
  else throw SceneError(said + ": quantity '" + what + "': one of mean_vz, median_vz, std_vz (m/s)");
  if (!split_value_sigma(arg.substr(eq + 1), q.target.value, q.target.sigma) || !(q.target.sigma > 0.0))
    throw SceneError(said + ": '" + arg.substr(eq + 1) + "' must be VALUE+-SIGMA, two numbers, SIGMA > 0 (m/s)");
  q.target.name = std::string(zone_name(q.zone)) + "." + what;
  return q;
}

std::vector<FitQuantity> read_fit_profile(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  const int zone = eq == std::string::npos ? -1 : zone_of(arg.substr(0, eq));
  if (zone != zone_tube && zone != zone_annulus)
    throw SceneError("--profile " + arg + ": must be ZONE=FILE.csv, ZONE draft_tube or annulus");
  const std::string file = arg.substr(eq + 1);
  std::ifstream in(file);
  if (!in) throw SceneError("--profile " + arg + ": cannot read " + file);
  std::string line;
  std::vector<std::string> head;
  if (std::getline(in, line)) {
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) head.push_back(trim(c));
  }
  auto column = [&](const char* name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end())
      throw SceneError(file + ":1: the header needs the columns z_m, mean_vz_m_per_s and sigma_m_per_s (has: " + line + ")");
    return std::size_t(it - head.begin());
  };
  const std::size_t cz = column("z_m"), cv = column("mean_vz_m_per_s"), cs = column("sigma_m_per_s");
  std::vector<FitQuantity> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(trim(c));
    FitQuantity q;
    q.where = file + ":" + std::to_string(n);
    q.zone = zone;
    q.kind = FitQuantity::profile_vz;
    const std::size_t need = std::max({cz, cv, cs});
    if (cells.size() <= need || !read_number(cells[cz], q.z) || !read_number(cells[cv], q.target.value) ||
        !read_number(cells[cs], q.target.sigma) || !(q.target.sigma > 0.0))
      throw SceneError(q.where + ": needs numbers z_m, mean_vz_m_per_s and sigma_m_per_s > 0 (the line: " + line + ")");
    q.target.name = std::string(zone_name(zone)) + ".vz@" + shortest(q.z);
    out.push_back(q);
  }
  if (out.empty()) throw SceneError(file + ": no profile points after the header");
  return out;
}

FreeParameter parse_free_parameter(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  FreeParameter f;
  std::stringstream keys(arg.substr(0, eq));
  for (std::string k; std::getline(keys, k, ',');) {
    if (k.empty()) throw SceneError("--free " + arg + ": an empty key in the list");
    f.keys.push_back(k);
  }
  if (f.keys.empty()) throw SceneError("--free " + arg + ": must be KEY[,KEY...][=LO:HI]");
  if (eq != std::string::npos) {
    const std::string range = arg.substr(eq + 1);
    const std::size_t colon = range.find(':');
    if (colon == std::string::npos || !read_number(range.substr(0, colon), f.lo) ||
        !read_number(range.substr(colon + 1), f.hi) || !(f.lo < f.hi))
      throw SceneError("--free " + arg + ": '" + range + "' must be LO:HI, two numbers, LO < HI");
    return f;
  }
  for (std::size_t k = 0; k < f.keys.size(); ++k) {
    double lo = 0, hi = 0;
    if (!closed_range(f.keys[k], lo, hi))
      throw SceneError("--free " + arg + ": " + f.keys[k] + " has no closed range to search by default: give " +
                       "--free " + arg + "=LO:HI");
    if (k == 0 || lo > f.lo) f.lo = lo;   // a group: the range every key allows
    if (k == 0 || hi < f.hi) f.hi = hi;
  }
  if (!(f.lo < f.hi)) throw SceneError("--free " + arg + ": the keys' ranges do not overlap: give =LO:HI");
  return f;
}

std::vector<std::string> fit_settings(const std::vector<FreeParameter>& free, const std::vector<double>& p) {
  std::vector<std::string> out;
  for (std::size_t j = 0; j < free.size(); ++j)
    for (const std::string& k : free[j].keys) out.push_back(k + "=" + shortest(p[j]));
  return out;
}

FitEvaluation observe_fit_targets(const RunResult& run, const std::vector<FitQuantity>& quantities) {
  FitEvaluation e;
  for (const FitQuantity& q : quantities) {
    const ZoneResult& z = run.zones[std::size_t(q.zone)];
    double m = 0.0, se = 0.0;
    switch (q.kind) {
      case FitQuantity::mean_vz: {
        m = z.mean_vz;
        const BatchMeans ci = zone_vz_interval(run.steady, q.zone);
        if (ci.valid) se = ci.half_width / student_t975(ci.batches - 1);
        if (ci.valid && ci.correlated) ++e.correlated;
        break;
      }
      case FitQuantity::median_vz: m = z.median_vz; break;
      case FitQuantity::std_vz: m = z.std_vz; break;
      case FitQuantity::profile_vz:
        if (!profile_at(run.profiles, q.zone, q.z, m))
          throw SceneError(q.where + ": z = " + shortest(q.z) + " m: the run's " + zone_name(q.zone) + " profile covers z " +
                           shortest(run.profiles.z0) + " to " + shortest(run.profiles.z1) +
                           " m, and needs samples there (statistics.profiles)");
        break;
    }
    e.model.push_back(m);
    e.model_se.push_back(se);
  }
  return e;
}

std::string fit_csv(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                    const FitResult& r, const std::vector<std::string>& folders) {
  std::ostringstream o;
  o << "run,stage,folder";
  for (const FreeParameter& f : free) o << "," << (f.keys.size() > 1 ? quoted(f.name()) : f.name());
  o << ",chi2";
  for (const FitQuantity& q : quantities) o << "," << q.target.name << "," << q.target.name << "_se";
  o << "\n";
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const FitEvaluation& e = r.runs[k];
    o << k << "," << e.stage << "," << folders[k];
    for (const double v : e.p) o << "," << num(v);
    o << "," << num(e.chi2);
    for (std::size_t i = 0; i < quantities.size(); ++i) o << "," << num(e.model[i]) << "," << num(e.model_se[i]);
    o << "\n";
  }
  return o.str();
}

std::string fit_json(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                     const FitResult& r, const std::vector<std::string>& folders) {
  const std::size_t d = free.size();
  const FitEvaluation& best = r.runs[r.best_run];
  std::ostringstream o;
  o << "{\n  \"best_run\": " << r.best_run << ", \"best_folder\": " << quoted(folders[r.best_run]) << ", \"runs\": "
    << r.runs.size() << ",\n  \"chi2\": " << num(r.chi2) << ", \"dof\": " << r.dof << ",\n  \"parameters\": [";
  for (std::size_t j = 0; j < d; ++j) {
    const double se = j < r.std_error.size() ? r.std_error[j] : INFINITY;
    o << (j ? "," : "") << "\n    {\"keys\": [";
    for (std::size_t k = 0; k < free[j].keys.size(); ++k) o << (k ? ", " : "") << quoted(free[j].keys[k]);
    o << "], \"lo\": " << num(free[j].lo) << ", \"hi\": " << num(free[j].hi) << ", \"value\": " << shortest(r.best[j])
      << ", \"std_error\": " << (std::isfinite(se) ? num(se) : "null") << ", \"ci95\": "
      << (std::isfinite(se) ? num(1.959963985 * se) : "null")
      << ", \"at_bound\": " << (j < r.at_bound.size() && r.at_bound[j] ? "true" : "false") << "}";
  }
  o << "\n  ],\n  \"covariance\": [";
  for (std::size_t k = 0; k < r.covariance.size(); ++k)
    o << (k ? ", " : "") << (std::isfinite(r.covariance[k]) ? num(r.covariance[k]) : "null");
  o << "],\n  \"targets\": [";
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    const FitTarget& t = quantities[i].target;
    o << (i ? "," : "") << "\n    {\"name\": " << quoted(t.name) << ", \"value\": " << num(t.value) << ", \"sigma\": "
      << num(t.sigma) << ", \"model\": " << num(best.model[i]) << ", \"model_se\": " << num(best.model_se[i])
      << ", \"residual\": " << num(best.model[i] - t.value) << ", \"sensitivity\": [";
    for (std::size_t j = 0; j < d && !r.sensitivity.empty(); ++j) o << (j ? ", " : "") << num(r.sensitivity[i * d + j]);
    o << "]}";
  }
  o << "\n  ],\n  \"warnings\": [";
  for (std::size_t k = 0; k < r.warnings.size(); ++k) o << (k ? ", " : "") << quoted(r.warnings[k]);
  o << "]\n}\n";
  return o.str();
}

std::string fit_table(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                      const FitResult& r) {
  std::ostringstream o;
  char cell[400];
  std::vector<int> width;   // each parameter's column: as wide as its name (at least 10)
  o << "\n run  stage      ";
  for (const FreeParameter& f : free) {
    width.push_back(std::max(10, int(f.name().size())));
    std::snprintf(cell, sizeof cell, " %*s", width.back(), f.name().c_str());
    o << cell;
  }
  o << "        chi^2\n";
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    std::snprintf(cell, sizeof cell, " %3zu%s %-10s", k, k == r.best_run ? "*" : " ", r.runs[k].stage.c_str());
    o << cell;
    for (std::size_t j = 0; j < free.size(); ++j) {
      std::snprintf(cell, sizeof cell, " %*.6g", width[j], r.runs[k].p[j]);
      o << cell;
    }
    std::snprintf(cell, sizeof cell, " %12.4g\n", r.runs[k].chi2);
    o << cell;
  }
  o << "\nfitted (run " << r.best_run << "; +-95 %: 1.96 standard errors of the linearised least squares):\n";
  for (std::size_t j = 0; j < free.size(); ++j) {
    const double se = r.std_error[j];
    std::snprintf(cell, sizeof cell, "  %-40s = %.6g +- %s%s\n", free[j].name().c_str(), r.best[j],
                  ci95_text(se).c_str(),
                  j < r.at_bound.size() && r.at_bound[j] ? "  (on a bound)" : "");
    o << cell;
  }
  std::snprintf(cell, sizeof cell, "\n  %-28s %9s %7s  %9s %6s  %9s %5s\n", "target", "measured", "sigma", "model", "se",
                "residual", "pull");
  o << cell;
  const FitEvaluation& best = r.runs[r.best_run];
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    const FitTarget& t = quantities[i].target;
    const double res = best.model[i] - t.value;
    const double pull = res / std::sqrt(t.sigma * t.sigma + best.model_se[i] * best.model_se[i]);
    std::snprintf(cell, sizeof cell, "  %-28s %+9.4f %7.4f  %+9.4f %6.4f  %+9.4f %+5.2f\n", t.name.c_str(), t.value,
                  t.sigma, best.model[i], best.model_se[i], res, pull);
    o << cell;
  }
  std::snprintf(cell, sizeof cell, "  chi^2 = %.4g for %d degrees of freedom (targets - free parameters)\n", r.chi2, r.dof);
  o << cell << "(m/s; pull: residual / sqrt(sigma^2 + se^2))\n";
  for (const std::string& w : r.warnings) o << "warning: " << w << "\n";
  return o.str();
}

std::string fitted_scene_text(const std::string& scene_file, const std::string& fitted_path,
                              const std::vector<std::string>& settings, const std::vector<FreeParameter>& free,
                              const FitResult& r, const std::string& how) {
  namespace fs = std::filesystem;
  const fs::path from = fs::absolute(fs::path(fitted_path)).parent_path();
  const std::string base = fs::absolute(fs::path(scene_file)).lexically_normal().lexically_relative(from).generic_string();
  // A key set twice in TOML is an error: the last setting of a key wins, the fitted values last.
  std::map<std::string, std::string> line;
  std::vector<std::string> order;
  auto put = [&](const std::string& setting) {
    const std::string key = setting.substr(0, setting.find('='));
    if (!line.count(key)) order.push_back(key);
    line[key] = setting_toml(setting);
  };
  for (const std::string& s : settings) put(s);
  for (const std::string& s : fit_settings(free, r.best)) put(s);
  std::ostringstream o;
  o << "# Written by `spoutflow fit`: the scene " << scene_file << " with the values that best reproduce\n"
    << "# the targets (chi^2 = " << num(r.chi2) << ", " << r.dof << " degrees of freedom; " << how << ").\n"
    << "# Fitted, +- 95 %:\n";
  for (std::size_t j = 0; j < free.size(); ++j)
    o << "#   " << free[j].name() << " = " << shortest(r.best[j]) << " +- "
      << ci95_text(r.std_error[j]) << "\n";
  o << "extends = " << quoted(base) << "\n\n";
  for (const std::string& k : order) o << line[k] << "\n";
  return o.str();
}

}  // namespace spoutflow
