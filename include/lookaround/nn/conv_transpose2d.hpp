// ConvTranspose2d: PyTorch's nn.ConvTranspose2d (square kernel, stride, padding, output_padding),
// the adjoint of a convolution: GEMM to columns then col2im; its input gradient is a convolution.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/nn/init.hpp"
#include "lookaround/nn/kernels/lowered_conv.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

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
        lowered_(geom_, in_channels) {}

  int in_channels() const { return in_channels_; }
  int out_channels() const { return geom_.channels; }
  int out_height() const { return geom_.height; }
  int out_width() const { return geom_.width; }
  Eigen::Index in_features() const { return Eigen::Index{in_channels_} * geom_.cols(); }
  Eigen::Index out_features() const { return geom_.image_size(); }
  const ConvGeometry& geometry() const { return geom_; }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

  /// PyTorch's fans for a transposed-conv weight (in, out, k, k): out * k^2 and in * k^2.
  void reset_parameters(Init init, Rng& rng) {
    const double area = double(geom_.kernel) * geom_.kernel;
    initialise(weight_, &bias_, geom_.channels * area, in_channels_ * area, init, rng);
  }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    check(x);
    y.resize(x.rows(), out_features());
    lowered_.grid_side(x.data(), x.rows(), weight_.value.data(), bias_.value.data(), y.data());
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.x = x;
  }

  /// Accumulates dL/dW, dL/db (unless frozen) and writes dL/dx when dx is not null. The input
  /// gradient is the convolution of dy, sharing dy's columns with the weight gradient.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    const Eigen::Index batch = cache.x.rows();
    if (dy.rows() != batch || dy.cols() != out_features())
      throw std::invalid_argument(weight_.name + ": output gradient is " +
                                  std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
                                  ", expected " + std::to_string(batch) + "x" +
                                  std::to_string(out_features()));
    S* dw = weight_.frozen ? nullptr : weight_.grad.data();
    if (dx) dx->resize(batch, in_features());
    if (dw || dx)
      lowered_.image_side(dy.data(), batch, weight_.value.data(), dx ? dx->data() : nullptr,
                          nullptr, cache.x.data(), dw);
    if (!bias_.frozen)
      kernels::add_channel_sums(dy.data(), out_features(), batch, geom_.channels,
                                Eigen::Index{geom_.height} * geom_.width, bias_.grad.data());
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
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
    if (x.cols() != in_features())
      throw std::invalid_argument(
          weight_.name + ": input has " + std::to_string(x.cols()) + " features, expected " +
          std::to_string(in_features()) + " (" + std::to_string(in_channels_) + "x" +
          std::to_string(geom_.grid_h) + "x" + std::to_string(geom_.grid_w) + ")");
  }
  ConvGeometry geom_;
  int in_channels_ = 0;
  Parameter<S> weight_, bias_;
  kernels::LoweredConv<S> lowered_;  // the convolution this layer is the adjoint of
};

}  // namespace lookaround::nn
