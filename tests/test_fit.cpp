// test_fit.cpp: the fit's search (src/fit/calibration.hpp) on responses whose answer is known in
// closed form (affine: weighted least squares by hand; nonlinear: a root; noisy targets: the
// coverage of the stated interval), and the fit's command-line pieces (src/fit/fit_problem.hpp):
// targets, free parameters, profiles, what a run gives for a profile point, the fitted scene.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "calibration.hpp"
#include "fit_problem.hpp"
#include "scene.hpp"
#include "spout_bed.hpp"

using namespace spoutflow;

namespace {

// An evaluator from a function of p: the model values, with standard error se for every target.
FitEvaluator model_of(std::function<std::vector<double>(const std::vector<double>&)> m, double se = 0.0, int* calls = nullptr) {
  return [m, se, calls](const std::vector<std::vector<double>>& points, const std::string&) {
    std::vector<FitEvaluation> out;
    for (const auto& p : points) {
      FitEvaluation e;
      e.model = m(p);
      e.model_se.assign(e.model.size(), se);
      out.push_back(e);
      if (calls) ++*calls;
    }
    return out;
  };
}

std::string refusal_of(const std::vector<FitTarget>& t, const std::vector<FreeParameter>& f, int& calls) {
  try {
    (void)fit(t, f, model_of([](const std::vector<double>& p) { return p; }, 0.0, &calls));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string scene_refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("fit: an affine response over three targets gives the weighted least-squares answer and covariance", "[fit]") {
  // m(p) = b + A p, targets y with sigmas s that no p reproduces exactly: the answer solves the
  // normal equations (A^T W A) p = A^T W (y - b), W = diag(1/s^2), worked here by Cramer's rule.
  const double a[3][2] = {{-1.2, 0.3}, {0.4, -0.9}, {0.5, 0.5}}, b[3] = {0.6, -0.2, 0.1};
  const double y[3] = {-0.05, -0.55, 0.62}, s[3] = {0.02, 0.05, 0.04};
  std::vector<FitTarget> targets;
  for (int i = 0; i < 3; ++i) targets.push_back({"t" + std::to_string(i), y[i], s[i]});
  const std::vector<FreeParameter> free{{{"p0"}, 0.0, 1.0}, {{"p1"}, 0.0, 1.0}};
  const FitResult r = fit(targets, free, model_of([&](const std::vector<double>& p) {
    std::vector<double> m(3);
    for (int i = 0; i < 3; ++i) m[std::size_t(i)] = b[i] + a[i][0] * p[0] + a[i][1] * p[1];
    return m;
  }));
  double n00 = 0, n01 = 0, n11 = 0, g0 = 0, g1 = 0;
  for (int i = 0; i < 3; ++i) {
    const double w = 1.0 / (s[i] * s[i]);
    n00 += w * a[i][0] * a[i][0];
    n01 += w * a[i][0] * a[i][1];
    n11 += w * a[i][1] * a[i][1];
    g0 += w * a[i][0] * (y[i] - b[i]);
    g1 += w * a[i][1] * (y[i] - b[i]);
  }
  const double det = n00 * n11 - n01 * n01;
  const double p0 = (g0 * n11 - g1 * n01) / det, p1 = (n00 * g1 - n01 * g0) / det;
  REQUIRE(p0 > 0.0);
  REQUIRE(p0 < 1.0);
  REQUIRE(p1 > 0.0);
  REQUIRE(p1 < 1.0);
  CHECK(r.best[0] == Approx(p0).margin(1e-9));
  CHECK(r.best[1] == Approx(p1).margin(1e-9));
  REQUIRE(r.covariance.size() == 4);
  CHECK(r.covariance[0] == Approx(n11 / det).epsilon(1e-9));
  CHECK(r.covariance[1] == Approx(-n01 / det).epsilon(1e-9));
  CHECK(r.covariance[3] == Approx(n00 / det).epsilon(1e-9));
  CHECK(r.std_error[1] == Approx(std::sqrt(n00 / det)).epsilon(1e-9));
  CHECK(r.sensitivity[2 * 2 + 1] == Approx(a[2][1]).epsilon(1e-9));
  CHECK(r.dof == 1);
  double chi2 = 0;
  for (int i = 0; i < 3; ++i) chi2 += std::pow((b[i] + a[i][0] * p0 + a[i][1] * p1 - y[i]) / s[i], 2);
  CHECK(r.chi2 == Approx(chi2).epsilon(1e-9));
  // The grid of 4 x 4, three refinements of 5 runs, the final run.
  CHECK(r.runs.size() == 16 + 3 * 5 + 1);
}

TEST_CASE("fit: a nonlinear response is refined to the value that reproduces the target", "[fit]") {
  // m(p) = exp(2p) - 1: the target m(0.37) +- 0.01; the standard error is sigma / m'(p).
  const double truth = 0.37, sigma = 0.01;
  const std::vector<FitTarget> targets{{"m", std::exp(2 * truth) - 1, sigma}};
  const FitResult r = fit(targets, {{{"p"}, 0.0, 1.0}},
                          model_of([](const std::vector<double>& p) { return std::vector<double>{std::exp(2 * p[0]) - 1}; }));
  CHECK(r.best[0] == Approx(truth).margin(1e-3));
  CHECK(r.std_error[0] == Approx(sigma / (2 * std::exp(2 * truth))).epsilon(0.02));
  CHECK(r.warnings.empty());
}

TEST_CASE("fit: the stated 95 % interval covers the true value in about 95 % of noisy targets", "[fit]") {
  // The target is the model's value at p* = 0.6 plus N(0, sigma) measurement noise; the run's own
  // standard error se adds to the variance of what the fit may explain: sd(p) = sqrt(sigma^2 +
  // se^2) / |slope|. Over 400 targets, the interval 1.96 std_error must cover p* in 92-98 % of
  // them (the binomial sd is 1.1 %): a standard error off by a factor 1.5 either way gives 79 % or 99.9 %.
  const double slope = -1.2, truth = 0.6, sigma = 0.02, se = 0.01;
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> noise(0.0, std::sqrt(sigma * sigma + se * se));
  int covered = 0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const std::vector<FitTarget> targets{{"annulus.mean_vz", 0.5 + slope * truth + noise(rng), sigma}};
    FitOptions o;
    o.refinements = 1;
    const FitResult r = fit(targets, {{{"walls.vessel.e_n"}, 0.0, 1.0}},
                            model_of([&](const std::vector<double>& p) { return std::vector<double>{0.5 + slope * p[0]}; }, se), o);
    REQUIRE(r.std_error[0] == Approx(std::sqrt(sigma * sigma + se * se) / -slope).epsilon(1e-9));
    if (std::fabs(r.best[0] - truth) <= 1.959963985 * r.std_error[0]) ++covered;
  }
  CHECK(covered >= int(0.92 * n));
  CHECK(covered <= int(0.98 * n));
}

TEST_CASE("fit: a parameter no target responds to is not determined, a bound value is flagged", "[fit]") {
  const std::vector<FitTarget> targets{{"a", 0.3, 0.01}, {"b", 0.6, 0.01}};
  const FitResult r = fit(targets, {{{"p0"}, 0.0, 1.0}, {{"p1"}, 0.0, 1.0}}, model_of([](const std::vector<double>& p) {
    return std::vector<double>{p[0], 2 * p[0]};
  }));
  CHECK(r.best[0] == Approx(0.3).margin(1e-9));
  CHECK(std::isfinite(r.std_error[0]));
  CHECK_FALSE(std::isfinite(r.std_error[1]));
  bool said = false;
  for (const auto& w : r.warnings) said = said || w.find("p1: no target responds") != std::string::npos;
  CHECK(said);
  // m = p, target 1.4 in [0, 1]: the best value is the bound 1, flagged.
  const FitResult edge = fit({{"m", 1.4, 0.01}}, {{{"p"}, 0.0, 1.0}},
                             model_of([](const std::vector<double>& p) { return p; }));
  CHECK(edge.best[0] == 1.0);
  CHECK(edge.at_bound[0]);
}

TEST_CASE("fit: refuses no target, fewer targets than parameters, empty bounds and too large a grid before it runs", "[fit]") {
  int calls = 0;
  const FreeParameter p{{"p"}, 0.0, 1.0};
  CHECK_THAT(refusal_of({}, {p}, calls), Catch::Contains("no target"));
  CHECK_THAT(refusal_of({{"m", 0.5, 0.1}}, {p, p}, calls), Catch::Contains("2 free parameters but 1 targets"));
  CHECK_THAT(refusal_of({{"m", 0.5, 0.1}}, {{{"p"}, 1.0, 1.0}}, calls), Catch::Contains("--free p: LO must be below HI"));
  CHECK_THAT(refusal_of({{"m", 0.5, 0.0}}, {p}, calls), Catch::Contains("target m: needs a finite value and a sigma > 0"));
  // 3 points per parameter over 7 parameters: 2187 runs.
  CHECK_THAT(refusal_of(std::vector<FitTarget>(7, {"m", 0.5, 0.1}), std::vector<FreeParameter>(7, p), calls),
             Catch::Contains("at most 1000 runs"));
  CHECK(calls == 0);
}

TEST_CASE("fit targets and free parameters from the command line, with the messages for bad ones", "[fit]") {
  const FitQuantity q = parse_fit_target("annulus.mean_vz=-0.26+-0.02");
  CHECK(q.zone == zone_annulus);
  CHECK(q.kind == FitQuantity::mean_vz);
  CHECK(q.target.value == -0.26);
  CHECK(q.target.sigma == 0.02);
  CHECK(q.target.name == "annulus.mean_vz");
  const FitQuantity t = parse_fit_target("tube.median_vz=1.5\xC2\xB1" "0.1");
  CHECK(t.zone == zone_tube);
  CHECK(t.kind == FitQuantity::median_vz);
  CHECK(t.target.sigma == 0.1);
  CHECK_THAT(scene_refusal([] { parse_fit_target("bed.mean_vz=1+-0.1"); }), Catch::Contains("zone 'bed': one of draft_tube, annulus"));
  CHECK_THAT(scene_refusal([] { parse_fit_target("annulus.vz=1+-0.1"); }), Catch::Contains("quantity 'vz'"));
  CHECK_THAT(scene_refusal([] { parse_fit_target("annulus.mean_vz=-0.2+-0"); }), Catch::Contains("SIGMA > 0"));

  const FreeParameter e = parse_free_parameter("walls.vessel.e_n");
  CHECK(e.lo == 0.0);
  CHECK(e.hi == 1.0);
  const FreeParameter g = parse_free_parameter("walls.tube_inner.e_n,walls.tube_outer.e_n=0.3:0.9");
  CHECK(g.keys == std::vector<std::string>{"walls.tube_inner.e_n", "walls.tube_outer.e_n"});
  CHECK(g.lo == 0.3);
  CHECK(g.hi == 0.9);
  CHECK(fit_settings({e, g}, {0.5, 0.625}) ==
        std::vector<std::string>{"walls.vessel.e_n=0.5", "walls.tube_inner.e_n=0.625", "walls.tube_outer.e_n=0.625"});
  CHECK_THAT(scene_refusal([] { parse_free_parameter("walls.vessel.power_a"); }),
             Catch::Contains("walls.vessel.power_a has no closed range to search by default: give --free walls.vessel.power_a=LO:HI"));
  CHECK_THAT(scene_refusal([] { parse_free_parameter("walls.vessel.e_n=0.9:0.3"); }), Catch::Contains("LO < HI"));
}

TEST_CASE("a measured profile is read as targets and compared with the run's profile between bin centres", "[fit]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "spoutflow-test-fit-profile";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "annulus.csv").string();
  std::ofstream(file) << "sigma_m_per_s, z_m, mean_vz_m_per_s\n# measured\n0.02, 0.15, -0.3\n0.05, 0.05, -0.1\n";
  const std::vector<FitQuantity> qs = read_fit_profile("annulus=" + file);
  REQUIRE(qs.size() == 2);
  CHECK(qs[0].z == 0.15);
  CHECK(qs[0].target.value == -0.3);
  CHECK(qs[0].target.sigma == 0.02);
  CHECK(qs[1].target.name == "annulus.vz@0.05");
  CHECK(qs[1].where == file + ":4");
  std::ofstream(file) << "z_m,mean_vz_m_per_s,sigma_m_per_s\n0.1,-0.2,0.01\n0.2,x,0.01\n";
  CHECK_THAT(scene_refusal([&] { read_fit_profile("annulus=" + file); }), Catch::Contains(file + ":3: needs numbers"));
  CHECK_THAT(scene_refusal([&] { read_fit_profile("gap=" + file); }), Catch::Contains("ZONE draft_tube or annulus"));

  // Four bins over z 0..0.4 (centres 0.05 ... 0.35); the annulus' second bin is empty.
  RunResult run;
  ProfileResult& p = run.profiles;
  p.sampled = true;
  p.z0 = 0.0;
  p.z1 = 0.4;
  p.height_bins = 4;
  p.height_count = {1, 1, 1, 1, 5, 0, 5, 5};
  p.height_mean_vz = {9, 9, 9, 9, -0.1, 0.0, -0.5, -0.7};
  run.zones[zone_annulus].mean_vz = -0.9;   // not the profile's value: a profile point must not read it
  FitQuantity at = parse_fit_target("annulus.mean_vz=-0.3+-0.02");
  at.kind = FitQuantity::profile_vz;
  at.z = 0.2;
  at.where = "f.csv:2";
  const FitQuantity mean = parse_fit_target("annulus.mean_vz=-0.9+-0.1");
  const FitEvaluation e = observe_fit_targets(run, {at, mean});
  CHECK(e.model[0] == Approx(-0.1 + (-0.5 + 0.1) * (0.2 - 0.05) / (0.25 - 0.05)).epsilon(1e-12));
  CHECK(e.model[1] == -0.9);
  CHECK(e.model_se[1] == 0.0);   // no time series: no interval
  at.z = 0.45;
  CHECK_THAT(scene_refusal([&] { observe_fit_targets(run, {at}); }), Catch::Contains("f.csv:2: z = 0.45 m: the run's annulus profile covers z 0 to 0.4 m"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the fitted scene extends the fitted one and sets the command line's keys, then the fitted values", "[fit]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "spoutflow-test-fit-scene";
  std::filesystem::create_directories(dir / "out" / "fit");
  const std::string base = (dir / "base.toml").string();
  std::ofstream(base) << "[walls.default]\nmodel = \"fixed\"\ne_n = 0.8\n[walls.vessel]\ne_n = 0.9\n";
  FitResult r;
  r.best = {0.625};
  r.std_error = {0.01};
  r.chi2 = 0.5;
  const std::string fitted = (dir / "out" / "fit" / "fitted.toml").string();
  const std::string text = fitted_scene_text(base, fitted, {"walls.vessel.e_t=0.4", "walls.vessel.e_n=0.7", "walls.default.model=fixed"},
                                             {{{"walls.vessel.e_n"}, 0.0, 1.0}}, r, "runs with -n 100");
  CHECK_THAT(text, Catch::Contains("extends = \"../../base.toml\""));
  CHECK_THAT(text, Catch::Contains("walls.vessel.e_n = 0.625 +- 0.0196"));
  std::ofstream(fitted) << text;
  const Scene s = load_scene(fitted);
  CHECK(s.walls[wall_vessel].e_n == 0.625);
  CHECK(s.walls[wall_vessel].e_t == 0.4);
  CHECK(s.walls[wall_distributor].e_n == 0.8);
  std::filesystem::remove_all(dir);
}

TEST_CASE("a zone mean's standard error is its batch-means half-width over t(0.975, b - 1)", "[fit]") {
  // Ten measured rows of 100 annulus samples each, row means x_k: ten batches of one row, so the
  // standard error of the mean is sd(x) / sqrt(10), worked here without the batch-means code.
  const double x[10] = {-0.20, -0.30, -0.25, -0.35, -0.20, -0.30, -0.28, -0.22, -0.31, -0.27};
  RunResult run;
  SteadyStateResult& st = run.steady;
  st.row_interval = 0.1;
  st.window_start = 0.0;
  st.complete_rows = 10;
  double mean = 0.0;
  for (int k = 0; k < 10; ++k) {
    SeriesRow row;
    row.t0 = 0.1 * k;
    row.t1 = 0.1 * (k + 1);
    row.count[zone_annulus] = 100;
    row.vz_sum[zone_annulus] = 100 * x[k];
    st.rows.push_back(row);
    mean += x[k] / 10;
  }
  double ss = 0.0;
  for (const double v : x) ss += (v - mean) * (v - mean);
  const FitEvaluation e = observe_fit_targets(run, {parse_fit_target("annulus.mean_vz=-0.3+-0.02")});
  CHECK(e.model_se[0] == Approx(std::sqrt(ss / 9.0) / std::sqrt(10.0)).epsilon(1e-9));
  CHECK(e.correlated == 0);   // alternating row means: no positive lag-1 correlation
}

TEST_CASE("fit: runs whose standard errors come from correlated batch means are reported", "[fit]") {
  const FitEvaluator correlated = [](const std::vector<std::vector<double>>& points, const std::string&) {
    std::vector<FitEvaluation> out(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      out[k].model = {points[k][0]};
      out[k].model_se = {0.01};
      out[k].correlated = points[k][0] == 0.0 ? 1 : 0;   // the grid's first run only (the answer is 0.4)
    }
    return out;
  };
  const FitResult r = fit({{"m", 0.4, 0.01}}, {{{"p"}, 0.0, 1.0}}, correlated);
  bool said = false;
  for (const auto& w : r.warnings) said = said || w.find("1 of " + std::to_string(r.runs.size()) + " runs have a zone mean") == 0;
  CHECK(said);
}
