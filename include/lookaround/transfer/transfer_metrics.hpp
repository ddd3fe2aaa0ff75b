// The transfer table's scores: classification accuracy and the surface-area error
// ((m_g - m_p) / m_g)^2 reported as RMSE x 100, as the paper's Table 1 reports them.
#pragma once

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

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

}  // namespace lookaround::transfer
