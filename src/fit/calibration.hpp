// calibration.hpp: the search behind `spoutflow fit`: the free parameters that best reproduce
// measured targets, their covariance and the residuals (host side, Eigen; no Kokkos).
//
// The objective is chi^2(p) = sum_i (m_i(p) - y_i)^2 / (sigma_i^2 + s_i^2): y_i the target, sigma_i
// its measurement uncertainty, m_i the run's value and s_i the run's own standard error (batch
// means), so that a model value known only to +-s counts for less. m(p) is a simulation: noisy,
// costly, without derivatives. The search is
//  1. a grid over the bounds (n points per parameter), the best point its start;
//  2. refinements: a linear response surface m_i(p) ~ a_i + J_i (p - c), regressed by least squares
//     over every run within the current box around the centre c (the grid's neighbours, then
//     the stencils c, c +- h e_j and earlier runs inside), one Gauss-Newton step on it (bounded to the box and the bounds),
//     the box halved, a new stencil run there;
//  3. the answer: the run with the lowest chi^2; its covariance (J^T V J)^-1, V = diag(1/(sigma^2 +
//     s^2)), from the last response surface (the linearised least-squares covariance; Bard,
//     "Nonlinear Parameter Estimation", 1974, 7-5).
// Regressing over several runs instead of differencing two averages out part of their noise, and
// runs that share the scene's seed share their random numbers (common random numbers), so that
// m(p) is smooth in p far below its own s.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace spoutflow {

// One measured number: y +- sigma (sigma > 0, one standard deviation).
struct FitTarget {
  std::string name;   // "annulus.mean_vz", "draft_tube.vz@0.25" (a profile point)
  double value = 0.0, sigma = 0.0;
};

// One free parameter in [lo, hi]; it sets every key of its group to the same value.
struct FreeParameter {
  std::vector<std::string> keys;
  double lo = 0.0, hi = 1.0;
  std::string name() const;   // the keys joined by ','
};

// What one run gave at parameters p: per target, the model value and its standard error.
struct FitEvaluation {
  std::vector<double> p;
  std::vector<double> model, model_se;
  std::string stage;    // "grid", "refine 1", ...
  double chi2 = 0.0;
  int correlated = 0;   // targets whose standard error comes from batch means still correlated (too small)
};

// Runs the model at each point (every point within the bounds), in order; returns, per point,
// the model values and standard errors of every target (p and stage are filled in by fit()).
using FitEvaluator = std::function<std::vector<FitEvaluation>(const std::vector<std::vector<double>>& points,
                                                              const std::string& stage)>;

struct FitOptions {
  int grid = 0;          // points per parameter on the grid; 0: 5, 4, 3 for 1, 2, 3+ parameters
  int refinements = 3;   // Gauss-Newton refinements after the grid
};

struct FitResult {
  std::vector<double> best;        // the parameters of the run with the lowest chi^2
  std::vector<double> std_error;   // sqrt of the covariance's diagonal; INFINITY where not determined
  std::vector<double> covariance;  // d x d, row-major
  std::vector<double> sensitivity; // targets x d, row-major: dm_i/dp_j of the last response surface
  std::size_t best_run = 0;        // index into runs
  double chi2 = 0.0;
  int dof = 0;                     // targets - parameters
  std::vector<bool> at_bound;      // the best value lies on a bound: its interval is one-sided at best
  std::vector<FitEvaluation> runs; // every evaluation, in order
  std::vector<std::string> warnings;
};

// chi^2 of one evaluation against the targets.
double fit_chi2(const std::vector<FitTarget>& targets, const FitEvaluation& e);

// The linear response surface over runs: m_i(p) = intercept_i + J_i (p - centre) by least squares
// (each target separately, equal weights). Needs at least d + 1 runs whose points span d
// dimensions; `ok` false otherwise.
struct ResponseSurface {
  bool ok = false;
  std::vector<double> intercept;   // per target
  std::vector<double> jacobian;    // targets x d, row-major
};
ResponseSurface regress_response(const std::vector<FitEvaluation>& runs, const std::vector<double>& centre,
                                 std::size_t targets);

// The Gauss-Newton step delta that minimises sum_i w_i (a_i + J_i delta - y_i)^2, w_i = 1/var_i,
// and the covariance (J^T W J)^-1 (row-major; INFINITY on the diagonal of a parameter no target
// responds to, whose step is then 0).
struct GaussNewtonStep {
  std::vector<double> delta, covariance;
  std::vector<bool> determined;
};
GaussNewtonStep gauss_newton_step(const ResponseSurface& s, const std::vector<FitTarget>& targets,
                                  const std::vector<double>& variance, std::size_t d);

// The whole search (see the top of this file). Throws std::invalid_argument for no targets, fewer
// targets than parameters, no parameters, bounds with lo >= hi or a grid of more than 1000 runs.
FitResult fit(const std::vector<FitTarget>& targets, const std::vector<FreeParameter>& free, const FitEvaluator& run,
              const FitOptions& opts = {});

}  // namespace spoutflow
