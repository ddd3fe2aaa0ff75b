// LeakyReLU: y = x for x > 0, slope * x otherwise, PyTorch's nn.LeakyReLU(negative_slope).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

template <class S>
class LeakyReLU {
 public:
  using Scalar = S;
  /// What backward needs: the input (the slope applies where x <= 0, as in PyTorch).
  struct Cache {
    Tensor<S> x;
  };

  explicit LeakyReLU(double negative_slope = 0.01, std::string name = "leaky_relu")
      : slope_(static_cast<S>(negative_slope)), name_(std::move(name)) {
    if (!std::isfinite(negative_slope))
      throw std::invalid_argument(name_ + ": negative slope must be finite");
  }

  S negative_slope() const { return slope_; }

  /// Inference; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    y = (x.array() > S(0)).select(x.array(), x.array() * slope_).matrix();
  }
  /// Training: as above, keeping the input for backward.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    cache.x = x;
    forward(cache.x, y);
  }
  /// Writes dL/dx when dx is not null (no parameters); dx may be dy itself.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    if (dy.rows() != cache.x.rows() || dy.cols() != cache.x.cols())
      throw std::invalid_argument(
          name_ + ": gradient is " + std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
          ", input was " + std::to_string(cache.x.rows()) + "x" + std::to_string(cache.x.cols()));
    if (dx) *dx = (cache.x.array() > S(0)).select(dy.array(), dy.array() * slope_).matrix();
  }

  ParameterList<S> parameters() { return {}; }
  const std::string& name() const { return name_; }

 private:
  S slope_;
  std::string name_;
};

}  // namespace lookaround::nn
