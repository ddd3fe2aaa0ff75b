// TransferEpisode: one batch of episodes in which an agent (model B) chooses the motions with any
// exploration policy and a task model's trunk (model A) sees the same glimpses and proprioception.
// Every glimpse's caches are kept, so a policy trained on a task's reward can backpropagate.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/training/episode.hpp"

namespace lookaround::transfer {

template <ViewgridGeometry G, ActionSpaceType A, class S>
struct TransferEpisode {
  using Model = model::LookAroundModel<G, A, S>;
  using Env = LookAroundEnv<G, A, S>;
  using Tensor = nn::Tensor<S>;

  int length = 0;                                ///< T
  bool shared = true;                            ///< model A's trunk is model B itself
  std::vector<typename Model::StepCache> agent;  ///< model B, one cache per glimpse
  std::vector<typename Model::StepCache> task;   ///< model A's trunk (empty when shared)
  std::vector<std::vector<int>> actions;         ///< T - 1 rows of one action per item
  Tensor views, proprio;
  typename Model::State zero;

  /// Runs T glimpses from the environment's current (reset) state. `task_trunk` null (or equal
  /// to `agent_model`) means model A's trunk is the agent itself, run once. `heads` asks for B's
  /// ACT and critic outputs at every glimpse but the last (training a policy); `decode_last` for
  /// B's reconstruction after the last glimpse (pose estimation).
  template <class Policy>
  void run(Model& agent_model, Model* task_trunk, Env& env, int T, Policy& policy, Rng& rng,
           bool heads, bool decode_last) {
    static_assert(policies::ExplorationPolicy<Policy, Env, S>,
                  "TransferEpisode: the policy must satisfy policies::ExplorationPolicy");
    if (T < 1)
      throw std::invalid_argument("TransferEpisode: T must be >= 1, got " + std::to_string(T));
    length = T;
    Model& trunk = task_trunk ? *task_trunk : agent_model;
    shared = &trunk == &agent_model;
    const auto B = static_cast<Eigen::Index>(env.size());
    agent.resize(static_cast<std::size_t>(T));
    task.resize(shared ? 0 : static_cast<std::size_t>(T));
    actions.assign(static_cast<std::size_t>(T - 1), std::vector<int>(env.size(), 0));
    zero = agent_model.zero_state(B);
    for (int t = 0; t < T; ++t) {
      const auto k = static_cast<std::size_t>(t);
      const bool last = t == T - 1;
      views.resize(B, G::view_size);
      env.glimpses(views.data());
      training::proprio_tensor(env, proprio);
      const bool act = !last && (heads || Policy::needs_logits);
      agent_model.step(views, proprio, t, t == 0 ? zero : agent[k - 1].state, agent[k],
                       {last && decode_last, act, !last && heads});
      if (!shared)
        trunk.step(views, proprio, t, t == 0 ? zero : task[k - 1].state, task[k],
                   {false, false, false});
      if (last) break;
      const policies::Choice<Env, S> choice{env, act ? &agent[k].logits : nullptr, t, T};
      policy.choose(choice, actions[k], rng);
      env.step(actions[k]);
    }
  }

  /// Model A's aggregated state h after glimpse t (0-based), (batch, hidden).
  const Tensor& task_state(int t) const {
    const auto k = static_cast<std::size_t>(t);
    return shared ? agent.at(k).state.h : task.at(k).state.h;
  }
};

}  // namespace lookaround::transfer
