// ConvTranspose2d: PyTorch's nn.ConvTranspose2d (square kernel, stride, padding, output_padding),
// the adjoint of a convolution: GEMM to columns then col2im; its input gradient is a convolution.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/im2col.hpp"
#include "lookaround/nn/init.hpp"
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
        bias_(name + ".bias", 1, out_channels) {}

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
    const Eigen::Index batch = x.rows(), kc = geom_.rows(), n_pix = geom_.cols();
    const Eigen::Index ci = in_channels_, in_stride = in_features(), out_stride = out_features();
    y.resize(batch, out_stride);
    const int group = detail::group_size(kc, n_pix);
    const S* xd = x.data();
    S* yd = y.data();
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      const Eigen::Map<const Tensor<S>> w(weight_.value.data(), ci, kc);
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group, hi - b0));
        const Eigen::Index ld = n * n_pix;
        const S* g = xd + b0 * in_stride;
        if (n > 1) {
          S* tmp = detail::scratch<S>(1, ci * ld);
          detail::gather(g, in_stride, n, ci, n_pix, tmp);
          g = tmp;
        }
        S* col = detail::scratch<S>(0, kc * ld);
        detail::RowMap<S>(col, kc, ld, Eigen::OuterStride<>(ld)).noalias() =
            w.transpose() * detail::ConstRowMap<S>(g, ci, ld, Eigen::OuterStride<>(ld));
        for (int j = 0; j < n; ++j) {
          S* out = yd + (b0 + j) * out_stride;
          fill_bias(out);
          col2im(col + j * n_pix, ld, geom_, out);
        }
      }
    });
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.x = x;
  }

  /// Accumulates dL/dW, dL/db (unless frozen) and writes dL/dx when dx is not null.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    const Eigen::Index batch = cache.x.rows(), kc = geom_.rows(), n_pix = geom_.cols();
    const Eigen::Index ci = in_channels_, in_stride = in_features(), out_stride = out_features();
    if (dy.rows() != batch || dy.cols() != out_stride)
      throw std::invalid_argument(weight_.name + ": output gradient is " +
                                  std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
                                  ", expected " + std::to_string(batch) + "x" +
                                  std::to_string(out_stride));
    const bool need_w = !weight_.frozen, need_b = !bias_.frozen;
    if (dx) dx->resize(batch, in_stride);
    S* dxd = dx ? dx->data() : nullptr;
    const int parts = thread_count();
    const Eigen::Index np = weight_.size() + bias_.size();
    S* partials = detail::zeroed_partials<S>(parts, np);
    const int group = detail::group_size(kc, n_pix);
    const Eigen::Index area = Eigen::Index{geom_.height} * geom_.width;
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int k) {
      const Eigen::Map<const Tensor<S>> w(weight_.value.data(), ci, kc);
      Eigen::Map<Tensor<S>> dw(partials + k * np, ci, kc);
      S* db = partials + k * np + weight_.size();
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group, hi - b0));
        const Eigen::Index ld = n * n_pix;
        if (need_b)
          detail::channel_sums(dy.data() + b0 * out_stride, out_stride, n, geom_.channels, area,
                               db);
        if (!need_w && !dxd) continue;
        S* col = detail::scratch<S>(0, kc * ld);
        for (int j = 0; j < n; ++j)
          im2col(dy.data() + (b0 + j) * out_stride, geom_, col + j * n_pix, ld);
        const detail::ConstRowMap<S> cols(col, kc, ld, Eigen::OuterStride<>(ld));
        if (need_w) {
          const S* g = cache.x.data() + b0 * in_stride;
          if (n > 1) {
            S* tmp = detail::scratch<S>(1, ci * ld);
            detail::gather(g, in_stride, n, ci, n_pix, tmp);
            g = tmp;
          }
          dw.noalias() +=
              detail::ConstRowMap<S>(g, ci, ld, Eigen::OuterStride<>(ld)) * cols.transpose();
        }
        if (dxd) {
          if (n == 1) {
            detail::RowMap<S>(dxd + b0 * in_stride, ci, n_pix, Eigen::OuterStride<>(n_pix))
                .noalias() = w * cols;
          } else {
            S* tmp = detail::scratch<S>(2, ci * ld);
            detail::RowMap<S>(tmp, ci, ld, Eigen::OuterStride<>(ld)).noalias() = w * cols;
            detail::scatter(tmp, n, ci, n_pix, dxd + b0 * in_stride, in_stride);
          }
        }
      }
    });
    detail::reduce_partials(partials, parts, weight_, bias_);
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
  void fill_bias(S* y) const {
    const Eigen::Index area = Eigen::Index{geom_.height} * geom_.width;
    for (int c = 0; c < geom_.channels; ++c)
      std::fill(y + c * area, y + (c + 1) * area, bias_.value(0, c));
  }

  ConvGeometry geom_;
  int in_channels_ = 0;
  Parameter<S> weight_, bias_;
};

}  // namespace lookaround::nn
