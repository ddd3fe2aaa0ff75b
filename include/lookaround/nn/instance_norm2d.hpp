// InstanceNorm2d: PyTorch's nn.InstanceNorm2d(C, affine=True) over rows of C*H*W images: each
// image's channel normalised by its own mean and (biased) variance, then scaled and shifted.
//
// Why instance rather than batch normalisation: pix2pix trains with BatchNorm at batch 1 and keeps
// it in training mode at test time, which is instance normalisation. InstanceNorm2d gives that
// for any batch size (the refiner trains on small batches for speed) and behaves the same in
// training and evaluation (no running statistics), so train and test cannot drift apart.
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

/// Instance normalisation with an affine transform, as PyTorch's nn.InstanceNorm2d(affine=True).
template <class S>
class InstanceNorm2d {
 public:
  using Scalar = S;
  static constexpr double eps = 1e-5;

  /// What backward needs: the normalised input and each (image, channel)'s inverse std.
  struct Cache {
    Tensor<S> xhat;     ///< (x - mean) * inv_std, batch x C*H*W
    Tensor<S> inv_std;  ///< batch x C
  };

  InstanceNorm2d() = default;
  InstanceNorm2d(int channels, int height, int width, const std::string& name = "norm")
      : channels_(channels),
        pixels_(Eigen::Index{height} * width),
        height_(height),
        width_(width),
        weight_(name + ".weight", 1, channels > 0 ? channels : 1),
        bias_(name + ".bias", 1, channels > 0 ? channels : 1) {
    if (channels < 1 || height < 1 || width < 1)
      throw std::invalid_argument(name + ": sizes must be positive");
    // PyTorch refuses this in training mode; a single value always normalises to 0.
    if (pixels_ < 2)
      throw std::invalid_argument(name + ": expected more than 1 spatial element, got " +
                                  std::to_string(height) + "x" + std::to_string(width));
    reset_parameters();
  }

  int channels() const { return channels_; }
  Eigen::Index in_features() const { return channels_ * pixels_; }
  Eigen::Index out_features() const { return in_features(); }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// PyTorch's defaults: weight 1, bias 0. `init` and `rng` are accepted so every layer resets
  /// the same way.
  void reset_parameters() {
    weight_.value.setOnes();
    bias_.value.setZero();
  }
  void reset_parameters(Init, Rng&) { reset_parameters(); }

  /// Inference; y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training (the same computation), keeping what backward needs. y may be x itself.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    check_input_features(weight_.name, x, in_features(), chw(channels_, height_, width_));
    const Eigen::Index n = x.rows();
    cache.xhat.resize(n, in_features());
    cache.inv_std.resize(n, channels_);
    for (Eigen::Index b = 0; b < n; ++b)
      for (int c = 0; c < channels_; ++c) {
        const S* in = x.data() + b * in_features() + c * pixels_;
        S* h = cache.xhat.data() + b * in_features() + c * pixels_;
        cache.inv_std(b, c) = static_cast<S>(kernels::normalize_run(in, pixels_, eps, h));
      }
    y.resize(n, in_features());
    for (Eigen::Index b = 0; b < n; ++b)
      for (int c = 0; c < channels_; ++c) {
        const S w = weight_.value(0, c), bias = bias_.value(0, c);
        const S* h = cache.xhat.data() + b * in_features() + c * pixels_;
        S* out = y.data() + b * in_features() + c * pixels_;
        for (Eigen::Index k = 0; k < pixels_; ++k) out[k] = w * h[k] + bias;
      }
  }

  /// Accumulates dL/dweight, dL/dbias (unless frozen) and writes dL/dx when dx is not null;
  /// dx may be dy itself.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    check_output_gradient(weight_.name, dy, cache.xhat.rows(), in_features());
    const Eigen::Index n = dy.rows();
    if (dx) dx->resize(n, in_features());  // no-op when dx is dy
    const double count = static_cast<double>(pixels_);
    for (Eigen::Index b = 0; b < n; ++b)
      for (int c = 0; c < channels_; ++c) {
        const S* g = dy.data() + b * in_features() + c * pixels_;
        const S* h = cache.xhat.data() + b * in_features() + c * pixels_;
        double sum_g = 0, sum_gh = 0;
        for (Eigen::Index k = 0; k < pixels_; ++k) {
          sum_g += static_cast<double>(g[k]);
          sum_gh += static_cast<double>(g[k]) * static_cast<double>(h[k]);
        }
        if (!weight_.frozen) weight_.grad(0, c) += static_cast<S>(sum_gh);
        if (!bias_.frozen) bias_.grad(0, c) += static_cast<S>(sum_g);
        if (!dx) continue;
        // dx = w inv_std / n (n g - sum(g) - xhat sum(g xhat)), per image and channel.
        const double scale =
            static_cast<double>(weight_.value(0, c)) * static_cast<double>(cache.inv_std(b, c));
        const double mg = sum_g / count, mgh = sum_gh / count;
        S* d = dx->data() + b * in_features() + c * pixels_;
        for (Eigen::Index k = 0; k < pixels_; ++k)
          d[k] = static_cast<S>(scale *
                                (static_cast<double>(g[k]) - mg - static_cast<double>(h[k]) * mgh));
      }
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  int channels_ = 0;
  Eigen::Index pixels_ = 0;
  int height_ = 0, width_ = 0;
  Parameter<S> weight_, bias_;
};

}  // namespace lookaround::nn
