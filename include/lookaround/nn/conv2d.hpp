// Conv2d: PyTorch's nn.Conv2d (square kernel, stride, zero padding), batched over rows of C*H*W
// images and split over the worker threads by sample: direct register-blocked kernels for stride
// 1 with enough channels (SENSE's conv2 and conv3), im2col + GEMM otherwise.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/direct_conv_layer.hpp"
#include "lookaround/nn/kernels/lowered_conv.hpp"
#include "lookaround/nn/precision.hpp"
#include "lookaround/nn/shape_checks.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// 2-D convolution, as PyTorch's nn.Conv2d (square kernel, zero padding).
template <class S>
class Conv2d {
 public:
  using Scalar = S;
  /// What backward needs from forward: the input (its columns are rebuilt, not stored).
  struct Cache {
    Tensor<S> x;
  };

  Conv2d() = default;
  Conv2d(int in_channels, int out_channels, int kernel, int stride, int padding, int in_height,
         int in_width, const std::string& name = "conv")
      : geom_(make_geometry(in_channels, out_channels, kernel, stride, padding, in_height, in_width,
                            name)),
        out_channels_(out_channels),
        weight_(name + ".weight", out_channels, geom_.rows()),
        bias_(name + ".bias", 1, out_channels),
        lowered_(geom_, out_channels) {
    if (kernels::DirectConv<S>::suitable_forward(out_channels, kernel, stride, padding)) {
      direct_.emplace(in_channels, out_channels, kernel, padding, in_height, in_width);
      direct_input_grad_ =
          kernels::DirectConv<S>::suitable(in_channels, out_channels, kernel, stride, padding);
    }
  }

  int in_channels() const { return geom_.channels; }
  int out_channels() const { return out_channels_; }
  int out_height() const { return geom_.grid_h; }
  int out_width() const { return geom_.grid_w; }
  Eigen::Index in_features() const { return geom_.image_size(); }
  Eigen::Index out_features() const { return Eigen::Index{out_channels_} * geom_.cols(); }
  const ConvGeometry& geometry() const { return geom_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// PyTorch's fans for a conv weight (out, in, k, k): in * k^2 and out * k^2.
  void reset_parameters(Init init, Rng& rng) {
    const double area = double(geom_.kernel) * geom_.kernel;
    initialise(weight_, &bias_, geom_.channels * area, out_channels_ * area, init, rng);
  }

  /// Inference. `precision` bf16 (float layers) multiplies bf16-rounded operands with fp32 sums
  /// where the direct kernels run the forward not along rows (SENSE's second and later
  /// convolutions); the others, and fp32, multiply in fp32. No backward follows an inference
  /// forward, so only here is the choice offered.
  void forward(const Tensor<S>& x, Tensor<S>& y, Precision precision = Precision::fp32) const {
    check(x);
    y.resize(x.rows(), out_features());
    if (direct_)
      direct_->run_forward(weight_.value.data(), bias_.value.data(), x.data(), x.rows(), y.data(),
                           precision);
    else
      lowered_.image_side(x.data(), x.rows(), weight_.value.data(), y.data(), bias_.value.data(),
                          nullptr, nullptr);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.x = x;
  }

  /// Accumulates dL/dW, dL/db (unless frozen) and writes dL/dx when dx is not null.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    const Eigen::Index batch = cache.x.rows();
    check_grad(dy, batch);
    S* dw = weight_.frozen ? nullptr : weight_.grad.data();
    S* db = bias_.frozen ? nullptr : bias_.grad.data();
    if (dx) dx->resize(batch, in_features());
    S* dxd = dx ? dx->data() : nullptr;
    if (direct_) {
      direct_->run_backward(weight_.value.data(), cache.x.data(), dy.data(), batch, dw, db,
                            direct_input_grad_ ? dxd : nullptr);
      if (dxd && !direct_input_grad_)
        lowered_.grid_side(dy.data(), batch, weight_.value.data(), nullptr, dxd);
      return;
    }
    if (dw) lowered_.image_side(cache.x.data(), batch, nullptr, nullptr, nullptr, dy.data(), dw);
    if (db)
      kernels::add_channel_sums(dy.data(), out_features(), batch, out_channels_, geom_.cols(), db);
    if (dxd) lowered_.grid_side(dy.data(), batch, weight_.value.data(), nullptr, dxd);
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  static ConvGeometry make_geometry(int in_channels, int out_channels, int kernel, int stride,
                                    int padding, int in_height, int in_width,
                                    const std::string& name) {
    if (in_channels < 1 || out_channels < 1)
      throw std::invalid_argument(name + ": channel counts must be positive");
    return {in_channels,
            in_height,
            in_width,
            kernel,
            stride,
            padding,
            conv_output_size(in_height, kernel, stride, padding, name),
            conv_output_size(in_width, kernel, stride, padding, name)};
  }
  void check_grad(const Tensor<S>& dy, Eigen::Index batch) const {
    check_output_gradient(weight_.name, dy, batch, out_features());
  }
  void check(const Tensor<S>& x) const {
    check_input_features(weight_.name, x, in_features(),
                         chw(geom_.channels, geom_.height, geom_.width));
  }
  ConvGeometry geom_;
  int out_channels_ = 0;
  Parameter<S> weight_, bias_;
  kernels::LoweredConv<S> lowered_;                    // im2col + GEMM, or
  std::optional<kernels::DirectConvLayer<S>> direct_;  // the direct kernels, when suitable
  bool direct_input_grad_ = false;                     // whether the input gradient suits them too
};

}  // namespace lookaround::nn
