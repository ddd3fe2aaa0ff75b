// ConvTranspose2d: PyTorch's nn.ConvTranspose2d (square kernel, stride, padding, output_padding),
// the adjoint of a convolution: direct per-phase kernels for strides 1 and 2 with enough channels
// (DECODE's up-convolutions), GEMM to columns then col2im otherwise.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/lowered_conv.hpp"
#include "lookaround/nn/kernels/transposed_conv.hpp"
#include "lookaround/nn/precision.hpp"
#include "lookaround/nn/shape_checks.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// 2-D transposed convolution, as PyTorch's nn.ConvTranspose2d.
template <class S>
class ConvTranspose2d {
 public:
  using Scalar = S;
  /// What backward needs from forward: the input.
  struct Cache {
    Tensor<S> x;
  };

  ConvTranspose2d() = default;
  /// Output size (in - 1) * stride - 2 padding + kernel + output_padding, as PyTorch.
  ConvTranspose2d(int in_channels, int out_channels, int kernel, int stride, int padding,
                  int output_padding, int in_height, int in_width,
                  const std::string& name = "conv_transpose")
      : geom_(make_geometry(in_channels, out_channels, kernel, stride, padding, output_padding,
                            in_height, in_width, name)),
        in_channels_(in_channels),
        weight_(name + ".weight", in_channels, geom_.rows()),
        bias_(name + ".bias", 1, out_channels),
        lowered_(geom_, in_channels) {
    if (kernels::DirectTransposedConv<S>::suitable(geom_, in_channels))
      direct_.emplace(geom_, in_channels);
  }

  int in_channels() const { return in_channels_; }
  int out_channels() const { return geom_.channels; }
  int out_height() const { return geom_.height; }
  int out_width() const { return geom_.width; }
  Eigen::Index in_features() const { return Eigen::Index{in_channels_} * geom_.cols(); }
  Eigen::Index out_features() const { return geom_.image_size(); }
  const ConvGeometry& geometry() const { return geom_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// What forward and both gradients multiply in (precision.hpp; float layers only). Only the
  /// direct kernels take bf16: shapes they do not run (few channels, strides over 2) stay fp32,
  /// as does the bias gradient.
  void set_precision(Precision p) {
    if (p == Precision::bf16 && !std::is_same_v<S, float>)
      throw std::invalid_argument(weight_.name + ": bf16 precision needs float layers");
    precision_ = p;
    if (direct_) direct_->set_precision(p);
  }
  Precision precision() const { return precision_; }

  /// PyTorch's fans for a transposed-conv weight (in, out, k, k): out * k^2 and in * k^2.
  void reset_parameters(Init init, Rng& rng) {
    const double area = double(geom_.kernel) * geom_.kernel;
    initialise(weight_, &bias_, geom_.channels * area, in_channels_ * area, init, rng);
  }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const { forward_leaky_relu(x, y, S(1)); }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.x = x;
  }

  /// Accumulates dL/dW, dL/db (unless frozen) and writes dL/dx when dx is not null. The input
  /// gradient is the convolution of dy, sharing dy's columns with the weight gradient.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    check_grad(dy, cache.x.rows());
    run_backward(dy.data(), dx, cache.x);
  }

  /// For ConvTranspose2dLeakyReLU (conv_transpose2d_leaky_relu.hpp): forward followed by
  /// LeakyReLU(slope), in the direct kernels' epilogue when they run (slope 1: none).
  void forward_leaky_relu(const Tensor<S>& x, Tensor<S>& y, S slope) const {
    check(x);
    y.resize(x.rows(), out_features());
    if (direct_)
      return direct_->run_forward(weight_.value.data(), bias_.value.data(), x.data(), x.rows(),
                                  y.data(), slope);
    lowered_.grid_side(x.data(), x.rows(), weight_.value.data(), bias_.value.data(), y.data());
    if (slope != S(1))
      for (Eigen::Index k = 0; k < y.size(); ++k)
        y.data()[k] = leaky(y.data()[k], y.data()[k], slope);
  }
  /// The backward of forward_leaky_relu from its input x and output y (slope > 0, so y's sign
  /// is the convolution's): the LeakyReLU's derivative is applied as dy is read.
  void backward_leaky_relu(const Tensor<S>& dy, Tensor<S>* dx, const Tensor<S>& x,
                           const Tensor<S>& y, S slope) {
    check_grad(dy, x.rows());
    check_grad(y, x.rows());
    if (direct_) {
      if (dx) dx->resize(x.rows(), in_features());
      return direct_->run_backward(weight_.value.data(), x.data(), dy.data(), x.rows(),
                                   weight_.frozen ? nullptr : weight_.grad.data(),
                                   dx ? dx->data() : nullptr, y.data(), slope,
                                   bias_.frozen ? nullptr : bias_.grad.data());
    }
    S* g = kernels::scratch<kernels::buffer::MaskedGradient, S>(dy.size());
    for (Eigen::Index k = 0; k < dy.size(); ++k) g[k] = leaky(y.data()[k], dy.data()[k], slope);
    run_backward(g, dx, x);
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  static S leaky(S sign, S v, S slope) { return sign > S(0) ? v : v * slope; }
  void check_grad(const Tensor<S>& dy, Eigen::Index batch) const {
    check_output_gradient(weight_.name, dy, batch, out_features());
  }
  /// backward from the output gradient dy (batch x out_features(), batch = x.rows()).
  void run_backward(const S* dy, Tensor<S>* dx, const Tensor<S>& x) {
    const Eigen::Index batch = x.rows();
    S* dw = weight_.frozen ? nullptr : weight_.grad.data();
    if (dx) dx->resize(batch, in_features());
    if (direct_ && (dw || dx))
      direct_->run_backward(weight_.value.data(), x.data(), dy, batch, dw,
                            dx ? dx->data() : nullptr);
    else if (dw || dx)
      lowered_.image_side(dy, batch, weight_.value.data(), dx ? dx->data() : nullptr, nullptr,
                          x.data(), dw);
    if (!bias_.frozen)
      kernels::add_channel_sums(dy, out_features(), batch, geom_.channels,
                                Eigen::Index{geom_.height} * geom_.width, bias_.grad.data());
  }
  static ConvGeometry make_geometry(int in_channels, int out_channels, int kernel, int stride,
                                    int padding, int output_padding, int in_height, int in_width,
                                    const std::string& name) {
    if (in_channels < 1 || out_channels < 1)
      throw std::invalid_argument(name + ": channel counts must be positive");
    if (in_height < 1 || in_width < 1 || kernel < 1 || stride < 1 || padding < 0)
      throw std::invalid_argument(name + ": sizes must be positive");
    if (output_padding < 0 || (output_padding >= stride && output_padding > 0))
      throw std::invalid_argument(name + ": output_padding " + std::to_string(output_padding) +
                                  " must be smaller than the stride " + std::to_string(stride));
    const int oh = (in_height - 1) * stride - 2 * padding + kernel + output_padding;
    const int ow = (in_width - 1) * stride - 2 * padding + kernel + output_padding;
    if (oh < 1 || ow < 1)
      throw std::invalid_argument(name + ": padding " + std::to_string(padding) +
                                  " leaves no output");
    // The convolution this layer is the adjoint of maps the output (oh x ow) back onto the
    // input grid; its output size rule gives back in_height x in_width since output_padding <
    // stride.
    return {out_channels, oh, ow, kernel, stride, padding, in_height, in_width};
  }
  void check(const Tensor<S>& x) const {
    check_input_features(weight_.name, x, in_features(),
                         chw(in_channels_, geom_.grid_h, geom_.grid_w));
  }
  ConvGeometry geom_;
  int in_channels_ = 0;
  Precision precision_ = Precision::fp32;
  Parameter<S> weight_, bias_;
  kernels::LoweredConv<S> lowered_;  // the convolution this layer is the adjoint of, or
  std::optional<kernels::DirectTransposedConv<S>> direct_;  // the direct kernels, when suitable
};

}  // namespace lookaround::nn
