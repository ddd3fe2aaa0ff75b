// PeekSaliencyPolicy: the paper's `peek-saliency` baseline. It peeks at every view within reach
// (full observability, an advantage no other method has) and moves to the most salient one it has
// not visited yet; saliency is graph-based visual saliency computed on each view itself.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lookaround/core/fingerprint.hpp"
#include "lookaround/core/parallel.hpp"
#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/saliency/graph_saliency.hpp"

namespace lookaround::policies {

/// Among the views the action space reaches, the unvisited one with the highest saliency score;
/// ties go to the lowest action index. When every reachable view has been seen, the most salient
/// reachable view other than the current one (so the camera keeps moving), else no motion.
/// Scores are computed once per distinct viewgrid (cached by content) at the first glimpse.
class PeekSaliencyPolicy {
 public:
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  /// Cached viewgrids before the cache is emptied (bounds memory on long evaluations).
  static constexpr std::size_t max_cached = 1 << 14;

  /// For views that are x / 255 (no mean subtracted).
  PeekSaliencyPolicy() = default;
  /// `mean`: the per-channel mean (0-255) the environment's views were centred with
  /// (preprocess() gives (x - mean) / 255), e.g. Dataset::mean(); empty means none.
  explicit PeekSaliencyPolicy(std::vector<double> mean, saliency::SaliencyOptions options = {})
      : mean_(std::move(mean)), saliency_(options) {}

  template <class Env, class S>
  void choose(const Choice<Env, S>& c, std::span<int> actions, Rng&) {
    using G = typename Env::geometry;
    using A = typename Env::actions;
    if (actions.size() != c.env.size())
      throw std::invalid_argument("PeekSaliencyPolicy: " + std::to_string(actions.size()) +
                                  " actions for a batch of " + std::to_string(c.env.size()));
    if (c.t == 0 || &c.env.viewgrids() != batch_ || scores_.size() != c.env.size()) refresh(c.env);
    for (std::size_t i = 0; i < actions.size(); ++i) {
      const GridPosition here = c.env.position(i);
      const std::vector<double>& s = *scores_[i];
      int best = -1, fallback = -1;
      double best_s = 0, fallback_s = 0;
      for (int a = 0; a < A::size; ++a) {
        const GridPosition to = A::template move<G>(here, a);
        const double v = s[static_cast<std::size_t>(G::view_index(to.elevation, to.azimuth))];
        if (!c.env.visited(i, to.elevation, to.azimuth)) {
          if (best < 0 || v > best_s) best = a, best_s = v;
        } else if (!(to == here) && (fallback < 0 || v > fallback_s)) {
          fallback = a, fallback_s = v;
        }
      }
      actions[i] = best >= 0 ? best : (fallback >= 0 ? fallback : A::no_motion());
    }
  }

  /// Saliency score of every view (row-major N x M, absolute azimuths) of the item i of the batch
  /// last seen by choose().
  const std::vector<double>& view_scores(std::size_t i) const { return *scores_.at(i); }

  /// Scores of every view of one viewgrid (N*M*C*H*W preprocessed values).
  template <ViewgridGeometry G, class S>
  std::vector<double> score_viewgrid(const S* grid, const saliency::GraphSaliency& gbvs) const {
    if (!mean_.empty() && mean_.size() != static_cast<std::size_t>(G::channels))
      throw std::invalid_argument("PeekSaliencyPolicy: " + std::to_string(mean_.size()) +
                                  " channel means for views of " + std::to_string(G::channels) +
                                  " channels");
    std::vector<double> out(static_cast<std::size_t>(G::views)), view(G::view_size);
    for (int v = 0; v < G::views; ++v) {
      const S* src = grid + static_cast<std::size_t>(v) * G::view_size;
      for (int k = 0; k < G::view_size; ++k) {
        const double shift = mean_.empty() ? 0.0 : mean_[static_cast<std::size_t>(k / G::pixels)];
        view[static_cast<std::size_t>(k)] = static_cast<double>(src[k]) + shift / 255.0;
      }
      out[static_cast<std::size_t>(v)] = gbvs(view.data(), G::channels, G::height, G::width).score;
    }
    return out;
  }

 private:
  template <class Env>
  void refresh(const Env& env) {
    using G = typename Env::geometry;
    const auto& grids = env.viewgrids();
    using S = std::remove_cvref_t<decltype(*grids.data())>;
    std::vector<std::uint64_t> keys(env.size());
    for (std::size_t i = 0; i < env.size(); ++i)
      keys[i] = fingerprint_bytes(grids.grid(i).data(), sizeof(S) * G::grid_size);
    if (cache_.size() + env.size() > max_cached) cache_.clear();
    // New viewgrids get an entry first (the map's nodes never move), filled in parallel; a
    // viewgrid repeated in the batch (one per start view) is scored once.
    std::vector<std::pair<std::size_t, std::vector<double>*>> todo;
    for (std::size_t i = 0; i < env.size(); ++i) {
      auto& entry = cache_[keys[i]];
      if (entry.empty()) {
        entry.assign(static_cast<std::size_t>(G::views), 0.0);
        todo.emplace_back(i, &entry);
      }
    }
    try {
      parallel_for(0, static_cast<std::ptrdiff_t>(todo.size()),
                   [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
                     const saliency::GraphSaliency gbvs = saliency_;  // its own proximity cache
                     for (std::ptrdiff_t k = lo; k < hi; ++k) {
                       const auto& [item, out] = todo[static_cast<std::size_t>(k)];
                       *out = score_viewgrid<G, S>(grids.grid(item).data(), gbvs);
                     }
                   });
    } catch (...) {
      cache_.clear();  // no half-filled entries survive
      scores_.clear();
      batch_ = nullptr;
      throw;
    }
    scores_.resize(env.size());
    for (std::size_t i = 0; i < env.size(); ++i) scores_[i] = &cache_.at(keys[i]);
    batch_ = &grids;
  }

  std::vector<double> mean_;
  saliency::GraphSaliency saliency_;
  std::map<std::uint64_t, std::vector<double>> cache_;
  std::vector<const std::vector<double>*> scores_;
  const void* batch_ = nullptr;
};

}  // namespace lookaround::policies
