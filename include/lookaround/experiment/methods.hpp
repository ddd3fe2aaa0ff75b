// The rows of the paper's tables: the learned methods' names, the heuristic baselines with their
// policies in table order, and the file-name stem of a row.
#pragma once

#include <array>
#include <chrono>
#include <string>

#include "lookaround/policies/horizon_sweep_policy.hpp"
#include "lookaround/policies/large_action_policy.hpp"
#include "lookaround/policies/peek_saliency_policy.hpp"

namespace lookaround::experiment {

inline const std::string spl_reward = "lookaround+spl-reward";
inline const std::string spl_demo = "lookaround+spl-demo";
/// The reward sidekick's control: its bonus spread evenly over every view.
inline const std::string rnd_rewards = "lookaround+rnd-rewards";
/// Asymmetric actor-critic: the critic also sees the whole viewgrid during training.
inline const std::string asymm_ac = "asymm-ac";

/// The heuristic baselines in table order, each with its policy: f(row name, policy).
template <ViewgridGeometry G, class F>
void for_each_heuristic(const std::array<double, G::channels>& mean, F&& f) {
  f("large-action", policies::LargeActionPolicy{});
  f("peek-saliency", policies::PeekSaliencyPolicy({mean.begin(), mean.end()}));
  f("horizon-sweep", policies::HorizonSweepPolicy{});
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
