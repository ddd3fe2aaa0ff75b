// A rollout's hooks as policy classes: extra rewards per transition (the reward sidekick) and
// supervised demonstration steps (the demonstration sidekick). The defaults do nothing, which is
// the plain `lookaround` rollout.
#pragma once

#include <concepts>
#include <cstddef>
#include <span>

namespace lookaround::rollout {

/// A RewardShaper gives each item an extra reward for the transition into glimpse t + 1.
///   void begin_episode(const Env&, std::span<const std::size_t> items, int epoch);
///       items: the batch's indices into the training split (for per-viewgrid tables);
///   void rewards(const Env& env_after_step, int t, std::span<Env::scalar> out);  adds to out;
///   static constexpr bool active;  false lets the rollout skip the calls.
template <class R, class Env>
concept RewardShaper = requires(R& r, const Env& env, std::span<const std::size_t> items,
                                std::span<typename Env::scalar> out) {
  { R::active } -> std::convertible_to<bool>;
  r.begin_episode(env, items, 0);
  r.rewards(env, 0, out);
};

/// An Imitation supervises the policy with demonstrated motions on some steps.
///   bool supervises(int t, int epoch) const;  whether step t (0-based) follows the demonstration;
///   void targets(const Env&, std::span<const std::size_t> items, int t, std::span<int> out);
///   double weight() const;  the cross-entropy scale;
///   static constexpr bool active.
template <class I, class Env>
concept Imitation = requires(I& i, const Env& env, std::span<const std::size_t> items,
                             std::span<int> out) {
  { I::active } -> std::convertible_to<bool>;
  { i.supervises(0, 0) } -> std::convertible_to<bool>;
  i.targets(env, items, 0, out);
  { i.weight() } -> std::convertible_to<double>;
};

/// No reward shaping: rewards come from the reconstruction error alone.
struct NoRewardShaping {
  static constexpr bool active = false;
  template <class Env>
  void begin_episode(const Env&, std::span<const std::size_t>, int) {}
  template <class Env>
  void rewards(const Env&, int, std::span<typename Env::scalar>) {}
};

/// No demonstrations: every step is chosen by the exploration policy.
struct NoImitation {
  static constexpr bool active = false;
  bool supervises(int, int) const { return false; }
  template <class Env>
  void targets(const Env&, std::span<const std::size_t>, int, std::span<int>) {}
  double weight() const { return 0.0; }
};

}  // namespace lookaround::rollout
