// The revisit prior (ModelOptions::revisit_prior): ACT's logits lowered for every motion that
// would show the agent a view it has just seen: the view it is on (a motion clamped to none at
// the top or bottom row, or "stay") or the one its last motion came from (the reversal).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::model {

/// Throws unless o.revisit_prior is off, or finite, positive and usable (it needs the absolute
/// elevation to know where the rows end).
inline void check_revisit_prior(const ModelOptions& o) {
  if (o.revisit_prior == 0) return;
  if (!std::isfinite(o.revisit_prior) || o.revisit_prior < 0)
    throw std::invalid_argument("ModelOptions::revisit_prior must be finite and >= 0, got " +
                                std::to_string(o.revisit_prior));
  if (!o.known_elevation)
    throw std::invalid_argument(
        "ModelOptions::revisit_prior needs the absolute elevation (known_elevation)");
}

/// Subtracts `prior` from logits(b, a) when motion a takes item b, at the elevation in
/// proprio(b, 2) after the motion (proprio(b, 0), proprio(b, 1)), back to where it is or to
/// where that motion started. A constant shift: the logits' gradient is unchanged.
template <ViewgridGeometry G, ActionSpaceType A, class S>
void shift_revisit_logits(double prior, const nn::Tensor<S>& proprio, nn::Tensor<S>& logits) {
  const auto penalty = static_cast<S>(prior);
  const auto at = [&](Eigen::Index b, int col) {
    return static_cast<int>(std::lround(static_cast<double>(proprio(b, col))));
  };
  for (Eigen::Index b = 0; b < logits.rows(); ++b) {
    const int e = at(b, 2);
    // Azimuths relative to the current view; the env reports the elevation step it made.
    const GridPosition here{e, 0};
    const GridPosition before{e - at(b, 0),
                              ((-at(b, 1)) % G::azimuths + G::azimuths) % G::azimuths};
    for (int a = 0; a < A::size; ++a) {
      const GridPosition to = A::template move<G>(here, a);
      if (to == here || to == before) logits(b, a) -= penalty;
    }
  }
}

}  // namespace lookaround::model
