// What the 2019 ACT and critic heads see, and how ACT's logits are shaped before the softmax:
// one definition for every completion model that carries those heads on its state.
#pragma once

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/model/model_options.hpp"
#include "lookaround/model/pole_prior.hpp"
#include "lookaround/model/revisit_prior.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::model {

/// The proprioception's columns the heads see: (d_elev, d_azim, elevation).
inline constexpr int head_proprio_features = 3;

/// The heads' input width for a state of `hidden` values: [h, proprio, t], or
/// [h, proprio, azimuth, t] (the published column order) with ModelOptions::act_on_azimuth.
constexpr int head_input_width(int hidden, const ModelOptions& o) {
  return hidden + head_proprio_features + 1 + (o.act_on_azimuth ? 1 : 0);
}

/// in = the heads' input for state h (batch, hidden) at glimpse t: h, the proprioception's
/// first columns, the azimuth when the options ask for it, then t; a column the options switch
/// off (act_on_elevation, act_on_time) is zero, so it adds nothing and its weights get no
/// gradient.
template <class S>
void assemble_head_input(const ModelOptions& o, const nn::Tensor<S>& h,
                         const nn::Tensor<S>& proprio, int t, nn::Tensor<S>& in) {
  const Eigen::Index hidden = h.cols();
  in.resize(h.rows(), head_input_width(static_cast<int>(hidden), o));
  in.leftCols(hidden) = h;
  in.middleCols(hidden, head_proprio_features) = proprio.leftCols(head_proprio_features);
  if (o.act_on_azimuth) in.col(hidden + 3) = proprio.col(3);
  in.rightCols(1).setConstant(static_cast<S>(t));
  if (!o.act_on_elevation) in.col(hidden + 2).setZero();
  if (!o.act_on_time) in.rightCols(1).setZero();
}

/// ACT's raw logits made the policy's: divided by the temperature, then lowered by the pole
/// and revisit priors (constant shifts, so only the temperature reaches the gradient:
/// scale_logit_gradient).
template <ViewgridGeometry G, ActionSpaceType A, class S>
void shape_logits(const ModelOptions& o, const nn::Tensor<S>& proprio, nn::Tensor<S>& logits) {
  if (o.temperature != 1.0) logits /= static_cast<S>(o.temperature);
  if (o.pole_prior != 0) shift_pole_logits<G, A>(o.pole_prior, proprio, logits);
  if (o.revisit_prior != 0) shift_revisit_logits<G, A>(o.revisit_prior, proprio, logits);
}

/// The gradient through shape_logits: the temperature's division.
template <class S>
void scale_logit_gradient(const ModelOptions& o, nn::Tensor<S>& d_logits) {
  if (o.temperature != 1.0) d_logits /= static_cast<S>(o.temperature);
}

}  // namespace lookaround::model
