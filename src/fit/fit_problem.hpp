// fit_problem.hpp: what `spoutflow fit` fits: the targets (--target ZONE.QUANTITY=VALUE+-SIGMA,
// --profile ZONE=FILE.csv), the free parameters (--free KEY[,KEY...][=LO:HI]), what a run gives
// for each target, and the files a fit writes (fit.csv, fit.json, the fitted scene).
#pragma once
#include <string>
#include <vector>

#include "calibration.hpp"
#include "simulation.hpp"

namespace spoutflow {

// What a target measures in a run.
struct FitQuantity {
  enum Kind { mean_vz, median_vz, std_vz, profile_vz };
  FitTarget target;
  int zone = 0;           // Zone
  Kind kind = mean_vz;
  double z = 0.0;         // m, the height of a profile point
  std::string where;      // "--target ..." or "FILE:LINE", for messages
};

// ZONE.QUANTITY=VALUE+-SIGMA (also VALUE±SIGMA): ZONE draft_tube (or tube), annulus, gap,
// fountain; QUANTITY mean_vz, median_vz or std_vz; m/s. Throws SceneError naming the argument.
FitQuantity parse_fit_target(const std::string& arg);

// ZONE=FILE.csv: a measured v_z profile over height in the draft tube or the annulus, one target
// per row. The CSV has a header with the columns z_m, mean_vz_m_per_s and sigma_m_per_s (in any
// order, others ignored); z within the run's profile range. Throws SceneError naming file and line.
std::vector<FitQuantity> read_fit_profile(const std::string& arg);

// KEY[,KEY...][=LO:HI]: one free parameter that sets every key given. Without LO:HI, the bounds
// are the key's allowed range when that is closed (e_n: >= 0 and <= 1). Throws SceneError.
FreeParameter parse_free_parameter(const std::string& arg);

// A member's --set settings for parameter values p: each key of each parameter = its value
// (shortest decimal that reads back exactly).
std::vector<std::string> fit_settings(const std::vector<FreeParameter>& free, const std::vector<double>& p);

// The run's value of each target and its standard error: a zone mean's from its batch-means
// interval (0 when the run is too short for one); the medians', stds' and profile points' are
// not estimated (0: only the target's sigma counts). A profile point interpolates linearly
// between the centres of the height bins with samples. Throws SceneError for a profile point
// outside the run's profile.
FitEvaluation observe_fit_targets(const RunResult& run, const std::vector<FitQuantity>& quantities);

// One row per run: the run, its stage and folder, the parameters, chi^2, each target's model
// value and standard error.
std::string fit_csv(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                    const FitResult& r, const std::vector<std::string>& folders);
// The answer: the parameters with their standard errors and 95 % intervals, the covariance, the
// sensitivities, the residuals, chi^2 and the warnings.
std::string fit_json(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                     const FitResult& r, const std::vector<std::string>& folders);
// What the CLI prints: every run's chi^2, then the fitted values and the residuals.
std::string fit_table(const std::vector<FreeParameter>& free, const std::vector<FitQuantity>& quantities,
                      const FitResult& r);

// A scene file that extends `scene_file` (by a path relative to the folder of `fitted_path`) and
// sets the command line's keys (`settings`) and then the fitted values, with a comment saying
// how they were obtained (`how`: the command line's run options).
std::string fitted_scene_text(const std::string& scene_file, const std::string& fitted_path,
                              const std::vector<std::string>& settings, const std::vector<FreeParameter>& free,
                              const FitResult& r, const std::string& how);

}  // namespace spoutflow
