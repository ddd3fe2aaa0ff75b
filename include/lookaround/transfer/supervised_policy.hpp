// The `supervised` reference policy: a look-around model's ACT trained by actor-critic with the
// task's own reward (the negative task loss after the last glimpse), every other part frozen.
// Started from a copy of model A's trunk, its state is model A's, so model A scores its glimpses.
#pragma once

#include <cstdint>
#include <functional>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/shuffle.hpp"
#include "lookaround/nn/categorical.hpp"
#include "lookaround/optim/adam.hpp"
#include "lookaround/optim/clip_grad_norm.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/training/actor_critic_loss.hpp"
#include "lookaround/transfer/pose_estimation.hpp"
#include "lookaround/transfer/task_model.hpp"

namespace lookaround::transfer {

/// How the `supervised` reference policy is trained.
struct SupervisedOptions {
  int episode_length = 4;
  int batch_size = 32;
  int iterations = 200;
  double lr = 1e-3;  ///< ACT and critic
  double critic_coeff = 1e-2;
  double entropy_coeff = 1e-3;
  bool normalize_advantage = true;  ///< divide advantages by their batch standard deviation
  double max_grad_norm = 10.0;
  std::uint64_t seed = 1;
  /// Called after every iteration with (iteration, iterations, mean reward of the batch).
  std::function<void(int, int, double)> progress;
};

/// The reward after the last glimpse, one per item: (batch, 1).
template <ViewgridGeometry G, ActionSpaceType A, class S, class M = model::LookAroundModel<G, A, S>>
using EpisodeReward = std::function<nn::Tensor<S>(
    const rollout::Rollout<G, A, S, M>&, LookAroundEnv<G, A, S>&, std::span<const std::size_t>)>;

/// -loss of model A's head of task k after T glimpses, on the items' labels in `split`. The
/// episode's state is model A's (the policy model is a copy of model A's trunk).
template <ViewgridGeometry G, ActionSpaceType A, class S, class M>
EpisodeReward<G, A, S, M> task_reward(TaskModel<G, A, S, M>& task, std::size_t k,
                                      const DatasetSplit<G>& split, int T) {
  const TaskSpec spec = task.tasks().at(k);
  const std::vector<float>& labels = split.label(spec.label);
  return [&task, k, spec, &labels, T](const rollout::Rollout<G, A, S, M>& ep,
                                      LookAroundEnv<G, A, S>&, std::span<const std::size_t> items) {
    nn::Tensor<S> out;
    task.outputs(k, T, ep.state(T - 1), out);
    std::vector<float> y;
    for (std::size_t i : items) y.push_back(labels.at(i));
    return nn::Tensor<S>(-task_loss(spec, out, y));
  };
}

/// -(mean pose error in degrees, azimuth + elevation) / 180 of the policy model's own
/// reconstruction after the last glimpse, seen views pasted in (needs decode_last).
template <ViewgridGeometry G, ActionSpaceType A, class S, class M = model::LookAroundModel<G, A, S>>
EpisodeReward<G, A, S, M> pose_reward() {
  return [](const rollout::Rollout<G, A, S, M>& ep, LookAroundEnv<G, A, S>& env,
            std::span<const std::size_t>) {
    nn::Tensor<S> rec = ep.steps.back().prediction, truth;
    rollout::paste_seen_views(env, rec);
    truth.resize(rec.rows(), G::grid_size);
    env.targets(truth.data());
    nn::Tensor<S> r(rec.rows(), 1);
    for (Eigen::Index b = 0; b < rec.rows(); ++b) {
      const PoseError e = mean_pose_error<G>(rec.row(b).data(), truth.row(b).data());
      r(b, 0) = static_cast<S>(-(e.azimuth_deg + e.elevation_deg) / 180.0);
    }
    return r;
  };
}

/// Trains `policy_model`'s ACT and critic (everything else frozen, every BatchNorm in evaluation
/// mode so the state matches model A's) with REINFORCE on `reward`, the critic as baseline.
/// Returns the mean reward of every iteration. `decode_last`: the reward reads the model's
/// reconstruction.
template <ViewgridGeometry G, ActionSpaceType A, class S, model::CompletionModel M>
std::vector<double> train_supervised_policy(M& policy_model, const DatasetSplit<G>& train,
                                            const std::array<double, G::channels>& mean,
                                            const EpisodeReward<G, A, S, M>& reward,
                                            bool decode_last, const SupervisedOptions& o) {
  using Env = LookAroundEnv<G, A, S>;
  using Tensor = nn::Tensor<S>;
  using model::Part;
  const int T = o.episode_length;
  if (T < 2) throw std::invalid_argument("train_supervised_policy: T must be >= 2 (no motion)");
  if (o.batch_size < 2 || train.size() < static_cast<std::size_t>(o.batch_size))
    throw std::invalid_argument(
        "train_supervised_policy: need a batch of >= 2 items and a "
        "training split at least that large");
  for (Part p : {Part::sense, Part::fuse, Part::aggregate, Part::decode})
    policy_model.set_frozen(p, true);
  policy_model.set_frozen(Part::act, false);
  policy_model.set_frozen(Part::critic, false);
  policy_model.set_training(false);
  nn::ParameterList<S> params = policy_model.parameters(Part::act);
  nn::append_parameters(params, policy_model.parameters(Part::critic));
  optim::Adam<S> adam(params, o.lr);
  Rng rng(o.seed);
  policies::LearnedPolicy sample;  // sampled motions while training
  rollout::Rollout<G, A, S, M> ep;
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.decode = decode_last ? rollout::Decode::last_step : rollout::Decode::never;
  ro.errors = false;
  ro.learn_policy = true;
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::size_t next = order.size();
  std::vector<double> history;
  Tensor adv, wlogp, went, d_logits, d_value, dh, dc;
  const auto B = static_cast<Eigen::Index>(o.batch_size);
  const S inv_b = S(1) / static_cast<S>(B);
  for (int it = 0; it < o.iterations; ++it) {
    if (next + static_cast<std::size_t>(B) > order.size()) {
      shuffle(order, rng);
      next = 0;
    }
    const std::vector<std::size_t> items(order.begin() + static_cast<std::ptrdiff_t>(next),
                                         order.begin() + static_cast<std::ptrdiff_t>(next) + B);
    next += static_cast<std::size_t>(B);
    const auto batch = preprocess<S>(train.viewgrids.select(items), mean);
    Env env(batch);
    env.reset(rng);
    ep.run(policy_model, env, sample, rng, ro);
    const Tensor R = reward(ep, env, items);
    if (R.rows() != B || R.cols() != 1)
      throw std::invalid_argument("train_supervised_policy: the reward must be (batch, 1)");
    history.push_back(static_cast<double>(R.mean()));
    adam.zero_grad();
    dh.resize(0, 0);
    dc.resize(0, 0);
    // The one reward comes at the end, so every step's return is R; the critic is the baseline.
    for (int t = T - 2; t >= 0; --t) {
      const auto& c = ep.steps[static_cast<std::size_t>(t)];
      adv = R - c.value;
      if (o.normalize_advantage) training::normalize_advantage(adv);
      wlogp = adv * -inv_b;
      went = Tensor::Constant(B, 1, static_cast<S>(-o.entropy_coeff) * inv_b);
      const nn::Categorical<S> dist(c.logits);
      dist.policy_gradient(ep.actions[static_cast<std::size_t>(t)], wlogp, went, d_logits);
      d_value = (c.value - R) * static_cast<S>(2 * o.critic_coeff) * inv_b;
      policy_model.backward_step(c, nullptr, &d_logits, &d_value, dh, dc);
    }
    optim::clip_grad_norm(params, o.max_grad_norm);
    adam.step();
    if (o.progress) o.progress(it + 1, o.iterations, history.back());
  }
  return history;
}

}  // namespace lookaround::transfer
