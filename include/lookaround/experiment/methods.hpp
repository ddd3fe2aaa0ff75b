// The rows of the paper's tables as values: a Method names a row, the model it is evaluated with,
// how it moves and whether it enters the transfer table; the experiment declares its rows once
// and its training, evaluation and transfer stages iterate over them.
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "lookaround/model/completion_model.hpp"
#include "lookaround/policies/attention_entropy_policy.hpp"
#include "lookaround/policies/horizon_sweep_policy.hpp"
#include "lookaround/policies/large_action_policy.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/policies/peek_saliency_policy.hpp"
#include "lookaround/policies/random_policy.hpp"

namespace lookaround::experiment {

inline const std::string spl_reward = "lookaround+spl-reward";
inline const std::string spl_demo = "lookaround+spl-demo";
/// The reward sidekick's control: its bonus spread evenly over every view.
inline const std::string rnd_rewards = "lookaround+rnd-rewards";
/// Asymmetric actor-critic: the critic also sees the whole viewgrid during training.
inline const std::string asymm_ac = "asymm-ac";
/// AME's glimpses (policies::AttentionEntropyPolicy), a row of models with view scores.
inline const std::string attention_entropy = "attention-entropy";

/// How a row moves: one of the exploration policy classes (policies/).
using MethodPolicy = std::variant<policies::RandomPolicy, policies::LargeActionPolicy,
                                  policies::PeekSaliencyPolicy, policies::HorizonSweepPolicy,
                                  policies::LearnedPolicy, policies::AttentionEntropyPolicy>;

/// What a row is, for the stages that treat kinds apart (the episode pictures' rival is the best
/// heuristic; the transfer table puts its supervised row before the learned ones).
enum class MethodKind { one_view, random, heuristic, learned };

/// One row of the tables. `model` is the model it is evaluated with (its own, or another row's,
/// e.g. a heuristic on rnd-actions' model); `train`, when set, is its training stage, run in the
/// table's order.
template <class Model, class Data>
struct Method {
  std::string name;
  MethodKind kind = MethodKind::learned;
  Model* model = nullptr;
  MethodPolicy policy;
  int glimpses = 0;  ///< 0: the run's T; one-view: 1
  bool transfer = true;
  std::function<void(const Data&)> train;
};

/// The heuristic baselines in table order, each with its policy (`mean`: the data's channel
/// mean, which peek-saliency scores views against); attention-entropy last when the model M
/// scores views (model::HasViewScores).
template <ViewgridGeometry G, class M = void>
std::vector<std::pair<std::string, MethodPolicy>> heuristics(
    const std::array<double, G::channels>& mean) {
  std::vector<std::pair<std::string, MethodPolicy>> rows = {
      {"large-action", policies::LargeActionPolicy{}},
      {"peek-saliency", policies::PeekSaliencyPolicy({mean.begin(), mean.end()})},
      {"horizon-sweep", policies::HorizonSweepPolicy{}}};
  if constexpr (!std::is_void_v<M>)
    if constexpr (model::HasViewScores<M>)
      rows.emplace_back(attention_entropy, policies::AttentionEntropyPolicy{});
  return rows;
}

/// Calls f with a fresh copy of the row's policy (its concrete type), so a policy's caches
/// never carry from one stage to the next.
template <class Row, class F>
decltype(auto) with_policy(const Row& row, F&& f) {
  return std::visit([&](auto policy) -> decltype(auto) { return f(policy); }, row.policy);
}

/// A method's row name as a file-name stem: "lookaround+spl-demo" -> "lookaround_spl_demo".
inline std::string stage_label(std::string name) {
  for (char& ch : name)
    if (ch == '+' || ch == '-') ch = '_';
  return name;
}

/// Wall-clock seconds of a callable.
template <class F>
double timed(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace lookaround::experiment
