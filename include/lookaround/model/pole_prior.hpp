// The pole prior (ModelOptions::pole_prior): ACT's logits lowered for every motion that ends on
// the top or bottom elevation, where a spherical scene's views repeat across azimuths.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::model {

/// Throws unless o.pole_prior is off, or finite, positive and usable on geometry G.
template <ViewgridGeometry G>
void check_pole_prior(const ModelOptions& o) {
  if (o.pole_prior == 0) return;
  if (!std::isfinite(o.pole_prior) || o.pole_prior < 0)
    throw std::invalid_argument("ModelOptions::pole_prior must be finite and >= 0, got " +
                                std::to_string(o.pole_prior));
  if (!o.known_elevation)
    throw std::invalid_argument(
        "ModelOptions::pole_prior needs the absolute elevation (known_elevation)");
  if (G::elevations < 3)
    throw std::invalid_argument("ModelOptions::pole_prior: with " + std::to_string(G::elevations) +
                                " elevations every view is on a pole");
}

/// Subtracts `prior` from logits(b, a) when motion a takes item b, at the elevation in
/// proprio(b, 2), to elevation 0 or N - 1. A constant shift: the logits' gradient is unchanged.
template <ViewgridGeometry G, ActionSpaceType A, class S>
void shift_pole_logits(double prior, const nn::Tensor<S>& proprio, nn::Tensor<S>& logits) {
  const auto penalty = static_cast<S>(prior);
  for (Eigen::Index b = 0; b < logits.rows(); ++b) {
    const int e = static_cast<int>(std::lround(static_cast<double>(proprio(b, 2))));
    for (int a = 0; a < A::size; ++a) {
      const int to = A::template move<G>({e, 0}, a).elevation;
      if (to == 0 || to == G::elevations - 1) logits(b, a) -= penalty;
    }
  }
}

}  // namespace lookaround::model
