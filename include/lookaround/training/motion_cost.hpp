// MotionCost: what a camera motion costs the agent, per azimuth and per elevation step of the
// commanded motion, subtracted from each transition's reward (the paper's Discussion: free-range
// actions whose cost depends on the embodiment, e.g. turning dearer than tilting).
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::training {

/// Cost per grid step of a motion, in the reward's units (the reconstruction error, MSE on
/// x / 255): a motion of (de, da) steps costs elevation * |de| + azimuth * |da|. The commanded
/// motion is charged, so one clamped at a pole costs what was asked.
struct MotionCost {
  double azimuth = 0;
  double elevation = 0;
  bool active() const { return azimuth != 0 || elevation != 0; }
  friend bool operator==(const MotionCost&, const MotionCost&) = default;

  /// The cost of `action` in action space A.
  template <ActionSpaceType A>
  double of(int action) const {
    const Motion m = A::motion(action);
    return elevation * std::abs(m.elevation) + azimuth * std::abs(m.azimuth);
  }

  /// The preset text parse() reads back ("none" when free).
  std::string name() const {
    if (!active()) return "none";
    const auto scaled = [](double v) {
      std::string t = std::to_string(v * 1e3);
      t.erase(t.find_last_not_of('0') + 1);
      if (t.back() == '.') t.pop_back();
      return t;
    };
    if (azimuth == elevation) return "uniform:" + scaled(azimuth);
    if (elevation * 4 == azimuth) return "azimuth-dear:" + scaled(azimuth);
    if (azimuth * 4 == elevation) return "elevation-dear:" + scaled(elevation);
    return "azimuth " + scaled(azimuth) + ", elevation " + scaled(elevation) + " (x1e-3)";
  }

  /// A preset, with an optional scale in 1e-3 error units (the tables' x1000) per step:
  /// "none", "uniform[:s]" (s per step either way), "azimuth-dear[:s]" (s per azimuth step, s/4
  /// per elevation step), "elevation-dear[:s]" (the other way round); s defaults to 1. Throws
  /// std::invalid_argument naming the text otherwise.
  static MotionCost parse(const std::string& text) {
    const auto colon = text.find(':');
    const std::string preset = text.substr(0, colon);
    double s = 1;
    if (colon != std::string::npos) {
      const std::string scale = text.substr(colon + 1);
      std::size_t used = 0;
      try {
        s = std::stod(scale, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != scale.size() || !(s >= 0) || s > 1e6)
        throw std::invalid_argument("motion cost '" + text + "': the scale after ':' must be a " +
                                    "number >= 0 (x1e-3 error per step), got '" + scale + "'");
    }
    const double unit = s * 1e-3;
    if (preset == "none" && colon == std::string::npos) return {};
    if (preset == "uniform") return {unit, unit};
    if (preset == "azimuth-dear") return {unit, unit / 4};
    if (preset == "elevation-dear") return {unit / 4, unit};
    throw std::invalid_argument("motion cost '" + text +
                                "': must be none, uniform[:s], azimuth-dear[:s] or "
                                "elevation-dear[:s] (s: x1e-3 error per step, default 1)");
  }
};

/// Subtracts each item's motion cost from the rewards of the T - 1 transitions: reward[t](b) -=
/// cost(actions[t][b]).
template <ActionSpaceType A, class S>
void subtract_motion_costs(const MotionCost& cost, const std::vector<std::vector<int>>& actions,
                           std::vector<nn::Tensor<S>>& reward) {
  if (!cost.active()) return;
  if (actions.size() < reward.size())
    throw std::invalid_argument("subtract_motion_costs: fewer action rows than transitions");
  for (std::size_t t = 0; t < reward.size(); ++t)
    for (Eigen::Index b = 0; b < reward[t].rows(); ++b)
      reward[t](b, 0) -= static_cast<S>(cost.of<A>(actions[t][static_cast<std::size_t>(b)]));
}

}  // namespace lookaround::training
