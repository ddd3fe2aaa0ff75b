// ReLU: y = max(x, 0), PyTorch's nn.ReLU (gradient 0 at x = 0, as PyTorch's).
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// ReLU, as PyTorch's nn.ReLU.
template <class S>
class ReLU {
 public:
  using Scalar = S;
  /// What backward needs: the output (y > 0 exactly where x > 0).
  struct Cache {
    Tensor<S> y;
  };

  explicit ReLU(std::string name = "relu") : name_(std::move(name)) {}

  /// Inference; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y) const { y = x.cwiseMax(S(0)); }
  /// Training: as above, keeping the output for backward.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.y = y;
  }
  /// Writes dL/dx when dx is not null (no parameters); dx may be dy itself.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    if (dy.rows() != cache.y.rows() || dy.cols() != cache.y.cols())
      throw std::invalid_argument(
          name_ + ": gradient is " + std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
          ", output was " + std::to_string(cache.y.rows()) + "x" + std::to_string(cache.y.cols()));
    if (dx) *dx = (cache.y.array() > S(0)).select(dy.array(), S(0)).matrix();
  }

  ParameterList<S> parameters() { return {}; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

}  // namespace lookaround::nn
