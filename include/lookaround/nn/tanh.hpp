// Tanh: y = tanh(x), PyTorch's nn.Tanh (the pix2pix generator's output layer).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Tanh, as PyTorch's nn.Tanh.
template <class S>
class Tanh {
 public:
  using Scalar = S;
  /// What backward needs: the output (dtanh/dx = 1 - y^2).
  struct Cache {
    Tensor<S> y;
  };

  explicit Tanh(std::string name = "tanh") : name_(std::move(name)) {}

  /// Inference; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    y.resize(x.rows(), x.cols());
    const S* in = x.data();
    S* out = y.data();
    for (Eigen::Index k = 0, n = x.size(); k < n; ++k) out[k] = std::tanh(in[k]);
  }
  /// Training: as above, keeping the output for backward; y may be x itself.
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
    if (!dx) return;
    dx->resize(dy.rows(), dy.cols());
    const S* g = dy.data();
    const S* out = cache.y.data();
    S* d = dx->data();
    for (Eigen::Index k = 0, n = dy.size(); k < n; ++k) d[k] = g[k] * (S(1) - out[k] * out[k]);
  }

  ParameterList<S> parameters() { return {}; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

}  // namespace lookaround::nn
