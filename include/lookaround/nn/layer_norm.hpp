// LayerNorm: PyTorch's nn.LayerNorm(features) over the last dimension of every row (token), with
// learnable weight and bias and eps 1e-5: y = weight * (x - mean) / sqrt(var + eps) + bias.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/normalize_run.hpp"
#include "lookaround/nn/shape_checks.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Layer normalisation over each row's features, as PyTorch's nn.LayerNorm(normalized_shape =
/// features, elementwise_affine = true). A batch of tokens (B x L x E) normalises as B*L rows of
/// E features; the statistics are per row, so there is no training/evaluation mode.
template <class S>
class LayerNorm {
 public:
  using Scalar = S;
  static constexpr double eps = 1e-5;

  /// What backward needs: the normalised input and each row's inverse standard deviation.
  struct Cache {
    Tensor<S> xhat;     ///< (x - mean) * inv_std, rows x features
    Tensor<S> inv_std;  ///< 1 / sqrt(var + eps), rows x 1
  };

  LayerNorm() = default;
  explicit LayerNorm(int features, const std::string& name = "ln")
      : features_(features),
        name_(name),
        weight_(name + ".weight", 1, features),
        bias_(name + ".bias", 1, features) {
    if (features <= 0) throw std::invalid_argument(name + ": features must be positive");
    reset_parameters();
  }

  int features() const { return features_; }
  int in_features() const { return features_; }
  int out_features() const { return features_; }
  const std::string& name() const { return name_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// PyTorch's initialisation: weight 1, bias 0 (`init` and `rng` accepted for uniformity).
  void reset_parameters() {
    weight_.value.setOnes();
    bias_.value.setZero();
  }
  void reset_parameters(Init, Rng&) { reset_parameters(); }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    check_input_features(name_, x, features_);
    const Eigen::Index n = x.rows();
    cache.xhat.resize(n, features_);
    cache.inv_std.resize(n, 1);
    for (Eigen::Index b = 0; b < n; ++b) {
      cache.inv_std(b, 0) = static_cast<S>(kernels::normalize_run(
          x.data() + b * features_, features_, eps, cache.xhat.data() + b * features_));
    }
    y = (cache.xhat.array().rowwise() * weight_.value.row(0).array()).matrix();
    y.rowwise() += bias_.value.row(0);
  }

  /// Accumulates dL/dweight, dL/dbias (unless frozen) and writes dL/dx when dx is not null:
  /// with g = dy * weight, dx = inv_std * (g - mean(g) - xhat * mean(g * xhat)) per row.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    check_output_gradient(name_, dy, cache.xhat.rows(), features_);
    const Eigen::Index n = dy.rows();
    // Parameter gradients before dx is written, since dx may be dy.
    if (!weight_.frozen) weight_.grad += (dy.array() * cache.xhat.array()).colwise().sum().matrix();
    if (!bias_.frozen) bias_.grad += dy.colwise().sum();
    if (!dx) return;
    Tensor<S> out(n, features_);
    const double f = static_cast<double>(features_);
    for (Eigen::Index b = 0; b < n; ++b) {
      double mg = 0, mgx = 0;
      for (int j = 0; j < features_; ++j) {
        const double g = static_cast<double>(dy(b, j)) * static_cast<double>(weight_.value(0, j));
        mg += g;
        mgx += g * static_cast<double>(cache.xhat(b, j));
      }
      mg /= f;
      mgx /= f;
      const double s = static_cast<double>(cache.inv_std(b, 0));
      for (int j = 0; j < features_; ++j) {
        const double g = static_cast<double>(dy(b, j)) * static_cast<double>(weight_.value(0, j));
        out(b, j) = static_cast<S>(s * (g - mg - static_cast<double>(cache.xhat(b, j)) * mgx));
      }
    }
    *dx = std::move(out);
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  int features_ = 0;
  std::string name_;
  Parameter<S> weight_, bias_;
};

}  // namespace lookaround::nn
