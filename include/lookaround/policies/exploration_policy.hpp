// The ExplorationPolicy concept: who chooses the camera motions during an episode. The learned
// policy samples from the model's ACT output; baselines (random, large-action, peek-saliency,
// horizon sweep, demonstrations) choose by rule, some with full observability of the viewgrid.
#pragma once

#include <concepts>
#include <span>

#include "lookaround/core/random.hpp"
#include "lookaround/env/look_around_env.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::policies {

/// What a policy may look at when it chooses the motions after glimpse `t` (0-based).
template <class Env, class S>
struct Choice {
  const Env& env;               ///< the batch's environment (full viewgrids: training only)
  const nn::Tensor<S>* logits;  ///< the model's ACT logits at this glimpse, or null
  int t;                        ///< glimpses taken so far minus one
  int episode_length;           ///< T
  /// The model's score of every view after this glimpse, (batch, N*M) in the agent's frame
  /// (model::HasViewScores), or null: the model has none or this glimpse did not decode.
  const nn::Tensor<S>* view_scores = nullptr;
};

/// A policy provides
///   static constexpr bool learned;  true when its actions are the model's (policy gradient
///                                   applies to them), false for rule-based motions;
///   static constexpr bool needs_logits;  true when choose() reads choice.logits;
///   void choose(const Choice<Env, S>&, std::span<int> actions, Rng&);  one action per item;
/// and may provide
///   static constexpr bool needs_view_scores;  true when choose() reads choice.view_scores
///                                   (Rollout then decodes every glimpse but the last).
template <class P, class Env, class S>
concept ExplorationPolicy = requires(P& p, const Choice<Env, S>& c, std::span<int> out, Rng& rng) {
  { P::learned } -> std::convertible_to<bool>;
  { P::needs_logits } -> std::convertible_to<bool>;
  p.choose(c, out, rng);
};

/// Whether a policy reads Choice::view_scores (P::needs_view_scores, false when absent).
template <class P>
constexpr bool needs_view_scores() {
  if constexpr (requires { P::needs_view_scores; })
    return static_cast<bool>(P::needs_view_scores);
  else
    return false;
}

}  // namespace lookaround::policies
