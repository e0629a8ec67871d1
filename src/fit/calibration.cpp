// calibration.cpp: the grid, the response surfaces and the Gauss-Newton refinements of
// calibration.hpp, with Eigen's QR and eigen decompositions.
#include "calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace spoutflow {

std::string FreeParameter::name() const {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ",") + k;
  return out;
}

namespace {
// Each target's variance: its own sigma^2 and the run's standard error squared.
std::vector<double> variances(const std::vector<FitTarget>& targets, const FitEvaluation& e) {
  std::vector<double> v(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) v[i] = targets[i].sigma * targets[i].sigma + e.model_se[i] * e.model_se[i];
  return v;
}
}  // namespace

double fit_chi2(const std::vector<FitTarget>& targets, const FitEvaluation& e) {
  const std::vector<double> v = variances(targets, e);
  double chi2 = 0.0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const double r = e.model[i] - targets[i].value;
    chi2 += r * r / v[i];
  }
  return chi2;
}

ResponseSurface regress_response(const std::vector<FitEvaluation>& runs, const std::vector<double>& centre,
                                 std::size_t targets) {
  const std::size_t d = centre.size(), m = runs.size();
  ResponseSurface s;
  if (m < d + 1) return s;
  Eigen::MatrixXd x(m, d + 1), y(m, targets);
  for (std::size_t r = 0; r < m; ++r) {
    x(r, 0) = 1.0;
    for (std::size_t j = 0; j < d; ++j) x(r, j + 1) = runs[r].p[j] - centre[j];
    for (std::size_t i = 0; i < targets; ++i) y(r, i) = runs[r].model[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x);
  if (qr.rank() < Eigen::Index(d + 1)) return s;
  const Eigen::MatrixXd beta = qr.solve(y);   // (d + 1) x targets
  s.ok = true;
  s.intercept.resize(targets);
  s.jacobian.resize(targets * d);
  for (std::size_t i = 0; i < targets; ++i) {
    s.intercept[i] = beta(0, Eigen::Index(i));
    for (std::size_t j = 0; j < d; ++j) s.jacobian[i * d + j] = beta(Eigen::Index(j + 1), Eigen::Index(i));
  }
  return s;
}

GaussNewtonStep gauss_newton_step(const ResponseSurface& s, const std::vector<FitTarget>& targets,
                                  const std::vector<double>& variance, std::size_t d) {
  const std::size_t k = targets.size();
  // Whitened: a = W^1/2 J, b = W^1/2 (y - intercept); the step solves a delta = b in least squares.
  Eigen::MatrixXd a(k, d);
  Eigen::VectorXd b(k);
  for (std::size_t i = 0; i < k; ++i) {
    const double w = 1.0 / std::sqrt(variance[i]);
    for (std::size_t j = 0; j < d; ++j) a(Eigen::Index(i), Eigen::Index(j)) = w * s.jacobian[i * d + j];
    b(Eigen::Index(i)) = w * (targets[i].value - s.intercept[i]);
  }
  // N = a^T a: its eigenvectors of (relatively) zero eigenvalue are the directions no target
  // responds to; a parameter with a part in one of them is not determined.
  const Eigen::MatrixXd n = a.transpose() * a;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const double top = lambda.cwiseAbs().maxCoeff();
  GaussNewtonStep g;
  g.determined.assign(d, true);
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(Eigen::Index(d), Eigen::Index(d));
  for (std::size_t q = 0; q < d; ++q) {
    const Eigen::VectorXd v = eig.eigenvectors().col(Eigen::Index(q));
    if (!(top > 0.0) || lambda(Eigen::Index(q)) <= 1e-12 * top) {
      for (std::size_t j = 0; j < d; ++j)
        if (std::fabs(v(Eigen::Index(j))) > 1e-6) g.determined[j] = false;
      continue;
    }
    pinv += v * v.transpose() / lambda(Eigen::Index(q));
  }
  const Eigen::VectorXd delta = pinv * (a.transpose() * b);   // the least-norm step
  g.delta.resize(d);
  g.covariance.resize(d * d);
  for (std::size_t j = 0; j < d; ++j) {
    g.delta[j] = delta(Eigen::Index(j));
    for (std::size_t l = 0; l < d; ++l) g.covariance[j * d + l] = pinv(Eigen::Index(j), Eigen::Index(l));
    if (!g.determined[j]) g.covariance[j * d + j] = std::numeric_limits<double>::infinity();
  }
  return g;
}

namespace {

std::vector<std::vector<double>> grid_points(const std::vector<FreeParameter>& free, int n) {
  std::vector<std::vector<double>> points(1);
  for (const FreeParameter& f : free) {
    std::vector<std::vector<double>> next;
    for (const auto& p : points)
      for (int k = 0; k < n; ++k) {
        next.push_back(p);
        next.back().push_back(f.lo + (f.hi - f.lo) * double(k) / double(n - 1));
      }
    points = std::move(next);
  }
  return points;
}

// The centre and, per parameter, two points h away: on either side, or both inwards at a bound.
std::vector<std::vector<double>> stencil(const std::vector<double>& c, const std::vector<double>& h,
                                         const std::vector<FreeParameter>& free) {
  std::vector<std::vector<double>> points{c};
  for (std::size_t j = 0; j < c.size(); ++j) {
    double minus = c[j] - h[j], plus = c[j] + h[j];
    if (plus > free[j].hi) plus = c[j] - 2.0 * h[j];
    if (minus < free[j].lo) minus = c[j] + 2.0 * h[j];
    for (const double v : {minus, plus}) {
      points.push_back(c);
      points.back()[j] = std::clamp(v, free[j].lo, free[j].hi);
    }
  }
  return points;
}

std::size_t lowest_chi2(const std::vector<FitEvaluation>& runs) {
  std::size_t best = 0;
  for (std::size_t r = 1; r < runs.size(); ++r)
    if (runs[r].chi2 < runs[best].chi2) best = r;
  return best;
}

// The runs within the box |p - c| <= h (a little slack for the rounding of grid values).
std::vector<FitEvaluation> in_box(const std::vector<FitEvaluation>& runs, const std::vector<double>& c,
                                  const std::vector<double>& h) {
  std::vector<FitEvaluation> out;
  for (const FitEvaluation& e : runs) {
    bool inside = true;
    for (std::size_t j = 0; j < c.size(); ++j) inside = inside && std::fabs(e.p[j] - c[j]) <= h[j] * (1.0 + 1e-9);
    if (inside) out.push_back(e);
  }
  return out;
}

void check_problem(const std::vector<FitTarget>& targets, const std::vector<FreeParameter>& free, int n) {
  if (free.empty()) throw std::invalid_argument("fit: no free parameter (--free KEY=LO:HI)");
  if (targets.empty()) throw std::invalid_argument("fit: no target (--target ZONE.mean_vz=VALUE+-SIGMA or --profile)");
  if (targets.size() < free.size())
    throw std::invalid_argument("fit: " + std::to_string(free.size()) + " free parameters but " +
                                std::to_string(targets.size()) +
                                " targets: at least as many targets as free parameters are needed (group keys that "
                                "move together into one --free KEY1,KEY2=LO:HI)");
  for (const FreeParameter& f : free)
    if (!(f.lo < f.hi)) throw std::invalid_argument("fit: --free " + f.name() + ": LO must be below HI");
  for (const FitTarget& t : targets)
    if (!(t.sigma > 0.0) || !std::isfinite(t.value))
      throw std::invalid_argument("fit: target " + t.name + ": needs a finite value and a sigma > 0");
  if (n < 2 || std::pow(double(n), double(free.size())) > 1000.0)
    throw std::invalid_argument("fit: a grid of " + std::to_string(n) + " points per parameter over " +
                                std::to_string(free.size()) + " parameters: needs 2 or more points and at most 1000 runs");
}

}  // namespace

FitResult fit(const std::vector<FitTarget>& targets, const std::vector<FreeParameter>& free, const FitEvaluator& run,
              const FitOptions& opts) {
  const std::size_t d = free.size();
  const int n = opts.grid > 0 ? opts.grid : (d == 1 ? 5 : d == 2 ? 4 : 3);
  check_problem(targets, free, n);
  FitResult r;
  auto evaluate = [&](const std::vector<std::vector<double>>& points, const std::string& stage) {
    std::vector<FitEvaluation> got = run(points, stage);
    if (got.size() != points.size()) throw std::logic_error("fit: the evaluator returned the wrong number of runs");
    for (std::size_t k = 0; k < got.size(); ++k) {
      got[k].p = points[k];
      got[k].stage = stage;
      got[k].chi2 = fit_chi2(targets, got[k]);
      r.runs.push_back(got[k]);
    }
  };
  evaluate(grid_points(free, n), "grid");
  std::vector<double> c = r.runs[lowest_chi2(r.runs)].p, h(d);
  for (std::size_t j = 0; j < d; ++j) h[j] = (free[j].hi - free[j].lo) / double(n - 1);

  ResponseSurface surface;
  GaussNewtonStep step;
  // One Gauss-Newton step from the surface around c, bounded to the box and the bounds.
  auto step_from = [&](const std::vector<double>& centre) {
    surface = regress_response(in_box(r.runs, centre, h), centre, targets.size());
    if (!surface.ok) surface = regress_response(r.runs, centre, targets.size());
    if (!surface.ok) return centre;
    step = gauss_newton_step(surface, targets, variances(targets, r.runs[lowest_chi2(r.runs)]), d);
    std::vector<double> next = centre;
    for (std::size_t j = 0; j < d; ++j)
      next[j] = std::clamp(centre[j] + std::clamp(step.delta[j], -h[j], h[j]), free[j].lo, free[j].hi);
    return next;
  };
  for (int it = 1; it <= opts.refinements; ++it) {
    const std::vector<double> next = step_from(c);
    if (!surface.ok) {
      r.warnings.push_back("the runs around the best grid point span no response surface: no refinement");
      break;
    }
    for (double& hj : h) hj *= 0.5;
    const std::size_t before = r.runs.size();
    evaluate(stencil(next, h, free), "refine " + std::to_string(it));
    // Moving on from the step's point, unless it is worse than the best run so far (an overshoot).
    const std::size_t best = lowest_chi2(r.runs);
    c = r.runs[before].chi2 <= r.runs[best].chi2 ? next : r.runs[best].p;
  }
  const std::vector<double> last = step_from(c);
  if (surface.ok && opts.refinements > 0) evaluate({last}, "final");
  r.best_run = lowest_chi2(r.runs);
  r.best = r.runs[r.best_run].p;
  r.chi2 = r.runs[r.best_run].chi2;
  r.dof = int(targets.size()) - int(d);
  if (!surface.ok) {
    r.std_error.assign(d, std::numeric_limits<double>::infinity());
    r.warnings.push_back("no response surface: the uncertainty of the fitted values is unknown");
    return r;
  }
  step = gauss_newton_step(surface, targets, variances(targets, r.runs[r.best_run]), d);
  r.covariance = step.covariance;
  r.sensitivity = surface.jacobian;
  for (std::size_t j = 0; j < d; ++j) {
    r.std_error.push_back(std::sqrt(r.covariance[j * d + j]));
    const double eps = 1e-9 * (free[j].hi - free[j].lo);
    r.at_bound.push_back(r.best[j] <= free[j].lo + eps || r.best[j] >= free[j].hi - eps);
    if (!step.determined[j])
      r.warnings.push_back(free[j].name() + ": no target responds to it (or only together with another parameter): "
                           "not determined");
    else if (r.at_bound[j])
      r.warnings.push_back(free[j].name() + ": the best value lies on a bound: widen LO:HI, or the targets want a "
                           "value outside it");
  }
  std::size_t correlated = 0;
  for (const FitEvaluation& e : r.runs) correlated += e.correlated > 0 ? 1 : 0;
  if (correlated > 0)
    r.warnings.push_back(std::to_string(correlated) + " of " + std::to_string(r.runs.size()) +
                         " runs have a zone mean whose batch means are still correlated: their standard errors, "
                         "and so the fitted values' intervals, are too small (run longer)");
  // chi^2 above its 99.9 % point for dof degrees of freedom (Wilson-Hilferty, z = 3.09; within
  // 3.1 % of the exact quantile from 1 degree of freedom on): the targets are not reproduced.
  const double k = double(r.dof), q999 = k * std::pow(1.0 - 2.0 / (9.0 * k) + 3.09 * std::sqrt(2.0 / (9.0 * k)), 3.0);
  if (r.dof > 0 && r.chi2 > q999) {
    char text[200];
    std::snprintf(text, sizeof text, "chi^2 = %.3g for %d degrees of freedom (99.9 %% point %.3g): the fitted model does "
                  "not reproduce the targets within their uncertainties", r.chi2, r.dof, q999);
    r.warnings.push_back(text);
  }
  return r;
}

}  // namespace spoutflow
