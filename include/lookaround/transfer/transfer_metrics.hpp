// The transfer table's scores: classification accuracy and the surface-area error
// ((m_g - m_p) / m_g)^2 reported as RMSE x 100, as the paper's Table 1 reports them, and the
// jackknife standard error over viewgrids that their ± columns carry.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::transfer {

/// Percentage of predictions equal to the truth (classes as floats, as datasets store them).
inline double accuracy_percent(std::span<const float> predicted, std::span<const float> truth) {
  if (predicted.size() != truth.size())
    throw std::invalid_argument("accuracy_percent: " + std::to_string(predicted.size()) +
                                " predictions for " + std::to_string(truth.size()) + " labels");
  if (truth.empty()) throw std::invalid_argument("accuracy_percent: no predictions");
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) right += predicted[i] == truth[i] ? 1 : 0;
  return 100.0 * static_cast<double>(right) / static_cast<double>(truth.size());
}

/// 100 * sqrt(mean(((m_g - m_p) / m_g)^2)): the relative surface-area error as RMSE x 100.
inline double relative_rmse_x100(std::span<const float> predicted, std::span<const float> truth) {
  if (predicted.size() != truth.size())
    throw std::invalid_argument("relative_rmse_x100: " + std::to_string(predicted.size()) +
                                " predictions for " + std::to_string(truth.size()) + " values");
  if (truth.empty()) throw std::invalid_argument("relative_rmse_x100: no predictions");
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double g = truth[i], p = predicted[i];
    if (!(g > 0) || !std::isfinite(g) || !std::isfinite(p))
      throw std::invalid_argument("relative_rmse_x100: item " + std::to_string(i) + " has truth " +
                                  std::to_string(g) + " and prediction " + std::to_string(p) +
                                  " (truth must be positive, both finite)");
    const double r = (g - p) / g;
    sum += r * r;
  }
  return 100.0 * std::sqrt(sum / static_cast<double>(truth.size()));
}

/// The jackknife standard error over groups (viewgrids) of a statistic of episodes: with
/// theta_i the statistic of the episodes outside group i, sqrt((n - 1) / n * sum_i (theta_i -
/// mean theta)^2). For a mean over equal groups it is the usual standard error of the group
/// means; it also covers an RMSE, which is no mean of per-viewgrid values. group[k]: episode k's
/// group; statistic(episode indices) -> double. NaN below two groups.
template <class Statistic>
double jackknife_standard_error(const std::vector<std::size_t>& group, Statistic&& statistic) {
  std::vector<std::size_t> ids(group);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  const std::size_t n = ids.size();
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> theta;
  std::vector<std::size_t> keep;
  for (const std::size_t g : ids) {
    keep.clear();
    for (std::size_t k = 0; k < group.size(); ++k)
      if (group[k] != g) keep.push_back(k);
    theta.push_back(statistic(static_cast<const std::vector<std::size_t>&>(keep)));
  }
  double mean = 0;
  for (double t : theta) mean += t;
  mean /= static_cast<double>(n);
  double ss = 0;
  for (double t : theta) ss += (t - mean) * (t - mean);
  return std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n) * ss);
}

}  // namespace lookaround::transfer
