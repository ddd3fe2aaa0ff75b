// HorizonSweepPolicy: the constant pole-avoiding heuristic of the paper's Discussion. It moves its
// elevation into the middle rows (the poles repeat one sky or floor at every azimuth), then keeps
// taking the largest azimuth step along them.
#pragma once

#include <algorithm>
#include <span>

#include "lookaround/policies/exploration_policy.hpp"

namespace lookaround::policies {

/// Each step takes the largest azimuth step; while the camera is outside the middle band of
/// rows it also steps (as far as the action space allows) toward the nearest middle row.
/// The middle band is rows (N - 1) / 2 and N / 2: rows 1-2 of 4, rows 2-3 of 6, row 1 of 3.
struct HorizonSweepPolicy {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  int azimuth_direction = +1;  ///< +1 or -1

  /// The elevation step from row `e` of an `rows`-row grid with steps of at most `max_step`.
  static constexpr int elevation_step(int e, int rows, int max_step) {
    const int lo = (rows - 1) / 2, hi = rows / 2;
    if (e < lo) return std::min(lo - e, max_step);
    if (e > hi) return -std::min(e - hi, max_step);
    return 0;
  }

  template <class Env, class S>
  void choose(const Choice<Env, S>& c, std::span<int> actions, Rng&) const {
    using A = typename Env::actions;
    using G = typename Env::geometry;
    const int da = (azimuth_direction < 0 ? -1 : 1) * A::max_azimuth_step;
    for (std::size_t i = 0; i < actions.size(); ++i) {
      const int e = c.env.position(i).elevation;
      actions[i] = A::index({elevation_step(e, G::elevations, A::max_elevation_step), da});
    }
  }
};

}  // namespace lookaround::policies
