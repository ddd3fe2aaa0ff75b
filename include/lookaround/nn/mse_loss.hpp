// Mean squared error: over all elements (PyTorch's mse_loss, reduction "mean") and per row (the
// per-episode reconstruction errors the reward needs), with gradients.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

namespace detail {
template <class S>
void check_mse(const Tensor<S>& pred, const Tensor<S>& target) {
  if (pred.rows() != target.rows() || pred.cols() != target.cols())
    throw std::invalid_argument("mse_loss: prediction is " + std::to_string(pred.rows()) + "x" +
                                std::to_string(pred.cols()) + ", target is " +
                                std::to_string(target.rows()) + "x" +
                                std::to_string(target.cols()));
  if (pred.size() == 0) throw std::invalid_argument("mse_loss: empty prediction");
}
}  // namespace detail

/// mean((pred - target)^2) over all elements, summed in double.
template <class S>
S mse_loss(const Tensor<S>& pred, const Tensor<S>& target) {
  detail::check_mse(pred, target);
  double sum = 0;
  for (Eigen::Index k = 0; k < pred.size(); ++k) {
    const double d = static_cast<double>(pred.data()[k]) - static_cast<double>(target.data()[k]);
    sum += d * d;
  }
  return static_cast<S>(sum / static_cast<double>(pred.size()));
}

/// As above, also writing d(scale * loss)/dpred = scale * 2 (pred - target) / n into dpred.
template <class S>
S mse_loss(const Tensor<S>& pred, const Tensor<S>& target, Tensor<S>& dpred, double scale = 1.0) {
  const S loss = mse_loss(pred, target);
  const S k = static_cast<S>(2.0 * scale / static_cast<double>(pred.size()));
  dpred = (pred - target) * k;
  return loss;
}

/// mean over each row of (pred - target)^2: batch x 1.
template <class S>
Tensor<S> mse_per_row(const Tensor<S>& pred, const Tensor<S>& target) {
  detail::check_mse(pred, target);
  Tensor<S> out(pred.rows(), 1);
  for (Eigen::Index b = 0; b < pred.rows(); ++b) {
    double sum = 0;
    for (Eigen::Index a = 0; a < pred.cols(); ++a) {
      const double d = static_cast<double>(pred(b, a)) - static_cast<double>(target(b, a));
      sum += d * d;
    }
    out(b, 0) = static_cast<S>(sum / static_cast<double>(pred.cols()));
  }
  return out;
}

/// Writes the gradient w.r.t. pred of sum_b weight_b * mse_per_row_b (weights batch x 1):
/// weight_b * 2 (pred - target) / cols.
template <class S>
void mse_per_row_gradient(const Tensor<S>& pred, const Tensor<S>& target, const Tensor<S>& weights,
                          Tensor<S>& dpred) {
  detail::check_mse(pred, target);
  if (weights.rows() != pred.rows() || weights.cols() != 1)
    throw std::invalid_argument(
        "mse_per_row_gradient: weights are " + std::to_string(weights.rows()) + "x" +
        std::to_string(weights.cols()) + ", expected " + std::to_string(pred.rows()) + "x1");
  const S k = static_cast<S>(2.0 / static_cast<double>(pred.cols()));
  dpred = ((pred - target).array().colwise() * (weights.col(0).array() * k)).matrix();
}

}  // namespace lookaround::nn
