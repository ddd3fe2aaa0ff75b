// LeakyReLU: y = x for x > 0, slope * x otherwise, PyTorch's nn.LeakyReLU(negative_slope).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// LeakyReLU, as PyTorch's nn.LeakyReLU.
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
    y.resize(x.rows(), x.cols());
    const S* in = x.data();
    S* out = y.data();
    const S slope = slope_;
    for (Eigen::Index k = 0, n = x.size(); k < n; ++k)
      out[k] = in[k] > S(0) ? in[k] : in[k] * slope;
  }
  /// Training: as above, keeping the input for backward. One pass writes both, since at
  /// DECODE's 96x32x32 output this layer is bound by memory traffic.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    cache.x.resize(x.rows(), x.cols());
    y.resize(x.rows(), x.cols());
    const S* in = x.data();
    S* kept = cache.x.data();
    S* out = y.data();
    const S slope = slope_;
    if (in == out) {  // y is x: keep the input before overwriting it
      std::copy(in, in + x.size(), kept);
      in = kept;
    }
    for (Eigen::Index k = 0, n = x.size(); k < n; ++k) {
      const S v = in[k];
      kept[k] = v;
      out[k] = v > S(0) ? v : v * slope;
    }
  }
  /// Writes dL/dx when dx is not null (no parameters); dx may be dy itself.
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
    const S slope = slope_;
    for (Eigen::Index k = 0, n = dy.size(); k < n; ++k) out[k] = in[k] > S(0) ? g[k] : g[k] * slope;
  }

  ParameterList<S> parameters() { return {}; }
  const std::string& name() const { return name_; }

 private:
  S slope_;
  std::string name_;
};

}  // namespace lookaround::nn
