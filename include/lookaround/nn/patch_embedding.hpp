// PatchEmbedding: timm's PatchEmbed, Conv2d(C, E, kernel = p, stride = p) then
// flatten(2).transpose(1, 2): each view becomes its (H/p)*(W/p) patch tokens of E features.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/shape_checks.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Patch embedding of C x H x W images into non-overlapping p x p patches. A row of x is one
/// image (C*H*W values, CHW order); a row of y is its tokens(), token-major (row-major over patch
/// rows, then columns: token r * (W/p) + c), E features each, the layout MultiHeadAttention
/// reads. y[t] = proj.weight (E x C*p*p, PyTorch's (E, C, p, p) flattened) * patch_t + proj.bias,
/// where patch_t lists the patch's pixels in (channel, row, column) order, as the convolution.
template <class S>
class PatchEmbedding {
 public:
  using Scalar = S;
  /// What backward needs: the images cut into patches, one patch per row.
  struct Cache {
    Tensor<S> patches;  ///< (B * tokens) x (C*p*p)
  };

  PatchEmbedding() = default;
  PatchEmbedding(int channels, int height, int width, int patch, int embed_dim,
                 const std::string& name = "patch_embed")
      : c_(channels),
        h_(height),
        w_(width),
        p_(patch),
        e_(embed_dim),
        name_(name),
        weight_(name + ".proj.weight", embed_dim, channels * patch * patch),
        bias_(name + ".proj.bias", 1, embed_dim) {
    if (channels <= 0 || height <= 0 || width <= 0 || patch <= 0 || embed_dim <= 0 ||
        height % patch != 0 || width % patch != 0)
      throw std::invalid_argument(name + ": patch " + std::to_string(patch) +
                                  " must divide the positive image size " +
                                  chw(channels, height, width) + " and embed_dim " +
                                  std::to_string(embed_dim) + " must be positive");
  }

  int in_features() const { return c_ * h_ * w_; }
  int out_features() const { return tokens() * e_; }
  int tokens() const { return (h_ / p_) * (w_ / p_); }
  int patch_rows() const { return h_ / p_; }
  int patch_cols() const { return w_ / p_; }
  int patch() const { return p_; }
  int embed_dim() const { return e_; }
  const std::string& name() const { return name_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// timm's PatchEmbed keeps nn.Conv2d's default: U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for both
  /// (Init::pytorch); Init::xavier draws the weight Xavier-uniform over (fan_in, fan_out) as
  /// MAE's initialize_weights does for proj.weight viewed as a matrix, bias zero.
  void reset_parameters(Init init, Rng& rng) {
    initialise(weight_, &bias_, c_ * p_ * p_, e_, init, rng);
  }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping the patches for backward.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& c) const {
    check_input_features(name_, x, in_features(), chw(c_, h_, w_));
    const Eigen::Index batch = x.rows(), T = tokens();
    c.patches.resize(batch * T, c_ * p_ * p_);
    for (Eigen::Index b = 0; b < batch; ++b)
      for (int t = 0; t < T; ++t) gather(x.row(b).data(), t, c.patches.row(b * T + t).data());
    Tensor<S> out;
    out.noalias() = c.patches * weight_.value.transpose();
    out.rowwise() += bias_.value.row(0);
    y = Eigen::Map<const Tensor<S>>(out.data(), batch, T * e_);
  }

  /// Accumulates the weight's and bias's gradients (unless frozen) and writes dL/dx when dx is
  /// not null.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& c) {
    const Eigen::Index T = tokens(), batch = T > 0 ? c.patches.rows() / T : 0;
    check_output_gradient(name_, dy, batch, out_features());
    const Eigen::Map<const Tensor<S>> g(dy.data(), batch * T, e_);
    if (!weight_.frozen) weight_.grad.noalias() += g.transpose() * c.patches;
    if (!bias_.frozen) bias_.grad.row(0) += g.colwise().sum();
    if (!dx) return;
    Tensor<S> dp;
    dp.noalias() = g * weight_.value;
    dx->resize(batch, in_features());
    for (Eigen::Index b = 0; b < batch; ++b)
      for (int t = 0; t < T; ++t) scatter(dp.row(b * T + t).data(), t, dx->row(b).data());
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  // Copies token t's patch of one image into out (C*p*p values, channel, row, column order).
  void gather(const S* image, int t, S* out) const {
    const int r0 = (t / patch_cols()) * p_, c0 = (t % patch_cols()) * p_;
    for (int ch = 0; ch < c_; ++ch)
      for (int i = 0; i < p_; ++i)
        for (int j = 0; j < p_; ++j)
          *out++ = image[(static_cast<Eigen::Index>(ch) * h_ + r0 + i) * w_ + c0 + j];
  }
  // The inverse of gather (patches do not overlap, so a write, not a sum).
  void scatter(const S* patch, int t, S* image) const {
    const int r0 = (t / patch_cols()) * p_, c0 = (t % patch_cols()) * p_;
    for (int ch = 0; ch < c_; ++ch)
      for (int i = 0; i < p_; ++i)
        for (int j = 0; j < p_; ++j)
          image[(static_cast<Eigen::Index>(ch) * h_ + r0 + i) * w_ + c0 + j] = *patch++;
  }

  int c_ = 0, h_ = 0, w_ = 0, p_ = 1, e_ = 0;
  std::string name_;
  Parameter<S> weight_, bias_;
};

}  // namespace lookaround::nn
