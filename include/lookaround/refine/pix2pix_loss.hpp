// The pix2pix loss pieces: binary cross-entropy with logits against an all-real (1) or all-fake
// (0) label, and the L1 distance, each a mean (as PyTorch's BCEWithLogitsLoss and L1Loss) with
// its gradient.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::refine {

/// mean(BCEWithLogits(z, label)) over every element; writes d(loss)/dz into *grad when not null.
/// The stable form max(z, 0) - z label + log(1 + exp(-|z|)), as PyTorch.
template <class S>
double bce_with_logits(const nn::Tensor<S>& z, double label, nn::Tensor<S>* grad = nullptr) {
  if (z.size() == 0) throw std::invalid_argument("bce_with_logits: no logits");
  if (!(label >= 0 && label <= 1))
    throw std::invalid_argument("bce_with_logits: label " + std::to_string(label) +
                                " is not in [0, 1]");
  const double n = static_cast<double>(z.size());
  double sum = 0;
  if (grad) grad->resize(z.rows(), z.cols());
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    const double v = static_cast<double>(z.data()[k]);
    if (!std::isfinite(v)) throw std::invalid_argument("bce_with_logits: a non-finite logit");
    sum += std::max(v, 0.0) - v * label + std::log1p(std::exp(-std::abs(v)));
    if (grad) grad->data()[k] = static_cast<S>((1.0 / (1.0 + std::exp(-v)) - label) / n);
  }
  return sum / n;
}

/// mean(|pred - target|); writes d(loss)/dpred into *grad when not null (sign(0) = 0, as
/// PyTorch).
template <class S>
double l1_loss(const nn::Tensor<S>& pred, const nn::Tensor<S>& target,
               nn::Tensor<S>* grad = nullptr) {
  if (pred.rows() != target.rows() || pred.cols() != target.cols() || pred.size() == 0)
    throw std::invalid_argument("l1_loss: prediction is " + std::to_string(pred.rows()) + "x" +
                                std::to_string(pred.cols()) + ", target " +
                                std::to_string(target.rows()) + "x" +
                                std::to_string(target.cols()));
  const double n = static_cast<double>(pred.size());
  double sum = 0;
  if (grad) grad->resize(pred.rows(), pred.cols());
  for (Eigen::Index k = 0; k < pred.size(); ++k) {
    const double d = static_cast<double>(pred.data()[k]) - static_cast<double>(target.data()[k]);
    sum += std::abs(d);
    if (grad) grad->data()[k] = static_cast<S>((d > 0 ? 1.0 : d < 0 ? -1.0 : 0.0) / n);
  }
  return sum / n;
}

}  // namespace lookaround::refine
