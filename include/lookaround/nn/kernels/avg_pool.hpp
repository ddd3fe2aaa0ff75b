// AvgPoolKernel: the mean of each window of many planes and its gradient — one GEMM with a 0/1
// window matrix for small planes, separable row and column sums otherwise.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/pool_shape.hpp"
#include "lookaround/nn/kernels/scratch.hpp"

namespace lookaround::nn::kernels {

template <class S>
class AvgPoolKernel {
 public:
  AvgPoolKernel() = default;
  explicit AvgPoolKernel(const PoolShape& shape) : p_(shape) {
    if (p_.in_area() * p_.out_area() > max_window_matrix) return;
    windows_.setZero(p_.in_area(), p_.out_area());
    for (int oy = 0; oy < p_.out_h; ++oy)
      for (int ox = 0; ox < p_.out_w; ++ox)
        for (int i = oy * p_.stride; i < oy * p_.stride + p_.kernel; ++i)
          for (int j = ox * p_.stride; j < ox * p_.stride + p_.kernel; ++j)
            windows_(i * p_.in_w + j, oy * p_.out_w + ox) = S(1);
  }

  /// WRITES y (planes of out_h x out_w) = the window means of x (planes of in_h x in_w).
  void forward(const S* x, Eigen::Index planes, S* y) const {
    // Small planes (SENSE's 15x15 and 7x7): every plane times the 0/1 window matrix is one
    // GEMM, far cheaper than thousands of tiny window loops.
    if (windows_.size() > 0) return planes_times(x, p_.in_area(), y, p_.out_area(), planes, false);
    parallel_for(0, planes, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      S* column_sums = scratch<buffer::PoolRow, S>(p_.in_w);
      for (std::ptrdiff_t plane = lo; plane < hi; ++plane) {
        const S* in = x + plane * p_.in_area();
        S* out = y + plane * p_.out_area();
        for (int oy = 0; oy < p_.out_h; ++oy) {
          // Down the window's rows first (contiguous, vectorises), then across its columns.
          std::fill(column_sums, column_sums + p_.in_w, S(0));
          for (int i = oy * p_.stride; i < oy * p_.stride + p_.kernel; ++i)
            for (int c = 0; c < p_.in_w; ++c) column_sums[c] += in[i * p_.in_w + c];
          for (int ox = 0; ox < p_.out_w; ++ox) {
            S sum = 0;
            for (int j = ox * p_.stride; j < ox * p_.stride + p_.kernel; ++j) sum += column_sums[j];
            out[oy * p_.out_w + ox] = sum / divisor();
          }
        }
      }
    });
  }

  /// WRITES dx (planes of in_h x in_w) = each output gradient spread evenly over its window.
  void backward(const S* dy, Eigen::Index planes, S* dx) const {
    if (windows_.size() > 0) return planes_times(dy, p_.out_area(), dx, p_.in_area(), planes, true);
    parallel_for(0, planes, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      S* spread = scratch<buffer::PoolRow, S>(p_.in_w);
      for (std::ptrdiff_t plane = lo; plane < hi; ++plane) {
        const S* g = dy + plane * p_.out_area();
        S* d = dx + plane * p_.in_area();
        std::fill(d, d + p_.in_area(), S(0));
        for (int oy = 0; oy < p_.out_h; ++oy) {
          // One row's worth of spread gradient, added to each row of the windows.
          std::fill(spread, spread + p_.in_w, S(0));
          for (int ox = 0; ox < p_.out_w; ++ox) {
            const S v = g[oy * p_.out_w + ox] / divisor();
            for (int j = ox * p_.stride; j < ox * p_.stride + p_.kernel; ++j) spread[j] += v;
          }
          for (int i = oy * p_.stride; i < oy * p_.stride + p_.kernel; ++i)
            for (int c = 0; c < p_.in_w; ++c) d[i * p_.in_w + c] += spread[c];
        }
      }
    });
  }

 private:
  S divisor() const { return S(p_.kernel * p_.kernel); }  // PyTorch divides, so do we
  /// to (planes x to_cols) = from (planes x from_cols) * windows_ (transposed when `back`)
  /// / divisor, over row blocks of planes in parallel when the work is worth a second thread.
  void planes_times(const S* from, Eigen::Index from_cols, S* to, Eigen::Index to_cols,
                    Eigen::Index planes, bool back) const {
    using Map = Eigen::Map<Matrix>;
    using ConstMap = Eigen::Map<const Matrix>;
    const auto block = [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      const ConstMap a(from + lo * from_cols, hi - lo, from_cols);
      Map out(to + lo * to_cols, hi - lo, to_cols);
      if (back)
        out.noalias() = a * windows_.transpose();
      else
        out.noalias() = a * windows_;
      out /= divisor();
    };
    if (planes * windows_.size() < parallel_work)
      block(0, planes, 0);
    else
      parallel_for(0, planes, block);
  }

  // Window matrices up to this many entries (a 15x15 -> 7x7 pool has 11025); multiply-adds
  // below parallel_work run on one thread, where waking the second costs more than it saves.
  static constexpr Eigen::Index max_window_matrix = 16384, parallel_work = 1 << 18;
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  PoolShape p_;
  Matrix windows_;  // in_area x out_area, 1 where an input lies in an output's window
};

}  // namespace lookaround::nn::kernels
