// AvgPool2d: PyTorch's nn.AvgPool2d without padding (floor output size): the mean of each
// kernel x kernel window, per channel over a batch of C*H*W images (small planes as one GEMM).
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/pool_shape.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

template <class S>
class AvgPool2d {
 public:
  using Scalar = S;
  /// Backward needs nothing but the batch size.
  struct Cache {
    Eigen::Index batch = 0;
  };

  AvgPool2d() = default;
  AvgPool2d(int channels, int kernel, int stride, int in_height, int in_width,
            const std::string& name = "avg_pool")
      : shape_(channels, kernel, stride, in_height, in_width, name),
        channels_(shape_.channels),
        kernel_(kernel),
        stride_(stride),
        in_h_(in_height),
        in_w_(in_width),
        out_h_(shape_.out_h),
        out_w_(shape_.out_w) {
    if (in_area() * out_area() <= max_window_matrix) {
      windows_.setZero(in_area(), out_area());
      for (int oy = 0; oy < out_h_; ++oy)
        for (int ox = 0; ox < out_w_; ++ox)
          for (int i = oy * stride_; i < oy * stride_ + kernel_; ++i)
            for (int j = ox * stride_; j < ox * stride_ + kernel_; ++j)
              windows_(i * in_w_ + j, oy * out_w_ + ox) = S(1);
    }
  }

  int out_height() const { return out_h_; }
  int out_width() const { return out_w_; }
  Eigen::Index in_features() const { return shape_.in_features(); }
  Eigen::Index out_features() const { return shape_.out_features(); }

  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    shape_.check_input(x.cols());
    y.resize(x.rows(), out_features());
    const S divisor = S(kernel_ * kernel_);  // PyTorch divides, so do we
    if (windows_.size() > 0) {
      // Small planes (SENSE's 15x15 and 7x7): every plane times the 0/1 window matrix is one
      // GEMM, far cheaper than thousands of tiny window loops.
      planes_times(x.data(), in_area(), y.data(), out_area(), x.rows() * channels_, false, divisor);
      return;
    }
    parallel_for(0, x.rows() * channels_, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t bc = lo; bc < hi; ++bc) {
        const S* in = x.data() + bc * in_h_ * in_w_;
        S* out = y.data() + bc * out_h_ * out_w_;
        for (int oy = 0; oy < out_h_; ++oy)
          for (int ox = 0; ox < out_w_; ++ox) {
            S sum = 0;
            for (int i = oy * stride_; i < oy * stride_ + kernel_; ++i)
              for (int j = ox * stride_; j < ox * stride_ + kernel_; ++j) sum += in[i * in_w_ + j];
            out[oy * out_w_ + ox] = sum / divisor;
          }
      }
    });
  }
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.batch = x.rows();
  }
  /// Spreads each output gradient evenly over its window.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    shape_.check_grad(dy.rows(), dy.cols(), cache.batch);
    if (!dx) return;
    const S divisor = S(kernel_ * kernel_);  // PyTorch divides, so do we
    if (windows_.size() > 0) {
      dx->resize(cache.batch, in_features());
      planes_times(dy.data(), out_area(), dx->data(), in_area(), cache.batch * channels_, true,
                   divisor);
      return;
    }
    dx->setZero(cache.batch, in_features());
    parallel_for(0, cache.batch * channels_, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t bc = lo; bc < hi; ++bc) {
        const S* g = dy.data() + bc * out_h_ * out_w_;
        S* d = dx->data() + bc * in_h_ * in_w_;
        for (int oy = 0; oy < out_h_; ++oy)
          for (int ox = 0; ox < out_w_; ++ox) {
            const S v = g[oy * out_w_ + ox] / divisor;
            for (int i = oy * stride_; i < oy * stride_ + kernel_; ++i)
              for (int j = ox * stride_; j < ox * stride_ + kernel_; ++j) d[i * in_w_ + j] += v;
          }
      }
    });
  }

  ParameterList<S> parameters() { return {}; }

 private:
  Eigen::Index in_area() const { return shape_.in_area(); }
  Eigen::Index out_area() const { return shape_.out_area(); }
  /// to (planes x to_cols) = from (planes x from_cols) * windows_ (transposed when `back`)
  /// / divisor, over row blocks of planes in parallel when the work is worth a second thread.
  void planes_times(const S* from, Eigen::Index from_cols, S* to, Eigen::Index to_cols,
                    Eigen::Index planes, bool back, S divisor) const {
    using Map = Eigen::Map<Tensor<S>>;
    using ConstMap = Eigen::Map<const Tensor<S>>;
    const auto block = [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      const ConstMap a(from + lo * from_cols, hi - lo, from_cols);
      Map out(to + lo * to_cols, hi - lo, to_cols);
      if (back)
        out.noalias() = a * windows_.transpose();
      else
        out.noalias() = a * windows_;
      out /= divisor;
    };
    if (planes * windows_.size() < parallel_work)
      block(0, planes, 0);
    else
      parallel_for(0, planes, block);
  }

  // Window matrices up to this many entries (a 15x15 -> 7x7 pool has 11025); multiply-adds
  // below parallel_work run on one thread, where waking the second costs more than it saves.
  static constexpr Eigen::Index max_window_matrix = 16384, parallel_work = 1 << 18;

  kernels::PoolShape shape_;
  // Copies of shape_'s fields for the window loops.
  int channels_ = 0, kernel_ = 1, stride_ = 1, in_h_ = 0, in_w_ = 0, out_h_ = 0, out_w_ = 0;
  Tensor<S> windows_;  // in_area x out_area, 1 where an input lies in an output's window
};

}  // namespace lookaround::nn
