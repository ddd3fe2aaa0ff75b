// Conv2d: PyTorch's nn.Conv2d (square kernel, stride, zero padding), batched over rows of C*H*W
// images and split over the worker threads by sample: direct register-blocked kernels for stride
// 1 with enough channels (SENSE's conv2 and conv3), im2col + GEMM otherwise.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/direct_conv.hpp"
#include "lookaround/nn/im2col.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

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
        direct_(
            detail::DirectConv<S>::suitable(in_channels, out_channels, kernel, stride, padding)) {
    if (direct_) {
      fwd_ = {in_channels, out_channels, kernel, padding, in_height, in_width};
      // The input gradient is the output gradient convolved with the flipped, transposed
      // weights at padding kernel - 1 - padding.
      bwd_ = {out_channels, in_channels, kernel, kernel - 1 - padding, geom_.grid_h, geom_.grid_w};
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

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    check(x);
    if (direct_) return forward_direct(x, y);
    const Eigen::Index batch = x.rows(), kc = geom_.rows(), n_pix = geom_.cols();
    const Eigen::Index co = out_channels_, in_stride = in_features(), out_stride = out_features();
    y.resize(batch, out_stride);
    const int group = detail::group_size(kc, n_pix);
    const S* xd = x.data();
    S* yd = y.data();
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      const Eigen::Map<const Tensor<S>> w(weight_.value.data(), co, kc);
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group, hi - b0));
        const Eigen::Index ld = n * n_pix;
        S* col = detail::scratch<S>(0, kc * ld);
        for (int j = 0; j < n; ++j) im2col(xd + (b0 + j) * in_stride, geom_, col + j * n_pix, ld);
        const detail::ConstRowMap<S> cols(col, kc, ld, Eigen::OuterStride<>(ld));
        if (n == 1) {
          detail::RowMap<S> out(yd + b0 * out_stride, co, n_pix, Eigen::OuterStride<>(n_pix));
          out.noalias() = w * cols;
        } else {
          S* tmp = detail::scratch<S>(1, co * ld);
          detail::RowMap<S> out(tmp, co, ld, Eigen::OuterStride<>(ld));
          out.noalias() = w * cols;
          detail::scatter(tmp, n, co, n_pix, yd + b0 * out_stride, out_stride);
        }
        for (int j = 0; j < n; ++j) add_bias(yd + (b0 + j) * out_stride);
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
    const Eigen::Index co = out_channels_, in_stride = in_features(), out_stride = out_features();
    check_grad(dy, batch);
    if (direct_) return backward_direct(dy, dx, cache);
    const bool need_w = !weight_.frozen, need_b = !bias_.frozen;
    if (dx) dx->resize(batch, in_stride);
    S* dxd = dx ? dx->data() : nullptr;
    const int parts = thread_count();
    const Eigen::Index np = weight_.size() + bias_.size();
    S* partials = detail::zeroed_partials<S>(parts, np);
    const int group = detail::group_size(kc, n_pix);
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int k) {
      const Eigen::Map<const Tensor<S>> w(weight_.value.data(), co, kc);
      Eigen::Map<Tensor<S>> dw(partials + k * np, co, kc);
      S* db = partials + k * np + weight_.size();
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group, hi - b0));
        const Eigen::Index ld = n * n_pix;
        const S* g = dy.data() + b0 * out_stride;
        if (n > 1) {
          S* tmp = detail::scratch<S>(1, co * ld);
          detail::gather(g, out_stride, n, co, n_pix, tmp);
          g = tmp;
        }
        const detail::ConstRowMap<S> grads(g, co, ld, Eigen::OuterStride<>(ld));
        if (need_w) {
          S* col = detail::scratch<S>(0, kc * ld);
          for (int j = 0; j < n; ++j)
            im2col(cache.x.data() + (b0 + j) * in_stride, geom_, col + j * n_pix, ld);
          dw.noalias() +=
              grads * detail::ConstRowMap<S>(col, kc, ld, Eigen::OuterStride<>(ld)).transpose();
        }
        if (need_b) detail::channel_sums(dy.data() + b0 * out_stride, out_stride, n, co, n_pix, db);
        if (dxd) {
          S* dcol = detail::scratch<S>(2, kc * ld);
          detail::RowMap<S>(dcol, kc, ld, Eigen::OuterStride<>(ld)).noalias() =
              w.transpose() * grads;
          for (int j = 0; j < n; ++j) {
            S* out = dxd + (b0 + j) * in_stride;
            std::fill(out, out + in_stride, S(0));
            col2im(dcol + j * n_pix, ld, geom_, out);
          }
        }
      }
    });
    detail::reduce_partials(partials, parts, weight_, bias_);
  }

  ParameterList<S> parameters() { return {&weight_, &bias_}; }

 private:
  void forward_direct(const Tensor<S>& x, Tensor<S>& y) const {
    const Eigen::Index in_stride = in_features(), out_stride = out_features();
    y.resize(x.rows(), out_stride);
    // Packed once on the calling thread, read by every worker.
    S* packed = detail::direct_scratch<S>(0, fwd_.packed_size());
    fwd_.pack_weights(weight_.value.data(), packed);
    S* bias = detail::direct_scratch<S>(1, fwd_.out_c_pad);
    std::fill(bias, bias + fwd_.out_c_pad, S(0));
    std::copy(bias_.value.data(), bias_.value.data() + out_channels_, bias);
    detail::for_each_item(static_cast<int>(x.rows()), [&](int b) {
      S* xp = detail::direct_scratch<S>(2, fwd_.padded_size());
      fwd_.pad_image(x.data() + b * in_stride, xp);
      fwd_.run(xp, packed, bias, y.data() + b * out_stride);
    });
  }
  void backward_direct(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    const Eigen::Index batch = cache.x.rows(), n_pix = geom_.cols(), taps = geom_.rows();
    const Eigen::Index co = out_channels_, in_stride = in_features(), out_stride = out_features();
    const Eigen::Index pad_c = fwd_.out_c_pad, packed = fwd_.packed_size();
    const bool need_w = !weight_.frozen, need_b = !bias_.frozen;
    if (dx) dx->resize(batch, in_stride);
    S* flipped = nullptr;
    if (dx) {
      flipped = detail::direct_scratch<S>(0, bwd_.packed_size());
      bwd_.pack_flipped(weight_.value.data(), flipped);
    }
    // Gradients are summed per item of consecutive samples, whichever thread runs it, and the
    // items added in order: results do not depend on the thread count at all.
    const int items = static_cast<int>(std::min<Eigen::Index>(batch, max_items));
    S* dwt = need_w ? detail::direct_scratch<S>(3, items * packed) : nullptr;
    S* db = need_b ? detail::direct_scratch<S>(1, items * co) : nullptr;
    if (dwt) std::fill(dwt, dwt + items * packed, S(0));
    if (db) std::fill(db, db + items * co, S(0));
    detail::for_each_item(items, [&](int item) {
      const Eigen::Index lo = batch * item / items, hi = batch * (item + 1) / items;
      for (Eigen::Index b = lo; b < hi; ++b) {
        const S* g = dy.data() + b * out_stride;
        if (need_w) {
          S* xp = detail::direct_scratch<S>(2, fwd_.padded_size());
          S* dyt = detail::direct_scratch<S>(4, n_pix * pad_c);
          fwd_.pad_image(cache.x.data() + b * in_stride, xp);
          fwd_.to_channels_last(g, dyt);
          fwd_.accumulate_weight_grad(xp, dyt, dwt + item * packed);
        }
        if (dx) {
          S* gp = detail::direct_scratch<S>(5, bwd_.padded_size());
          bwd_.pad_image(g, gp);
          bwd_.run(gp, flipped, nullptr, dx->data() + b * in_stride);
        }
      }
      if (need_b)
        detail::channel_sums(dy.data() + lo * out_stride, out_stride, static_cast<int>(hi - lo), co,
                             n_pix, db + item * co);
    });
    using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
    for (int item = 1; item < items; ++item) {
      if (dwt) Eigen::Map<Vec>(dwt, packed) += Eigen::Map<const Vec>(dwt + item * packed, packed);
      if (db) Eigen::Map<Vec>(db, co) += Eigen::Map<const Vec>(db + item * co, co);
    }
    if (dwt)
      for (Eigen::Index o = 0; o < co; ++o)
        for (Eigen::Index t = 0; t < taps; ++t) weight_.grad(o, t) += dwt[t * pad_c + o];
    if (db)
      for (Eigen::Index o = 0; o < co; ++o) bias_.grad(0, o) += db[o];
  }
  // Items of the backward pass: enough for one stalled thread to cost little, few enough that
  // their partial gradients stay cache-sized.
  static constexpr Eigen::Index max_items = 8;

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
    if (dy.rows() != batch || dy.cols() != out_features())
      throw std::invalid_argument(weight_.name + ": output gradient is " +
                                  std::to_string(dy.rows()) + "x" + std::to_string(dy.cols()) +
                                  ", expected " + std::to_string(batch) + "x" +
                                  std::to_string(out_features()));
  }
  void check(const Tensor<S>& x) const {
    if (x.cols() != in_features())
      throw std::invalid_argument(
          weight_.name + ": input has " + std::to_string(x.cols()) + " features, expected " +
          std::to_string(in_features()) + " (" + std::to_string(geom_.channels) + "x" +
          std::to_string(geom_.height) + "x" + std::to_string(geom_.width) + ")");
  }
  void add_bias(S* y) const {
    const Eigen::Index n_pix = geom_.cols();
    for (int c = 0; c < out_channels_; ++c) {
      const S b = bias_.value(0, c);
      for (Eigen::Index p = 0; p < n_pix; ++p) y[c * n_pix + p] += b;
    }
  }

  ConvGeometry geom_;
  int out_channels_ = 0;
  Parameter<S> weight_, bias_;
  bool direct_ = false;
  detail::DirectConv<S> fwd_, bwd_;  // the direct kernels' shapes, when direct_
};

}  // namespace lookaround::nn
