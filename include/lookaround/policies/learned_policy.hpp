// LearnedPolicy: the look-around agent's own motions, drawn from the model's ACT distribution
// (sampled in training; sampled or greedy at test time).
#pragma once

#include <span>
#include <stdexcept>

#include "lookaround/nn/categorical.hpp"
#include "lookaround/policies/exploration_policy.hpp"

namespace lookaround::policies {

/// The agent's own motions, drawn from ACT (sampled, or greedy at test time).
struct LearnedPolicy {
  static constexpr bool learned = true;
  static constexpr bool needs_logits = true;
  /// Take the most probable action instead of sampling.
  bool greedy = false;

  template <class Env, class S>
  void choose(const Choice<Env, S>& c, std::span<int> actions, Rng& rng) const {
    if (!c.logits) throw std::logic_error("LearnedPolicy: the model's logits were not computed");
    const nn::Categorical<S> dist(*c.logits);
    const std::vector<int> chosen = greedy ? dist.argmax() : dist.sample(rng);
    std::copy(chosen.begin(), chosen.end(), actions.begin());
  }
};

}  // namespace lookaround::policies
