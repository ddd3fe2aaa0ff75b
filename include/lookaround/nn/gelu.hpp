// GELU: y = x * Phi(x) = 0.5 x (1 + erf(x / sqrt 2)), PyTorch's nn.GELU() (approximate = 'none',
// the exact erf form, not the tanh approximation).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// The Gaussian error linear unit (Hendrycks and Gimpel 2016), as PyTorch's nn.GELU().
template <class S>
class Gelu {
 public:
  using Scalar = S;
  /// What backward needs: the input.
  struct Cache {
    Tensor<S> x;
  };

  explicit Gelu(std::string name = "gelu") : name_(std::move(name)) {}

  /// Inference; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    y.resize(x.rows(), x.cols());
    const S* in = x.data();
    S* out = y.data();
    for (Eigen::Index k = 0, n = x.size(); k < n; ++k) out[k] = value(in[k]);
  }
  /// Training: as above, keeping the input for backward; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    cache.x = x;
    forward(cache.x, y);
  }
  /// Writes dL/dx = dy * (Phi(x) + x phi(x)) when dx is not null (no parameters); dx may be dy.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    if (dy.rows() != cache.x.rows() || dy.cols() != cache.x.cols())
      throw std::invalid_argument(
          name_ + ": gradient is " + std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
          ", input was " + std::to_string(cache.x.rows()) + "x" + std::to_string(cache.x.cols()));
    if (!dx) return;
    dx->resize(dy.rows(), dy.cols());
    const S* g = dy.data();
    const S* in = cache.x.data();
    S* out = dx->data();
    for (Eigen::Index k = 0, n = dy.size(); k < n; ++k) out[k] = g[k] * derivative(in[k]);
  }

  ParameterList<S> parameters() { return {}; }
  const std::string& name() const { return name_; }

  /// x Phi(x), in the scalar's own precision (as PyTorch computes float GELU in float).
  static S value(S x) {
    return S(0.5) * x * (S(1) + std::erf(x * static_cast<S>(0.70710678118654752440)));
  }
  /// d/dx x Phi(x) = Phi(x) + x phi(x).
  static S derivative(S x) {
    const S cdf = S(0.5) * (S(1) + std::erf(x * static_cast<S>(0.70710678118654752440)));
    const S pdf = static_cast<S>(0.39894228040143267794) * std::exp(S(-0.5) * x * x);
    return cdf + x * pdf;
  }

 private:
  std::string name_;
};

}  // namespace lookaround::nn
