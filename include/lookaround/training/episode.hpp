// Episode: one batch of T-glimpse episodes run forward through the model, keeping everything the
// losses and backward-through-time need; plus the helpers that turn the environment into model
// inputs and paste seen views into a prediction ("memorize views").
#pragma once

#include <span>
#include <vector>

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/nn/mse_loss.hpp"
#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/training/trainer_hooks.hpp"

namespace lookaround::training {

/// (batch, 3) proprioception (d_elev, d_azim, elevation index), as the published code feeds it.
template <class Env, class S>
void proprio_tensor(const Env& env, nn::Tensor<S>& out) {
  out.resize(static_cast<Eigen::Index>(env.size()), 3);
  for (std::size_t i = 0; i < env.size(); ++i) {
    const Proprioception p = env.proprioception(i);
    const auto r = static_cast<Eigen::Index>(i);
    out(r, 0) = static_cast<S>(p.delta_elevation);
    out(r, 1) = static_cast<S>(p.delta_azimuth);
    out(r, 2) = static_cast<S>(p.elevation);
  }
}

/// Copies every view item i has seen into its prediction (agent frame): the published
/// evaluation's "memorize views". prediction: (batch, N*M*C*H*W).
template <class Env, class S>
void paste_seen_views(const Env& env, nn::Tensor<S>& prediction) {
  using G = typename Env::geometry;
  for (std::size_t i = 0; i < env.size(); ++i)
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a) {
        if (!env.visited(i, e, a)) continue;
        const int agent_a = agent_azimuth<G>(a, env.start(i).azimuth);
        const auto view = env.viewgrids().view(i, e, a);
        S* dst = prediction.row(static_cast<Eigen::Index>(i)).data() +
                 G::view_index(e, agent_a) * G::view_size;
        for (int k = 0; k < G::view_size; ++k) dst[k] = view[k];
      }
}

template <ViewgridGeometry G, ActionSpaceType A, class S>
struct Episode {
  using Model = model::LookAroundModel<G, A, S>;
  using Env = LookAroundEnv<G, A, S>;

  int length = 0;                                ///< T
  std::vector<typename Model::StepCache> steps;  ///< one per glimpse
  std::vector<std::vector<int>> actions;         ///< T-1 rows of one action per item
  std::vector<char> from_model;                  ///< step's actions were sampled from ACT
  std::vector<char> supervised;                  ///< step's actions were demonstrated
  nn::Tensor<S> targets;                         ///< (batch, grid): truth in agent frames
  std::vector<nn::Tensor<S>> errors;             ///< T of (batch, 1): MSE after each glimpse
  std::vector<nn::Tensor<S>> shaped;             ///< T-1 of (batch, 1): sidekick rewards
  nn::Tensor<S> views, proprio;                  ///< scratch inputs
  typename Model::State zero;                    ///< the state before the first glimpse

  /// Runs T glimpses from the environment's current (reset) state. `learn_policy` asks for
  /// ACT and critic outputs; `memorize` pastes seen views into each prediction before its error
  /// is measured (evaluation only: the pasted values carry no gradient); `random_motion`
  /// replaces the exploration policy by uniform random motions (a warm-up curriculum).
  template <class Explore, class Reward, class Imitate>
  void run(Model& model, Env& env, int T, Explore& explore, Reward& reward, Imitate& imitate,
           std::span<const std::size_t> items, int epoch, Rng& rng, bool learn_policy,
           bool memorize, bool random_motion = false) {
    length = T;
    const auto B = static_cast<Eigen::Index>(env.size());
    steps.resize(static_cast<std::size_t>(T));
    errors.assign(static_cast<std::size_t>(T), nn::Tensor<S>());
    actions.assign(static_cast<std::size_t>(std::max(T - 1, 0)), std::vector<int>(env.size(), 0));
    shaped.assign(static_cast<std::size_t>(std::max(T - 1, 0)), nn::Tensor<S>::Zero(B, 1));
    from_model.assign(actions.size(), 0);
    supervised.assign(actions.size(), 0);
    targets.resize(B, G::grid_size);
    env.targets(targets.data());
    if constexpr (Reward::active) reward.begin_episode(env, items, epoch);
    std::vector<float> extra(env.size());
    for (int t = 0; t < T; ++t) {
      auto& c = steps[static_cast<std::size_t>(t)];
      views.resize(B, G::view_size);
      env.glimpses(views.data());
      proprio_tensor(env, proprio);
      const bool last = t == T - 1;
      const bool heads = !last && (learn_policy || Explore::needs_logits);
      if (t == 0) zero = model.zero_state(B);
      const auto& prev = t == 0 ? zero : steps[static_cast<std::size_t>(t - 1)].state;
      model.step(views, proprio, t, prev, c, {true, heads, heads && learn_policy});
      if (memorize) paste_seen_views(env, c.prediction);
      errors[static_cast<std::size_t>(t)] = nn::mse_per_row(c.prediction, targets);
      if (last) break;
      auto& act = actions[static_cast<std::size_t>(t)];
      if constexpr (Imitate::active) {
        if (imitate.supervises(t, epoch)) {
          imitate.targets(env, items, t, act);
          supervised[static_cast<std::size_t>(t)] = 1;
        }
      }
      if (!supervised[static_cast<std::size_t>(t)]) {
        const policies::Choice<Env, S> choice{env, heads ? &c.logits : nullptr, t, T};
        if (random_motion) {
          for (int& a : act) a = uniform_int(rng, A::size);
        } else {
          explore.choose(choice, act, rng);
          from_model[static_cast<std::size_t>(t)] = Explore::learned;
        }
      }
      env.step(act);
      if constexpr (Reward::active) {
        std::fill(extra.begin(), extra.end(), 0.0f);
        reward.rewards(env, t, extra);
        for (Eigen::Index b = 0; b < B; ++b)
          shaped[static_cast<std::size_t>(t)](b, 0) =
              static_cast<S>(extra[static_cast<std::size_t>(b)]);
      }
    }
  }

  /// Mean over the batch of the error after the last glimpse.
  double final_error() const { return static_cast<double>(errors.back().mean()); }
};

}  // namespace lookaround::training
