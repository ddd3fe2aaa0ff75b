// BatchNorm1d: PyTorch's nn.BatchNorm1d over (batch x features) with affine weight and bias,
// running statistics (momentum 0.1, unbiased running variance) and training/evaluation modes.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Batch normalisation over features, as PyTorch's nn.BatchNorm1d.
template <class S>
class BatchNorm1d {
 public:
  using Scalar = S;
  static constexpr double momentum = 0.1;
  static constexpr double eps = 1e-5;

  /// What backward needs: the normalised input, the inverse standard deviation per feature and
  /// the mode the forward pass ran in (which decides which gradient backward computes).
  struct Cache {
    Tensor<S> xhat;     ///< (x - mean) * inv_std, batch x features
    Tensor<S> inv_std;  ///< 1 / sqrt(var + eps), 1 x features
    bool training = true;
  };

  BatchNorm1d() = default;
  explicit BatchNorm1d(int features, const std::string& name = "bn")
      : features_(features),
        name_(name),
        weight_(name + ".weight", 1, features),
        bias_(name + ".bias", 1, features),
        running_mean_(name + ".running_mean", 1, features),
        running_var_(name + ".running_var", 1, features),
        num_batches_tracked_(name + ".num_batches_tracked", 1, 1) {
    if (features <= 0) throw std::invalid_argument(name + ": features must be positive");
    reset_parameters();
  }

  int features() const { return features_; }
  const std::string& name() const { return name_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }
  Parameter<S>& running_mean() { return running_mean_; }
  Parameter<S>& running_var() { return running_var_; }
  Parameter<S>& num_batches_tracked() { return num_batches_tracked_; }

  /// Training mode normalises with batch statistics and updates the running ones; evaluation
  /// mode normalises with the running statistics. New layers are in training mode, as in PyTorch.
  void set_training(bool on) { training_ = on; }
  bool training() const { return training_; }

  /// PyTorch's defaults (the published code leaves BatchNorm at them): weight 1, bias 0, fresh
  /// running statistics. `init` and `rng` are accepted so every layer resets the same way.
  void reset_parameters() {
    weight_.value.setOnes();
    bias_.value.setZero();
    reset_running_stats();
  }
  void reset_parameters(Init, Rng&) { reset_parameters(); }
  void reset_running_stats() {
    running_mean_.value.setZero();
    running_var_.value.setOnes();
    num_batches_tracked_.value.setZero();
  }

  /// y = weight * (x - mean) / sqrt(var + eps) + bias. In training mode this updates the
  /// running statistics (once per call, like every PyTorch forward in training mode).
  void forward(const Tensor<S>& x, Tensor<S>& y) {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping what backward needs. y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) {
    check(x);
    const Eigen::Index n = x.rows();
    cache.training = training_;
    cache.inv_std.resize(1, features_);
    if (training_) {
      if (n < 2)
        throw std::invalid_argument(name_ +
                                    ": expected more than 1 value per channel when training, "
                                    "got a batch of " +
                                    std::to_string(n));
      cache.xhat.resize(n, features_);
      const double m = momentum;
      for (int j = 0; j < features_; ++j) {
        // Two passes in double: float batches of 32 lose nothing and parity with PyTorch holds.
        double mean = 0;
        for (Eigen::Index b = 0; b < n; ++b) mean += static_cast<double>(x(b, j));
        mean /= static_cast<double>(n);
        double ss = 0;
        for (Eigen::Index b = 0; b < n; ++b) {
          const double d = static_cast<double>(x(b, j)) - mean;
          ss += d * d;
        }
        const double var = ss / static_cast<double>(n);
        const double inv_std = 1.0 / std::sqrt(var + eps);
        cache.inv_std(0, j) = static_cast<S>(inv_std);
        for (Eigen::Index b = 0; b < n; ++b)
          cache.xhat(b, j) = static_cast<S>((static_cast<double>(x(b, j)) - mean) * inv_std);
        const double unbiased = ss / static_cast<double>(n - 1);
        running_mean_.value(0, j) =
            static_cast<S>((1 - m) * static_cast<double>(running_mean_.value(0, j)) + m * mean);
        running_var_.value(0, j) =
            static_cast<S>((1 - m) * static_cast<double>(running_var_.value(0, j)) + m * unbiased);
      }
      num_batches_tracked_.value(0, 0) += S(1);
    } else {
      cache.inv_std = running_var_.value.unaryExpr(
          [](S v) { return static_cast<S>(1.0 / std::sqrt(static_cast<double>(v) + eps)); });
      cache.xhat = ((x.rowwise() - running_mean_.value.row(0)).array().rowwise() *
                    cache.inv_std.row(0).array())
                       .matrix();
    }
    y = (cache.xhat.array().rowwise() * weight_.value.row(0).array()).matrix();
    y.rowwise() += bias_.value.row(0);
  }

  /// Accumulates dL/dweight, dL/dbias (unless frozen) and writes dL/dx when dx is not null:
  /// the full batch-statistics gradient after a training-mode forward, the affine one after an
  /// evaluation-mode forward. dx may be dy itself.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    if (dy.rows() != cache.xhat.rows() || dy.cols() != features_)
      throw std::invalid_argument(weight_.name + ": gradient is " + std::to_string(dy.rows()) +
                                  "x" + std::to_string(dy.cols()) + ", output was " +
                                  std::to_string(cache.xhat.rows()) + "x" +
                                  std::to_string(cache.xhat.cols()));
    const Eigen::Index n = dy.rows();
    // Column sums before dx is written, since dx may alias dy.
    const Tensor<S> sum_dy = dy.colwise().sum();
    const Tensor<S> sum_dy_xhat = (dy.array() * cache.xhat.array()).colwise().sum().matrix();
    if (dx) {
      dx->resize(n, features_);  // no-op when dx is dy
      const auto scale = (weight_.value.array() * cache.inv_std.array()).eval();  // 1 x F
      if (cache.training) {
        // dx = w * inv_std / n * (n dy - sum(dy) - xhat * sum(dy xhat)), per feature.
        const S inv_n = S(1) / static_cast<S>(n);
        for (Eigen::Index b = 0; b < n; ++b)
          dx->row(b) = (scale * (dy.row(b).array() - sum_dy.array() * inv_n -
                                 cache.xhat.row(b).array() * sum_dy_xhat.array() * inv_n))
                           .matrix();
      } else {
        *dx = (dy.array().rowwise() * scale.row(0)).matrix();
      }
    }
    if (!weight_.frozen) weight_.grad += sum_dy_xhat;
    if (!bias_.frozen) bias_.grad += sum_dy;
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }
  /// Non-learnable state, named as in PyTorch's state_dict.
  ParameterList<S> buffers() { return {&running_mean_, &running_var_, &num_batches_tracked_}; }

 private:
  void check(const Tensor<S>& x) const {
    if (x.cols() != features_)
      throw std::invalid_argument(weight_.name + ": input has " + std::to_string(x.cols()) +
                                  " features, expected " + std::to_string(features_));
  }
  int features_ = 0;
  std::string name_;
  bool training_ = true;
  Parameter<S> weight_, bias_, running_mean_, running_var_, num_batches_tracked_;
};

}  // namespace lookaround::nn
