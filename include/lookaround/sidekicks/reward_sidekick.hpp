// RewardSidekick: the reward-shaping trainer policy. Each training viewgrid gets a map of K
// favoured views (one-view scores after non-maximum suppression); visiting one earns its score.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/sidekicks/one_view_tables.hpp"
#include "lookaround/sidekicks/view_scores.hpp"

namespace lookaround::sidekicks {

/// The reward sidekick's favoured views, bonus and decay.
struct RewardSidekickOptions {
  int neighbourhood = 1;  ///< non-maximum suppression radius (paper: SUN360 1, ModelNet 2)
  int keep = 4;           ///< K views kept (paper: SUN360 4, ModelNet 6)
  /// A visited view's (2 r + 1)^2 neighbourhood pays nothing afterwards (published: r = 1).
  int revisit_radius = 1;
  /// The start view counts as visited (so coming back to it earns nothing). The published
  /// State only clears rewards on moves, so a return to the start paid its score.
  bool start_counts_as_visited = true;
  /// Reward of a view of score s at epoch k (0-based): s * scale * decay^floor(k / decay_every).
  /// Published: scores kept in [0, 255] times reward_scale_expert 1e-4, i.e. 0.0255 for a
  /// score of 1; the paper decays "by a factor of 1-2 after every 100-500 epochs" (grid
  /// search), so the default halves it every 100 epochs.
  double scale = 255e-4;
  double decay = 0.5;
  int decay_every = 100;
};

/// The paper's choices per dataset.
inline RewardSidekickOptions sun360_reward_options() {
  return {};
}
/// The paper's reward sidekick on ModelNet (keep 6, radius 2).
inline RewardSidekickOptions modelnet_reward_options() {
  RewardSidekickOptions o;
  o.neighbourhood = 2;
  o.keep = 6;
  return o;
}

/// Satisfies rollout::RewardShaper. Items index the split the maps were made from (the
/// training split). Maps are in absolute view coordinates: the sidekick is part of the
/// environment and the agent never sees absolute azimuths.
template <ViewgridGeometry G>
class RewardSidekick {
 public:
  static constexpr bool active = true;
  static constexpr int views = G::views;

  /// maps: count * V rewards in [0, 1] (suppressed score maps), laid out [item][view].
  RewardSidekick(std::vector<float> maps, RewardSidekickOptions options = {})
      : o_(options), maps_(std::move(maps)) {
    if (maps_.empty() || maps_.size() % views != 0)
      throw std::invalid_argument("RewardSidekick: " + std::to_string(maps_.size()) +
                                  " rewards are not whole maps of " + std::to_string(views) +
                                  " views");
    for (float v : maps_)
      if (!std::isfinite(v) || v < 0 || v > 1)
        throw std::invalid_argument("RewardSidekick: a map value is " + std::to_string(v) +
                                    " (maps hold scores in [0, 1])");
    if (o_.decay_every < 1 || o_.revisit_radius < 0 || !std::isfinite(o_.scale) ||
        !std::isfinite(o_.decay))
      throw std::invalid_argument(
          "RewardSidekick: decay_every must be >= 1, revisit_radius >= 0, scale and decay finite");
  }

  /// The maps of every viewgrid of `tables`: scores of the pasted one-view grid errors,
  /// suppressed with the options' neighbourhood and K.
  static RewardSidekick from_tables(const OneViewTables<G>& tables,
                                    RewardSidekickOptions options = {}) {
    std::vector<float> maps;
    maps.reserve(tables.count * views);
    for (std::size_t i = 0; i < tables.count; ++i) {
      const auto m = suppress_non_maxima(view_scores(tables.grid_errors(i, true)), G::elevations,
                                         G::azimuths, options.neighbourhood, options.keep);
      maps.insert(maps.end(), m.begin(), m.end());
    }
    return RewardSidekick(std::move(maps), options);
  }

  /// rnd-rewards, the control for the reward sidekick: each viewgrid's map of `from_tables`
  /// spread evenly, so every view pays the same bonus and a viewgrid's bonus sums to what its K
  /// kept views sum to: the reward for moving on, with nothing about which views inform. (The
  /// published create_spl_rew_scores.py --score_type 3 instead places K bumps at random views.)
  static RewardSidekick uniform_from_tables(const OneViewTables<G>& tables,
                                            RewardSidekickOptions options = {}) {
    std::vector<float> maps = from_tables(tables, options).maps_;
    for (std::size_t i = 0; i < tables.count; ++i) {
      const auto first = maps.begin() + static_cast<std::ptrdiff_t>(i * views);
      double sum = 0;
      for (auto it = first; it != first + views; ++it) sum += *it;
      std::fill(first, first + views, static_cast<float>(sum / views));
    }
    return RewardSidekick(std::move(maps), options);
  }

  std::size_t size() const { return maps_.size() / views; }
  const RewardSidekickOptions& options() const { return o_; }
  std::span<const float> map(std::size_t item) const {
    check(item);
    return std::span<const float>(maps_).subspan(item * views, views);
  }
  /// The reward of a score-1 view at `epoch` (0-based).
  double scale(int epoch) const {
    return o_.scale * std::pow(o_.decay, static_cast<double>(std::max(epoch, 0) / o_.decay_every));
  }

  template <class Env>
  void begin_episode(const Env& env, std::span<const std::size_t> items, int epoch) {
    if (items.size() != env.size())
      throw std::invalid_argument("RewardSidekick: " + std::to_string(items.size()) +
                                  " items for a batch of " + std::to_string(env.size()));
    left_.resize(items.size() * views);
    for (std::size_t b = 0; b < items.size(); ++b) {
      const auto m = map(items[b]);
      std::copy(m.begin(), m.end(), left_.begin() + static_cast<std::ptrdiff_t>(b * views));
      if (o_.start_counts_as_visited) clear(b, env.position(b));
    }
    scale_ = scale(epoch);
  }

  /// Adds the score left at each item's new view, then clears that view's neighbourhood.
  template <class Env>
  void rewards(const Env& env, int, std::span<typename Env::scalar> out) {
    if (out.size() != env.size() || left_.size() != env.size() * views)
      throw std::logic_error("RewardSidekick::rewards: batch size differs from begin_episode's");
    for (std::size_t b = 0; b < env.size(); ++b) {
      const GridPosition p = env.position(b);
      out[b] += static_cast<typename Env::scalar>(
          scale_ * left_[b * views + G::view_index(p.elevation, p.azimuth)]);
      clear(b, p);
    }
  }

 private:
  void check(std::size_t item) const {
    if (item >= size())
      throw std::out_of_range("RewardSidekick: item " + std::to_string(item) + " but maps for " +
                              std::to_string(size()) + " viewgrids (items index the split the " +
                              "tables were computed from)");
  }
  void clear(std::size_t b, GridPosition p) {
    for_each_neighbour(G::elevations, G::azimuths, p.elevation, p.azimuth, o_.revisit_radius,
                       [&](int e, int a) { left_[b * views + G::view_index(e, a)] = 0; });
  }

  RewardSidekickOptions o_;
  std::vector<float> maps_;
  std::vector<float> left_;  ///< per batch item: the rewards still to be earned
  double scale_ = 0;
};

}  // namespace lookaround::sidekicks
