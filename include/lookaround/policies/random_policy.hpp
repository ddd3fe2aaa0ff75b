// RandomPolicy: uniformly random motions (the rnd-actions baseline).
#pragma once

#include <span>

#include "lookaround/policies/exploration_policy.hpp"

namespace lookaround::policies {

/// Uniformly random motions (the rnd-actions baseline).
struct RandomPolicy {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  template <class Env, class S>
  void choose(const Choice<Env, S>&, std::span<int> actions, Rng& rng) const {
    for (int& a : actions) a = uniform_int(rng, Env::actions::size);
  }
};

}  // namespace lookaround::policies
