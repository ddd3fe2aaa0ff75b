// The reward sidekick's view scores: 1 / (1000 error) min-max normalised over a viewgrid, and
// the greedy non-maximum suppression that keeps K non-redundant views (the paper's Fig. S1 top).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::sidekicks {

/// Calls f(e, a) once for every view within `radius` grid steps (Chebyshev) of (e, a) on an
/// N x M grid: elevations clamped (the neighbourhood stops at the poles), azimuths wrapped.
/// (The published code also wraps elevations, joining the two poles; we do not.)
template <class F>
void for_each_neighbour(int elevations, int azimuths, int e, int a, int radius, F&& f) {
  const int span = std::min(2 * radius + 1, azimuths);  // each azimuth once on small grids
  for (int de = -radius; de <= radius; ++de) {
    const int ee = e + de;
    if (ee < 0 || ee >= elevations) continue;
    for (int k = 0; k < span; ++k) {
      const int aa = ((a - radius + k) % azimuths + azimuths) % azimuths;
      f(ee, aa);
    }
  }
}

/// score(view) = 1 / (1000 error(view)), min-max normalised to [0, 1] over the views (the
/// published create_one_view_scores.py, without its final x255).
inline std::vector<float> view_scores(std::span<const double> errors) {
  if (errors.empty()) throw std::invalid_argument("view_scores: no views");
  std::vector<double> s(errors.size());
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!std::isfinite(errors[k]) || errors[k] < 0)
      throw std::invalid_argument("view_scores: error " + std::to_string(errors[k]) + " of view " +
                                  std::to_string(k) + " (errors must be finite and non-negative)");
    s[k] = 1.0 / (1000.0 * errors[k] + 1e-12);
  }
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  const double min = *lo, range = *hi - *lo;
  std::vector<float> out(s.size());
  for (std::size_t k = 0; k < s.size(); ++k)
    out[k] = static_cast<float>((s[k] - min) / (range + 1e-8));
  return out;
}

/// Greedy non-maximum suppression on an N x M score map (row-major, elevation-major): `keep`
/// times, take the best remaining view (ties: the first in row-major order), keep its score and
/// suppress its `radius` neighbourhood. Every other view scores 0. Stops early when nothing
/// positive remains.
inline std::vector<float> suppress_non_maxima(std::span<const float> scores, int elevations,
                                              int azimuths, int radius, int keep) {
  if (elevations < 1 || azimuths < 1 ||
      scores.size() != static_cast<std::size_t>(elevations) * static_cast<std::size_t>(azimuths))
    throw std::invalid_argument("suppress_non_maxima: " + std::to_string(scores.size()) +
                                " scores for a " + std::to_string(elevations) + " x " +
                                std::to_string(azimuths) + " grid");
  if (radius < 0 || keep < 0)
    throw std::invalid_argument("suppress_non_maxima: radius and keep must be >= 0");
  std::vector<float> left(scores.begin(), scores.end()), out(scores.size(), 0.0f);
  for (int k = 0; k < keep; ++k) {
    const auto best = std::max_element(left.begin(), left.end());  // first of equal maxima
    if (!(*best > 0)) break;
    const auto v = static_cast<int>(best - left.begin());
    out[static_cast<std::size_t>(v)] = *best;
    for_each_neighbour(elevations, azimuths, v / azimuths, v % azimuths, radius,
                       [&](int e, int a) { left[static_cast<std::size_t>(e * azimuths + a)] = 0; });
  }
  return out;
}

}  // namespace lookaround::sidekicks
