// The training loss of one batch of episodes and its backward pass through time: summed
// reconstruction errors, actor-critic on the final -error or on each step's error reduction (plus
// sidekick rewards), entropy bonus, and cross entropy on demonstrated steps, as in the published
// code unless an option says not.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/categorical.hpp"
#include "lookaround/rollout/rollout.hpp"
#include "lookaround/training/motion_cost.hpp"

namespace lookaround::training {

enum class Advantage {
  published,    ///< r_t + V(s_t+1) - V(s_t) before the last transition, r_t - V(s_t) at it
  monte_carlo,  ///< R_t - V(s_t), R_t the return from t
  average,      ///< R_t - b_t, b_t the mean return from t of earlier training episodes (the
                ///< published --baselineType average; no critic is trained)
  gae,          ///< GAE(lambda) with no discount: G_t - V(s_t), G_t the lambda-return
                ///< r_t + (1 - lambda) V(s_t+1) + lambda G_t+1 (0: published, 1: monte_carlo)
};

/// What the agent is rewarded for (sidekick rewards are added to either).
enum class RewardSignal {
  final_error,      ///< -error after the last glimpse, on the last transition (published)
  error_reduction,  ///< error_t - error_t+1 on every transition: the same objective up to the
                    ///< first glimpse's error, which no action changes, but each return then
                    ///< measures only what the remaining motions add, so a scene's difficulty
                    ///< cancels out of it (lower-variance policy gradients)
};

/// The training loss's weights, reward and advantage choices.
struct LossOptions {
  double lambda_rec = 1.0;           ///< weight of the reconstruction loss
  double lambda_act = 1.0;           ///< weight of the policy, critic, entropy and imitation terms
  double reward_scale = 1.0;         ///< multiplies the advantage in the policy loss
  double shaped_reward_scale = 1.0;  ///< multiplies sidekick rewards (the published expert scale)
  double critic_coeff = 1e-2;
  double entropy_coeff = 1e-4;
  double imitation_weight = 1e-3;  ///< cross entropy on demonstrated steps (published 1e-3)
  Advantage advantage = Advantage::published;
  double gae_lambda = 0.95;  ///< lambda of Advantage::gae, in [0, 1]
  RewardSignal reward = RewardSignal::final_error;
  bool normalize_advantage = false;  ///< divide advantages by their batch standard deviation
  MotionCost motion_cost;            ///< subtracted from each transition's reward (none: free)
};

/// One batch's loss terms and rewards, for logging.
struct LossStats {
  double reconstruction = 0;  ///< sum over glimpses of the batch-mean error
  double final_error = 0;     ///< batch-mean error after the last glimpse
  double policy = 0, critic = 0, imitation = 0;
  double entropy = 0;               ///< mean policy entropy over the learned steps (nats)
  double entropy_bonus = 0;         ///< entropy_coeff times that, subtracted in the loss
  std::vector<double> reward_sums;  ///< per transition: its rewards summed over the batch
  double total() const { return reconstruction + policy + critic + imitation - entropy_bonus; }

  /// The scalar terms, in one order: what a piece of a step sends to the others and averages
  /// (training/piece_steps.hpp), so a new term is added here once.
  static constexpr std::array terms{&LossStats::reconstruction, &LossStats::final_error,
                                    &LossStats::policy,         &LossStats::critic,
                                    &LossStats::imitation,      &LossStats::entropy,
                                    &LossStats::entropy_bonus};
};

/// The rewards of the T - 1 transitions, each (batch, 1): errors holds the T per-glimpse errors,
/// shaped the T - 1 sidekick rewards.
template <class S>
std::vector<nn::Tensor<S>> transition_rewards(const std::vector<nn::Tensor<S>>& errors,
                                              const std::vector<nn::Tensor<S>>& shaped,
                                              const LossOptions& o) {
  const int n = static_cast<int>(errors.size()) - 1;
  std::vector<nn::Tensor<S>> reward(static_cast<std::size_t>(std::max(n, 0)));
  for (int t = 0; t < n; ++t) {
    auto& r = reward[static_cast<std::size_t>(t)];
    r = shaped[static_cast<std::size_t>(t)] * static_cast<S>(o.shaped_reward_scale);
    if (o.reward == RewardSignal::error_reduction)
      r += errors[static_cast<std::size_t>(t)] - errors[static_cast<std::size_t>(t) + 1];
    else if (t == n - 1)
      r -= errors.back();
  }
  return reward;
}

/// Centres a (batch, 1) advantage on its batch mean and divides it by its batch standard
/// deviation (unbiased, + 1e-8); a batch of one is left as it is.
template <class S>
void normalize_advantage(nn::Tensor<S>& adv) {
  const Eigen::Index B = adv.rows();
  if (B < 2) return;
  const S mean = adv.mean();
  const S sd = std::sqrt((adv.array() - mean).square().sum() / static_cast<S>(B - 1));
  adv = (adv.array() - mean) / (sd + S(1e-8));
}

/// The returns R_t of the transitions: each reward plus every later one (no discount).
template <class S>
std::vector<nn::Tensor<S>> returns(const std::vector<nn::Tensor<S>>& reward) {
  std::vector<nn::Tensor<S>> ret(reward.size());
  for (std::size_t t = reward.size(); t-- > 0;)
    ret[t] = t + 1 == reward.size() ? reward[t] : nn::Tensor<S>(reward[t] + ret[t + 1]);
  return ret;
}

/// The advantages of the transitions under o.advantage (normalised when o says so): value[t]
/// is the critic's V(s_t), null where step t has none; there the advantage is the return.
/// Where V(s_t+1) is missing, the published and GAE forms bootstrap no further than the return.
/// Advantage::average subtracts baseline[t] (training::RewardBaseline::values) instead.
template <class S>
std::vector<nn::Tensor<S>> advantages(const std::vector<nn::Tensor<S>>& reward,
                                      const std::vector<const nn::Tensor<S>*>& value,
                                      const LossOptions& o, std::span<const double> baseline = {}) {
  using Tensor = nn::Tensor<S>;
  if (value.size() != reward.size())
    throw std::invalid_argument("advantages: " + std::to_string(value.size()) + " values for " +
                                std::to_string(reward.size()) + " rewards");
  if (o.advantage == Advantage::gae && !(o.gae_lambda >= 0 && o.gae_lambda <= 1))
    throw std::invalid_argument("advantages: gae_lambda must be in [0, 1], got " +
                                std::to_string(o.gae_lambda));
  const std::size_t n = reward.size();
  if (o.advantage == Advantage::average && baseline.size() != n)
    throw std::invalid_argument("advantages: an average baseline of " +
                                std::to_string(baseline.size()) + " values for " +
                                std::to_string(n) + " transitions");
  const std::vector<Tensor> ret = returns(reward);
  const S lambda = static_cast<S>(o.gae_lambda);
  std::vector<Tensor> adv(n);
  Tensor g;  // the lambda-return of the step after t
  for (std::size_t t = n; t-- > 0;) {
    const bool next_v = t + 1 < n && value[t + 1];
    if (o.advantage == Advantage::gae)
      g = next_v ? Tensor(reward[t] + (S(1) - lambda) * *value[t + 1] + lambda * g)
                 : Tensor(t + 1 < n ? Tensor(reward[t] + g) : reward[t]);
    if (o.advantage == Advantage::average)
      adv[t] = ret[t].array() - static_cast<S>(baseline[t]);
    else if (!value[t])
      adv[t] = ret[t];
    else if (o.advantage == Advantage::gae)
      adv[t] = g - *value[t];
    else if (o.advantage == Advantage::published && next_v)
      adv[t] = reward[t] + *value[t + 1] - *value[t];
    else
      adv[t] = ret[t] - *value[t];
    if (o.normalize_advantage) normalize_advantage(adv[t]);
  }
  return adv;
}

/// Accumulates into the model's parameter gradients the gradient of the loss of `ep`, and
/// returns the loss terms. The model must still hold the state `ep` was run with. `baseline`:
/// b_t per transition under Advantage::average. An eager rollout
/// (RolloutOptions::eager_reconstruction_weight = lambda_rec) has run DECODE's backward already
/// and left its part in the gradients, which must not be zeroed between the run and this call.
template <ViewgridGeometry G, ActionSpaceType A, class S, model::CompletionModel M>
LossStats backpropagate(M& model, const rollout::Rollout<G, A, S, M>& ep, const LossOptions& o,
                        std::span<const double> baseline = {}) {
  using Tensor = nn::Tensor<S>;
  const int T = ep.length;
  const Eigen::Index B = ep.targets.rows();
  LossStats stats;
  for (const auto& e : ep.errors) stats.reconstruction += static_cast<double>(e.mean());
  stats.final_error = static_cast<double>(ep.errors.back().mean());

  // Rewards of the T-1 transitions, returns, values and advantages, all (batch, 1).
  const int n = T - 1;
  std::vector<Tensor> reward = transition_rewards(ep.errors, ep.shaped, o);
  subtract_motion_costs<A>(o.motion_cost, ep.actions, reward);
  const std::vector<Tensor> ret = returns(reward);
  std::vector<const Tensor*> values(static_cast<std::size_t>(std::max(n, 0)), nullptr);
  for (int t = 0; t < n; ++t)
    if (ep.steps[t].parts.critic) values[t] = &ep.steps[t].value;
  const std::vector<Tensor> adv = advantages(reward, values, o, baseline);
  for (const auto& r : reward) stats.reward_sums.push_back(static_cast<double>(r.sum()));
  const bool train_critic = o.advantage != Advantage::average;

  Tensor d_pred, d_logits, d_ce, d_value, dh, dc, wlogp, went, d_panorama;
  int learned_steps = 0;
  const S inv_b = S(1) / static_cast<S>(B);
  // An eager rollout ran DECODE's backward already, with its own weight.
  if (ep.eager_weight > 0 && ep.eager_weight != o.lambda_rec)
    throw std::invalid_argument("backpropagate: the rollout's eager reconstruction weight " +
                                std::to_string(ep.eager_weight) + " is not lambda_rec " +
                                std::to_string(o.lambda_rec));
  const Tensor* dp = ep.eager_weight > 0 ? nullptr : &d_pred;
  for (int t = T - 1; t >= 0; --t) {
    const auto& c = ep.steps[t];
    if (dp) nn::mse_loss(c.prediction, ep.targets, d_pred, o.lambda_rec);
    const Tensor* dl = nullptr;
    const Tensor* dv = nullptr;
    if (t < n && c.parts.act) {
      const nn::Categorical<S> dist(c.logits);
      const auto& actions = ep.actions[t];
      if (ep.from_model[t]) {
        wlogp = adv[t] * static_cast<S>(-o.lambda_act * o.reward_scale) * inv_b;
        went = Tensor::Constant(B, 1, static_cast<S>(-o.lambda_act * o.entropy_coeff) * inv_b);
        stats.policy -=
            o.reward_scale *
            static_cast<double>((dist.log_prob(actions).array() * adv[t].array()).mean());
        const double h = static_cast<double>(dist.entropy().mean());
        stats.entropy += h;
        ++learned_steps;
        stats.entropy_bonus += o.entropy_coeff * h;
      } else {
        wlogp.resize(0, 0);
        went.resize(0, 0);
      }
      dist.policy_gradient(actions, wlogp, went, d_logits);
      if (ep.supervised[t]) {
        const Tensor w =
            Tensor::Constant(B, 1, static_cast<S>(o.lambda_act * o.imitation_weight) * inv_b);
        dist.cross_entropy_gradient(actions, w, d_ce);
        d_logits += d_ce;
        stats.imitation +=
            o.imitation_weight * static_cast<double>(dist.cross_entropy(actions).mean());
      }
      dl = &d_logits;
    }
    if (t < n && c.parts.critic && train_critic) {
      d_value = (c.value - ret[t]) * static_cast<S>(2 * o.lambda_act * o.critic_coeff) * inv_b;
      stats.critic += o.critic_coeff * static_cast<double>((c.value - ret[t]).squaredNorm()) / B;
      dv = &d_value;
    }
    model.backward_step(c, dp, dl, dv, dh, dc, ep.has_panorama ? &d_panorama : nullptr);
  }
  // The asymmetric critic's panorama was encoded once: its gradient, summed over the steps.
  if (ep.has_panorama && d_panorama.size() > 0) model.backward_panorama(ep.panorama, d_panorama);
  if (learned_steps > 0) stats.entropy /= learned_steps;
  return stats;
}

}  // namespace lookaround::training
