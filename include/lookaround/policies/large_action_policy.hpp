// LargeActionPolicy: the paper's `large-action` baseline, the largest allowed motion repeated
// (it tests whether far-apart views are informative enough on their own).
#pragma once

#include <span>

#include "lookaround/policies/exploration_policy.hpp"

namespace lookaround::policies {

/// What the elevation step does once the camera is at a pole (elevation is clamped there).
enum class PoleRule {
  /// Keep pushing the same way: the motion is one constant action, as published, so at a pole
  /// the elevation clamps and the camera sweeps that pole's row with the largest azimuth step
  /// (the paper observes large-action "saturates near the top or bottom of the viewgrid").
  stay,
  /// Reverse the elevation direction at a pole, so every step realises the largest elevation
  /// motion that still fits (the camera zig-zags between the poles).
  bounce,
};

/// Every step is (elevation_direction * max elevation step, azimuth_direction * max azimuth
/// step). With the defaults this is the action-space's last action, (+2, +2) on 5 x 5.
struct LargeActionPolicy {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  int elevation_direction = +1;  ///< +1 up, -1 down
  int azimuth_direction = +1;    ///< +1 or -1
  PoleRule pole_rule = PoleRule::stay;

  template <class Env, class S>
  void choose(const Choice<Env, S>& c, std::span<int> actions, Rng&) const {
    using A = typename Env::actions;
    using G = typename Env::geometry;
    const int de = elevation_direction < 0 ? -1 : 1;
    const int da = (azimuth_direction < 0 ? -1 : 1) * A::max_azimuth_step;
    for (std::size_t i = 0; i < actions.size(); ++i) {
      int dir = de;
      if (pole_rule == PoleRule::bounce) {
        // Direction of travel so far, then reflected when it would push against a pole.
        const int e = c.env.position(i).elevation;
        const int last = c.env.proprioception(i).delta_elevation;
        if (last != 0) dir = last > 0 ? 1 : -1;
        if (dir > 0 && e == G::elevations - 1) dir = -1;
        if (dir < 0 && e == 0) dir = 1;
      }
      actions[i] = A::index({dir * A::max_elevation_step, da});
    }
  }
};

}  // namespace lookaround::policies
