// AttentionEntropyPolicy: AME's glimpse selection (Pardyl, Rypeść, Kurzejamski, Zieliński,
// Trzciński, "Active Visual Exploration Based on Attention-Map Entropy", IJCAI 2023), ported to
// the look-around protocol: no reinforcement learning, the next view is where the completion
// model's decoder is least certain what to attend to.
#pragma once

#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "lookaround/policies/exploration_policy.hpp"

namespace lookaround::policies {

/// Among the views the action space reaches, the unvisited one whose view score is highest; ties
/// go to the lowest action index. When every reachable view has been seen, the highest-scored
/// reachable view other than the current one (the camera keeps moving), else no motion.
///
/// The scores are the model's (Choice::view_scores, one per view in the agent's frame):
/// model::MaskedCompletionModel fills them with the entropy of its last decoder block's
/// attention rows, averaged over each view's patch tokens, which is AME's signal. AME picks any
/// patch of the panorama; here, as for every method of the protocol, a motion reaches only the
/// action space's neighbourhood, so the policy takes the best view within reach. A model without
/// view scores (the 2019 LookAroundModel) cannot run it: choose() says so.
class AttentionEntropyPolicy {
 public:
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  /// Rollout decodes every glimpse but the last for it, whatever RolloutOptions::decode says
  /// (the scores come from DECODE).
  static constexpr bool needs_view_scores = true;

  template <class Env, class S>
  void choose(const Choice<Env, S>& c, std::span<int> actions, Rng&) const {
    using G = typename Env::geometry;
    using A = typename Env::actions;
    if (actions.size() != c.env.size())
      throw std::invalid_argument("AttentionEntropyPolicy: " + std::to_string(actions.size()) +
                                  " actions for a batch of " + std::to_string(c.env.size()));
    if (!c.view_scores)
      throw std::invalid_argument(
          "AttentionEntropyPolicy: the glimpse has no view scores: the completion model must "
          "provide them (model::MaskedCompletionModel does, the 2019 LookAroundModel does not) "
          "and the glimpse must have decoded");
    const auto& scores = *c.view_scores;
    if (scores.rows() != static_cast<Eigen::Index>(c.env.size()) || scores.cols() != G::views)
      throw std::invalid_argument(
          "AttentionEntropyPolicy: view scores are (" + std::to_string(scores.rows()) + ", " +
          std::to_string(scores.cols()) + "), expected (" + std::to_string(c.env.size()) + ", " +
          std::to_string(G::views) + ")");
    if (!scores.allFinite())
      throw std::invalid_argument("AttentionEntropyPolicy: the view scores hold NaN or infinity");
    for (std::size_t i = 0; i < actions.size(); ++i) {
      const GridPosition here = c.env.position(i);
      const auto row = static_cast<Eigen::Index>(i);
      int best = -1, fallback = -1;
      double best_s = 0, fallback_s = 0;
      for (int a = 0; a < A::size; ++a) {
        const GridPosition to = A::template move<G>(here, a);
        const GridPosition agent = c.env.to_agent_frame(i, to);
        const double v =
            static_cast<double>(scores(row, G::view_index(agent.elevation, agent.azimuth)));
        if (!c.env.visited(i, to.elevation, to.azimuth)) {
          if (best < 0 || v > best_s) best = a, best_s = v;
        } else if (!(to == here) && (fallback < 0 || v > fallback_s)) {
          fallback = a, fallback_s = v;
        }
      }
      actions[i] = best >= 0 ? best : (fallback >= 0 ? fallback : A::no_motion());
    }
  }
};

}  // namespace lookaround::policies
