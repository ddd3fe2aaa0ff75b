// DemonstrationSidekick: the imitation trainer policy. On the first t_sup steps of an episode the
// coverage-greedy sidekick picks the motion and the policy learns it by cross entropy; t_sup
// shrinks during training until reinforcement learning drives every step.
#pragma once

#include <algorithm>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lookaround/sidekicks/one_view_tables.hpp"
#include "lookaround/sidekicks/set_coverage.hpp"

namespace lookaround::sidekicks {

/// The demonstration sidekick's schedule and loss weight.
struct DemonstrationOptions {
  int episode_length = 4;  ///< T of the episodes it supervises
  /// t_sup at epoch 0; -1 means T - 1 (the published start; the paper's text says T).
  int initial_supervised_steps = -1;
  int drop_every = 50;  ///< t_sup drops by one every this many epochs (published 50)
  /// The cross-entropy scale the sidekick asks for (published 1e-3). Note: the trainer applies
  /// training::LossOptions::imitation_weight; keep the two equal.
  double weight = 1e-3;
  CoverageNormalization normalization = CoverageNormalization::all_pairs;
};

/// Satisfies rollout::Imitation. Items index the split the tables were computed from.
template <ViewgridGeometry G, ActionSpaceType A = paper_actions>
class DemonstrationSidekick {
 public:
  static constexpr bool active = true;
  static constexpr int views = G::views;

  /// coverage: count * V * V values in [0, 1], laid out [item][i][j].
  DemonstrationSidekick(std::vector<float> coverage, DemonstrationOptions options = {})
      : o_(options) {
    constexpr std::size_t per = static_cast<std::size_t>(views) * views;
    if (coverage.empty() || coverage.size() % per != 0)
      throw std::invalid_argument("DemonstrationSidekick: " + std::to_string(coverage.size()) +
                                  " coverage values are not whole " + std::to_string(views) +
                                  " x " + std::to_string(views) + " tables");
    for (float v : coverage)
      if (!(v >= 0 && v <= 1))
        throw std::invalid_argument("DemonstrationSidekick: a coverage value is " +
                                    std::to_string(v) + " (coverage lies in [0, 1])");
    if (o_.episode_length < 1 || o_.drop_every < 1 || o_.initial_supervised_steps < -1)
      throw std::invalid_argument(
          "DemonstrationSidekick: episode_length and drop_every must be >= 1, "
          "initial_supervised_steps >= -1");
    coverage_ = std::make_shared<const std::vector<float>>(std::move(coverage));
  }

  static DemonstrationSidekick from_tables(const OneViewTables<G>& tables,
                                           DemonstrationOptions options = {}) {
    std::vector<float> all;
    all.reserve(tables.count * views * views);
    for (std::size_t i = 0; i < tables.count; ++i) {
      const auto c = tables.coverage(i, options.normalization);
      all.insert(all.end(), c.begin(), c.end());
    }
    return DemonstrationSidekick(std::move(all), options);
  }

  std::size_t size() const { return coverage_->size() / (static_cast<std::size_t>(views) * views); }
  const DemonstrationOptions& options() const { return o_; }
  std::span<const float> coverage(std::size_t item) const {
    if (item >= size())
      throw std::out_of_range("DemonstrationSidekick: item " + std::to_string(item) +
                              " but tables for " + std::to_string(size()) + " viewgrids");
    const std::size_t per = static_cast<std::size_t>(views) * views;
    return std::span<const float>(*coverage_).subspan(item * per, per);
  }

  /// t_sup at `epoch` (0-based): starts at T - 1 (or the option) and drops by one every
  /// drop_every epochs, never below 0.
  int supervised_steps(int epoch) const {
    const int start =
        o_.initial_supervised_steps < 0 ? o_.episode_length - 1 : o_.initial_supervised_steps;
    return std::max(0, start - std::max(epoch, 0) / o_.drop_every);
  }
  bool supervises(int t, int epoch) const { return t < supervised_steps(epoch); }
  double weight() const { return o_.weight; }

  /// The greedy sidekick's action for every item after glimpse t: the reachable view adding the
  /// most coverage to the views the item has seen so far.
  template <class Env>
  void targets(const Env& env, std::span<const std::size_t> items, int, std::span<int> out) const {
    static_assert(std::is_same_v<typename Env::actions, A>,
                  "DemonstrationSidekick: the environment's action space differs from A");
    if (items.size() != env.size() || out.size() != env.size())
      throw std::invalid_argument("DemonstrationSidekick: " + std::to_string(items.size()) +
                                  " items and " + std::to_string(out.size()) +
                                  " actions for a batch of " + std::to_string(env.size()));
    for (std::size_t b = 0; b < env.size(); ++b) out[b] = action(coverage(items[b]), env, b);
  }

  /// The greedy action for item b of `env` given its table.
  template <class Env>
  static int action(std::span<const float> coverage, const Env& env, std::size_t b) {
    SetCoverage set(coverage, views);
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a)
        if (env.visited(b, e, a)) set.add(G::view_index(e, a));
    return greedy_action<G, A>(set, env.position(b));
  }

 private:
  DemonstrationOptions o_;
  std::shared_ptr<const std::vector<float>> coverage_;  ///< shared: copies are cheap
};

}  // namespace lookaround::sidekicks
