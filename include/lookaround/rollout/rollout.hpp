// Rollout: T glimpses of a batch of episodes through one model under any exploration policy, the
// one glimpse loop of training, validation, evaluation and transfer. It keeps every glimpse's
// caches (backpropagation through time needs them) and, as asked, the errors after each glimpse.
#pragma once

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/core/stop.hpp"
#include "lookaround/env/look_around_env.hpp"
#include "lookaround/model/completion_model.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/nn/mse_loss.hpp"
#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/rollout/hooks.hpp"
#include "lookaround/rollout/model_inputs.hpp"

namespace lookaround::rollout {

/// Which glimpses run DECODE (the costly part): training and evaluation need every one, pose
/// estimation only the last, a trunk's states none.
enum class Decode { every_step, last_step, never };

/// A rollout's glimpses and what it keeps.
struct RolloutOptions {
  int glimpses = 4;  ///< T
  Decode decode = Decode::every_step;
  /// Paste seen views into each decoded prediction before its error (evaluation's "memorize
  /// views"; the pasted values carry no gradient).
  bool memorize = false;
  bool errors = true;  ///< the MSE of each decoded prediction against the truth
  /// ACT and critic outputs at every glimpse but the last (a policy that learns); ACT alone is
  /// computed whenever the policy needs logits.
  bool learn_policy = false;
  /// Uniform random motions in place of the policy (the warm-up curriculum); demonstrated steps
  /// still follow the demonstration.
  bool random_motion = false;
  int epoch = 0;  ///< passed to the hooks (sidekick schedules)
  /// The steps keep what backward needs; off for episodes that only measure (evaluation,
  /// validation), whose layers then copy nothing into caches (StepParts::keep_caches).
  bool keep_caches = true;
  /// Training: > 0 runs each decoded glimpse's DECODE backward right after its forward, for
  /// this weight (LossOptions::lambda_rec) times the MSE against the targets, and hands the
  /// glimpse's DECODE caches and prediction on to the next glimpse: DECODE's caches are most of
  /// a training step's memory, and one glimpse's set then serves all T. The model's parameter
  /// gradients must be zeroed before the run (DECODE's accumulate during it); backpropagate then
  /// uses the gradient each glimpse left for h. Needs `errors`.
  double eager_reconstruction_weight = 0;
};

/// T glimpses of a batch of episodes through one model under any policy. M: any
/// model::CompletionModel of the same geometry, actions and scalar (default: the 2019 model).
template <ViewgridGeometry G, ActionSpaceType A, class S, class M = model::LookAroundModel<G, A, S>>
struct Rollout {
  static_assert(model::CompletionModel<M>,
                "Rollout: M must satisfy lookaround::model::CompletionModel");
  static_assert(!model::CompletionModel<M> || model::CompletionModelOf<M, G, A, S>,
                "Rollout: the model's geometry, actions and Scalar must be the rollout's");
  using Model = M;
  using Env = LookAroundEnv<G, A, S>;
  using Tensor = nn::Tensor<S>;

  int length = 0;                                ///< T
  std::vector<typename Model::StepCache> steps;  ///< one per glimpse
  std::vector<std::vector<int>> actions;         ///< T-1 rows of one action per item
  std::vector<char> from_model;                  ///< step's actions were sampled from ACT
  std::vector<char> supervised;                  ///< step's actions were demonstrated
  Tensor targets;                                ///< (batch, grid): truth in agent frames
  std::vector<Tensor> errors;  ///< T of (batch, 1): MSE after each decoded glimpse, else empty
  std::vector<Tensor> shaped;  ///< T-1 of (batch, 1): the reward hook's rewards
  /// A second model stepping on the same glimpses (transfer's model A trunk), no heads; null:
  /// none. Its caches are `observed`.
  Model* observer = nullptr;
  std::vector<typename Model::StepCache> observed;
  /// The asymmetric critic's view of the episode's viewgrids (ModelOptions::
  /// critic_full_observation), encoded once per training episode: `has_panorama`. Evaluation
  /// and transfer, which compute no critic, never encode it.
  typename Model::Panorama panorama;
  bool has_panorama = false;
  /// The run's RolloutOptions::eager_reconstruction_weight (0: not eager). When eager, DECODE's
  /// backward is done and only the last decoded glimpse still holds its prediction.
  double eager_weight = 0;
  Tensor views, proprio, d_prediction;  ///< scratch inputs, the eager decoder's gradient
  typename Model::State zero;           ///< the state before the first glimpse

  /// Runs o.glimpses glimpses from the environment's current (reset) state with no hooks.
  template <class Policy>
  void run(Model& model, Env& env, Policy& policy, Rng& rng, const RolloutOptions& o) {
    NoRewardShaping reward;
    NoImitation imitate;
    run(model, env, policy, rng, o, reward, imitate, {});
  }

  /// The same with a reward hook and a demonstration hook; `items` are the batch's indices into
  /// the split the hooks' tables were made from.
  template <class Policy, class Reward, class Imitate>
  void run(Model& model, Env& env, Policy& policy, Rng& rng, const RolloutOptions& o,
           Reward& reward, Imitate& imitate, std::span<const std::size_t> items) {
    static_assert(policies::ExplorationPolicy<Policy, Env, S>,
                  "Rollout: the policy must satisfy lookaround::policies::ExplorationPolicy");
    static_assert(RewardShaper<Reward, Env>, "Rollout: Reward must satisfy RewardShaper");
    static_assert(Imitation<Imitate, Env>, "Rollout: Imitate must satisfy Imitation");
    throw_if_stop_requested();  // a host's Ctrl-C (core/stop.hpp): between batches, cheaply
    const int T = o.glimpses;
    if (T < 1)
      throw std::invalid_argument("Rollout: glimpses must be >= 1, got " + std::to_string(T));
    length = T;
    // The frame of the targets and of the proprioception is the model's (ModelOptions).
    env.set_known_elevation(model.options().known_elevation);
    if (observer && observer->options().known_elevation != model.options().known_elevation)
      throw std::invalid_argument(
          "Rollout: the observer and the model disagree on ModelOptions::known_elevation");
    const auto B = static_cast<Eigen::Index>(env.size());
    const auto moves = static_cast<std::size_t>(T - 1);
    steps.resize(static_cast<std::size_t>(T));
    observed.resize(observer ? static_cast<std::size_t>(T) : 0);
    errors.assign(static_cast<std::size_t>(T), Tensor());
    actions.assign(moves, std::vector<int>(env.size(), 0));
    shaped.assign(moves, Tensor::Zero(B, 1));
    from_model.assign(moves, 0);
    supervised.assign(moves, 0);
    // The critic runs on every glimpse but the last when the policy learns.
    has_panorama = o.learn_policy && T > 1 && model.options().critic_full_observation;
    if (o.errors || has_panorama) {
      targets.resize(B, G::grid_size);
      env.targets(targets.data());
    }
    if (has_panorama) model.encode_panorama(targets, panorama);  // the target's frame
    if constexpr (Reward::active) reward.begin_episode(env, items, o.epoch);
    std::vector<S> extra(env.size());
    eager_weight = o.eager_reconstruction_weight;
    const bool eager = eager_weight > 0;
    if (eager && !o.errors)
      throw std::invalid_argument(
          "Rollout: eager_reconstruction_weight needs errors (the targets)");
    for (int t = 0; t < T; ++t) {
      const auto k = static_cast<std::size_t>(t);
      auto& c = steps[k];
      views.resize(B, G::view_size);
      env.glimpses(views.data());
      proprio_tensor(env, proprio);
      const bool last = t == T - 1;
      const bool heads = !last && (o.learn_policy || Policy::needs_logits);
      // A policy that reads the model's view scores needs every glimpse but the last decoded.
      const bool decode = o.decode == Decode::every_step ||
                          (last && o.decode == Decode::last_step) ||
                          (policies::needs_view_scores<Policy>() && !last && !o.random_motion);
      if (t == 0) zero = model.zero_state(B);
      // Eager: the previous glimpse's DECODE buffers are free again (the last glimpse's, at
      // t = 0, from the previous run), so this glimpse reuses them instead of its own set.
      if (eager && decode && T > 1) {
        auto& spare = steps[t == 0 ? steps.size() - 1 : k - 1];
        std::swap(c.decode, spare.decode);
        std::swap(c.prediction, spare.prediction);
      }
      model.step(views, proprio, t, t == 0 ? zero : steps[k - 1].state, c,
                 {decode, heads, heads && o.learn_policy, o.keep_caches},
                 has_panorama ? &panorama : nullptr);
      if (observer)
        observer->step(views, proprio, t, t == 0 ? zero : observed[k - 1].state, observed[k],
                       {false, false, false});
      if (decode && o.memorize) paste_seen_views(env, c.prediction);
      if (decode && o.errors) errors[k] = nn::mse_per_row(c.prediction, targets);
      if (eager && decode) {
        nn::mse_loss(c.prediction, targets, d_prediction, o.eager_reconstruction_weight);
        model.backward_decoder(c, d_prediction);
      }
      if (last) break;
      auto& act = actions[k];
      if constexpr (Imitate::active) {
        if (imitate.supervises(t, o.epoch)) {
          imitate.targets(env, items, t, act);
          supervised[k] = 1;
        }
      }
      if (!supervised[k]) {
        if (o.random_motion) {
          for (int& a : act) a = uniform_int(rng, A::size);
        } else {
          // A model's view scores reach the policy when this glimpse decoded (none: null).
          const Tensor* scores = nullptr;
          if constexpr (model::HasViewScores<M>)
            if (decode) scores = &c.view_scores;
          const policies::Choice<Env, S> choice{env, heads ? &c.logits : nullptr, t, T, scores};
          policy.choose(choice, act, rng);
          from_model[k] = Policy::learned;
        }
      }
      env.step(act);
      if constexpr (Reward::active) {
        std::fill(extra.begin(), extra.end(), S(0));
        reward.rewards(env, t, std::span<S>(extra));
        for (Eigen::Index b = 0; b < B; ++b) shaped[k](b, 0) = extra[static_cast<std::size_t>(b)];
      }
    }
  }

  /// Mean over the batch of the error after the last glimpse.
  double final_error() const { return static_cast<double>(errors.back().mean()); }

  /// The aggregated state h after glimpse t (0-based), (batch, hidden): the observer's when
  /// there is one (transfer's model A), else the model's.
  const Tensor& state(int t) const {
    const auto k = static_cast<std::size_t>(t);
    return observer ? observed.at(k).state.h : steps.at(k).state.h;
  }
};

}  // namespace lookaround::rollout
