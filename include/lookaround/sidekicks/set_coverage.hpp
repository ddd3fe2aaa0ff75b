// SetCoverage: the demonstration sidekick's objective C(Theta) = sum_j min(1, sum_{theta in
// Theta} coverage(theta_j | theta)), kept incrementally, and its greedy reachable-view step.
#pragma once

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/geometry/action_space.hpp"

namespace lookaround::sidekicks {

/// Coverage of a growing set of distinct views of one viewgrid. coverage: V * V values in
/// [0, 1] laid out [i][j] = coverage(theta_j | theta_i). A view already in the set adds
/// nothing (the published utility_function_unique).
class SetCoverage {
 public:
  SetCoverage(std::span<const float> coverage, int views)
      : coverage_(coverage),
        views_(views),
        sum_(static_cast<std::size_t>(std::max(views, 0)), 0.0),
        in_(static_cast<std::size_t>(std::max(views, 0)), 0) {
    if (views < 1 || coverage.size() != static_cast<std::size_t>(views) * views)
      throw std::invalid_argument("SetCoverage: " + std::to_string(coverage.size()) +
                                  " coverage values for " + std::to_string(views) + " views");
  }

  int views() const { return views_; }
  bool contains(int v) const { return in_[checked(v)] != 0; }
  /// C(Theta).
  double value() const {
    double c = 0;
    for (double s : sum_) c += std::min(1.0, s);
    return c;
  }
  /// C(Theta + {v}) - C(Theta).
  double gain(int v) const {
    if (contains(v)) return 0.0;
    const float* row = coverage_.data() + static_cast<std::size_t>(v) * views_;
    double g = 0;
    for (int j = 0; j < views_; ++j) {
      const double s = sum_[static_cast<std::size_t>(j)];
      g += std::min(1.0, s + row[j]) - std::min(1.0, s);
    }
    return g;
  }
  void add(int v) {
    if (contains(v)) return;
    in_[checked(v)] = 1;
    const float* row = coverage_.data() + static_cast<std::size_t>(v) * views_;
    for (int j = 0; j < views_; ++j) sum_[static_cast<std::size_t>(j)] += row[j];
  }

 private:
  std::size_t checked(int v) const {
    if (v < 0 || v >= views_)
      throw std::out_of_range("SetCoverage: view " + std::to_string(v) + " outside [0, " +
                              std::to_string(views_) + ")");
    return static_cast<std::size_t>(v);
  }
  std::span<const float> coverage_;
  int views_;
  std::vector<double> sum_;  ///< per target view j: sum over the set of coverage(j | theta)
  std::vector<char> in_;
};

/// The sidekick policy pi_s: the action from `from` (elevation clamped or wrapped as A says,
/// azimuth wrapped) whose destination adds the most coverage to `set`. Ties go to the lowest
/// action index (the published code takes the last).
template <ViewgridGeometry G, ActionSpaceType A>
int greedy_action(const SetCoverage& set, GridPosition from) {
  int best = 0;
  double best_gain = -1;
  for (int a = 0; a < A::size; ++a) {
    const GridPosition to = A::template move<G>(from, a);
    const double g = set.gain(G::view_index(to.elevation, to.azimuth));
    if (g > best_gain) best_gain = g, best = a;
  }
  return best;
}

/// The demonstration from `start`: the T - 1 greedy actions of a T-glimpse episode.
template <ViewgridGeometry G, ActionSpaceType A>
std::vector<int> demonstration_actions(std::span<const float> coverage, GridPosition start,
                                       int episode_length) {
  SetCoverage set(coverage, G::views);
  set.add(G::view_index(start.elevation, start.azimuth));
  std::vector<int> actions;
  GridPosition p = start;
  for (int t = 0; t + 1 < episode_length; ++t) {
    const int a = greedy_action<G, A>(set, p);
    p = A::template move<G>(p, a);
    set.add(G::view_index(p.elevation, p.azimuth));
    actions.push_back(a);
  }
  return actions;
}

}  // namespace lookaround::sidekicks
