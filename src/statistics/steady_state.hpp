// steady_state.hpp: where a run's start-up transient ends, and how precise its steady means are,
// from the run's own time series (host side, no Kokkos).
//
//  - MSER-5 (White 1997, "An effective truncation heuristic for bias reduction in simulation
//    output", Simulation 69(6); White, Cobb & Spratt 2000): the series is cut into batches of 5
//    observations, Z_1..Z_k; the truncation point d* minimises
//        MSER(d) = sum_{j>d} (Z_j - mean_{j>d} Z)^2 / (k - d)^2
//    over d in [0, k/2] (the squared standard error of the mean the rest would give, so a cut is
//    worth it only while it removes more bias than it loses data). A minimum at k/2, the edge of
//    the search, means the series has not settled in this run: `settled` is false then.
//  - Non-overlapping batch means (e.g. Law, "Simulation Modeling and Analysis", 5th ed., 9.5.3):
//    the window is cut into b equal batches, whose means are close to independent and normal
//    when a batch spans many correlation times; the 95 % interval of the mean is
//    mean +- t_{0.975, b-1} s_b / sqrt(b). We start from 30 batches and halve to 15 when the
//    batch means' lag-1 autocorrelation is significant (one-sided 5 %: r1 > 1.645 / sqrt(b)),
//    and flag `correlated` when it still is: the interval is then too narrow. A mean that is a
//    ratio (a zone's mean v_z: sum v_z / particle-samples) is batched as the ratio of the
//    batch's sums.
#pragma once
#include <cmath>
#include <cstddef>
#include <vector>

namespace spoutflow {

struct MserResult {
  std::size_t truncation = 0;   // observations to discard (a multiple of the batch size)
  std::size_t batches = 0;      // k, the complete batches the series gave
  bool settled = false;         // d* inside the searched half (false: at its edge, or too short)
};

// MSER-`batch` of x (observations in time order). Fewer than 4 batches: truncation 0, not settled.
inline MserResult mser(const std::vector<double>& x, std::size_t batch = 5) {
  MserResult r;
  const std::size_t k = batch > 0 ? x.size() / batch : 0;
  r.batches = k;
  if (k < 4) return r;
  std::vector<double> z(k, 0.0);
  for (std::size_t j = 0; j < k; ++j) {
    for (std::size_t i = 0; i < batch; ++i) z[j] += x[j * batch + i];
    z[j] /= double(batch);
  }
  // Suffix sums of Z and Z^2 give every MSER(d) in one pass; centred on the overall mean to
  // keep the subtraction well conditioned.
  double centre = 0.0;
  for (double v : z) centre += v;
  centre /= double(k);
  std::vector<double> s1(k + 1, 0.0), s2(k + 1, 0.0);
  for (std::size_t j = k; j-- > 0;) {
    const double v = z[j] - centre;
    s1[j] = s1[j + 1] + v;
    s2[j] = s2[j + 1] + v * v;
  }
  const std::size_t dmax = k / 2;
  std::size_t best = 0;
  double best_stat = 0.0;
  for (std::size_t d = 0; d <= dmax; ++d) {
    const double n = double(k - d);
    const double ss = std::fmax(0.0, s2[d] - s1[d] * s1[d] / n);
    const double stat = ss / (n * n);
    if (d == 0 || stat < best_stat) {
      best = d;
      best_stat = stat;
    }
  }
  r.truncation = best * batch;
  r.settled = best < dmax;
  return r;
}

// Two-sided 95 % quantile of Student's t with `df` degrees of freedom: the table for df <= 30,
// the Cornish-Fisher expansion in 1/df above (error < 1e-4 there).
inline double student_t975(int df) {
  static const double table[31] = {0.0,    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                   2.201, 2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080,
                                   2.074, 2.069,  2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return INFINITY;
  if (df <= 30) return table[df];
  const double z = 1.959963985, n = double(df);
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

struct BatchMeans {
  bool valid = false;        // enough observations for min_batches batches
  double mean = 0.0;         // sum num / sum den over the observations used
  double half_width = 0.0;   // of the 95 % interval
  int batches = 0;
  std::size_t used = 0;      // observations used: the last batches * (size / batches) of the window
  double lag1 = 0.0;         // lag-1 autocorrelation of the batch means
  bool correlated = false;   // still significant at the final batch count: the interval is too narrow
  double relative() const { return mean != 0.0 ? half_width / std::fabs(mean) : INFINITY; }
};

// The 95 % batch-means interval of an estimate that batch(begin, end) computes from the
// observations [begin, end), over the observations [first, size): the mean is batch() over all
// the observations used (the last b * (n / b); the remainder is dropped from the front), the
// interval comes from the b batches' values. Any estimate that is a function of sums over the
// observations batches this way: a ratio of sums, a difference of two runs' ratios (paired
// batch means, src/statistics/model_difference.hpp).
template <class Batch>
BatchMeans batch_means_of(std::size_t size, std::size_t first, const Batch& batch, int max_batches = 30,
                          int min_batches = 10) {
  BatchMeans r;
  const std::size_t n = first < size ? size - first : 0;
  int b = max_batches;
  if (n < std::size_t(min_batches)) return r;
  if (std::size_t(b) > n) b = int(n);
  for (;;) {
    const std::size_t m = n / std::size_t(b);
    const std::size_t start = size - m * std::size_t(b);
    std::vector<double> z(std::size_t(b), 0.0);
    double zbar = 0.0;
    for (int j = 0; j < b; ++j) {
      z[std::size_t(j)] = batch(start + std::size_t(j) * m, start + std::size_t(j + 1) * m);
      zbar += z[std::size_t(j)];
    }
    zbar /= double(b);
    double ss = 0.0, cross = 0.0;
    for (int j = 0; j < b; ++j) {
      const double v = z[std::size_t(j)] - zbar;
      ss += v * v;
      if (j + 1 < b) cross += v * (z[std::size_t(j) + 1] - zbar);
    }
    r.valid = true;
    r.mean = batch(start, size);
    r.batches = b;
    r.used = m * std::size_t(b);
    r.lag1 = ss > 0.0 ? cross / ss : 0.0;
    r.half_width = student_t975(b - 1) * std::sqrt(ss / double(b - 1) / double(b));
    r.correlated = r.lag1 > 1.645 / std::sqrt(double(b));
    if (!r.correlated || b / 2 < min_batches) return r;
    b /= 2;
  }
}

// sum num / sum den over the observations [begin, end); 0 where den sums to 0 (an empty zone).
inline double ratio_of_sums(const std::vector<double>& num, const std::vector<double>& den, std::size_t begin,
                            std::size_t end) {
  double sn = 0.0, sd = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    sn += num[i];
    sd += den[i];
  }
  return sd != 0.0 ? sn / sd : 0.0;
}

// The 95 % batch-means interval of the ratio mean sum(num) / sum(den) over observations
// [first, num.size()); den = 1 everywhere gives the plain mean. A batch whose den sums to 0
// (an empty zone) has mean 0.
inline BatchMeans batch_means(const std::vector<double>& num, const std::vector<double>& den, std::size_t first,
                              int max_batches = 30, int min_batches = 10) {
  return batch_means_of(
      num.size(), first, [&](std::size_t b, std::size_t e) { return ratio_of_sums(num, den, b, e); }, max_batches,
      min_batches);
}

}  // namespace spoutflow
