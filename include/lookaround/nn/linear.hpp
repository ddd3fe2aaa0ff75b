// Linear: y = x W^T + b, PyTorch's nn.Linear (weight out x in), batched over rows.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/row_product.hpp"
#include "lookaround/nn/shape_checks.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A fully connected layer, as PyTorch's nn.Linear.
template <class S>
class Linear {
 public:
  using Scalar = S;
  /// What backward needs from forward: the input.
  struct Cache {
    Tensor<S> x;
  };

  Linear() = default;
  Linear(int in_features, int out_features, const std::string& name = "linear")
      : in_(in_features),
        out_(out_features),
        weight_(name + ".weight", out_features, in_features),
        bias_(name + ".bias", 1, out_features) {}

  int in_features() const { return in_; }
  int out_features() const { return out_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  void reset_parameters(Init init, Rng& rng) { initialise(weight_, &bias_, in_, out_, init, rng); }

  /// Inference: y = x W^T + b.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    check(x);
    kernels::times_transposed(x, weight_.value, y);
    y.rowwise() += bias_.value.row(0);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.x = x;
  }
  /// Accumulates dL/dW, dL/db (unless frozen) and writes dL/dx when dx is not null.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    check_output_gradient(weight_.name, dy, cache.x.rows(), out_);
    if (!weight_.frozen) weight_.grad.noalias() += dy.transpose() * cache.x;
    if (!bias_.frozen) bias_.grad.row(0) += dy.colwise().sum();
    if (dx) dx->noalias() = dy * weight_.value;
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  void check(const Tensor<S>& x) const { check_input_features(weight_.name, x, in_); }
  int in_ = 0, out_ = 0;
  Parameter<S> weight_, bias_;
};

}  // namespace lookaround::nn
