// DemonstrationPolicy: the coverage-greedy sidekick as an exploration policy of its own (a
// baseline with full observability). It recognises each viewgrid of a batch by its content, so
// it needs nothing beyond what every exploration policy is given.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/sidekicks/one_view_cache.hpp"
#include "lookaround/sidekicks/set_coverage.hpp"

namespace lookaround::sidekicks {

/// Satisfies policies::ExplorationPolicy (learned = false). Register every split it will see
/// (e.g. train and val when a Trainer uses it) with add(); copies share the registered tables.
template <ViewgridGeometry G, ActionSpaceType A = paper_actions>
class DemonstrationPolicy {
 public:
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  static constexpr int views = G::views;

  /// mean: the per-channel mean the environments' viewgrids were preprocessed with.
  explicit DemonstrationPolicy(const std::array<double, G::channels>& mean)
      : shared_(std::make_shared<Shared>()) {
    shared_->mean = mean;
  }

  /// Registers the viewgrids of a split with their one-view tables.
  void add(const ViewgridBatch<G, std::uint8_t>& viewgrids, const OneViewTables<G>& tables,
           CoverageNormalization norm = CoverageNormalization::all_pairs) {
    if (tables.count != viewgrids.size())
      throw std::invalid_argument("DemonstrationPolicy::add: tables for " +
                                  std::to_string(tables.count) + " viewgrids, the split has " +
                                  std::to_string(viewgrids.size()));
    for (std::size_t i = 0; i < viewgrids.size(); ++i) {
      const std::uint64_t key = hash(viewgrids.grid(i).data());
      if (shared_->index.count(key)) continue;  // the same viewgrid twice: same tables
      shared_->index[key] = shared_->tables.size() / (views * views);
      const auto c = tables.coverage(i, norm);
      shared_->tables.insert(shared_->tables.end(), c.begin(), c.end());
    }
  }
  std::size_t size() const { return shared_->index.size(); }

  template <class Env, class S>
  void choose(const policies::Choice<Env, S>& c, std::span<int> actions, Rng&) {
    static_assert(std::is_same_v<typename Env::actions, A>,
                  "DemonstrationPolicy: the environment's action space differs from A");
    const Env& env = c.env;
    if (actions.size() != env.size())
      throw std::invalid_argument("DemonstrationPolicy: " + std::to_string(actions.size()) +
                                  " actions for a batch of " + std::to_string(env.size()));
    // Recognise the batch's viewgrids at the first glimpse (and for any other environment).
    if (c.t == 0 || env_ != &env || tables_of_.size() != env.size()) {
      env_ = &env;
      tables_of_.resize(env.size());
      std::vector<std::uint8_t> bytes(G::grid_size);
      for (std::size_t b = 0; b < env.size(); ++b) {
        const auto grid = env.viewgrids().grid(b);
        for (int k = 0; k < G::grid_size; ++k) {
          const int ch = (k / G::pixels) % G::channels;
          const double v =
              static_cast<double>(grid[k]) * 255.0 + shared_->mean[static_cast<std::size_t>(ch)];
          bytes[static_cast<std::size_t>(k)] =
              static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
        }
        const auto it = shared_->index.find(hash(bytes.data()));
        if (it == shared_->index.end())
          throw std::invalid_argument("DemonstrationPolicy: viewgrid " + std::to_string(b) +
                                      " of the batch is in no split given to add()");
        tables_of_[b] = it->second;
      }
    }
    const std::size_t per = static_cast<std::size_t>(views) * views;
    for (std::size_t b = 0; b < env.size(); ++b) {
      SetCoverage set(std::span<const float>(shared_->tables).subspan(tables_of_[b] * per, per),
                      views);
      for (int e = 0; e < G::elevations; ++e)
        for (int a = 0; a < G::azimuths; ++a)
          if (env.visited(b, e, a)) set.add(G::view_index(e, a));
      actions[b] = greedy_action<G, A>(set, env.position(b));
    }
  }

 private:
  static std::uint64_t hash(const std::uint8_t* grid) {
    Fingerprint f;
    f.bytes(grid, G::grid_size);
    return f.value();
  }
  struct Shared {
    std::array<double, G::channels> mean{};
    std::unordered_map<std::uint64_t, std::size_t> index;  ///< content hash -> table
    std::vector<float> tables;                             ///< V * V per registered viewgrid
  };
  std::shared_ptr<Shared> shared_;
  const void* env_ = nullptr;
  std::vector<std::size_t> tables_of_;  ///< per batch item: its table
};

}  // namespace lookaround::sidekicks
