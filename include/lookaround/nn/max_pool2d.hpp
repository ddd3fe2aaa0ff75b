// MaxPool2d: PyTorch's nn.MaxPool2d without padding (floor output size), per channel over a
// batch of C*H*W images; ties go to the first maximum in the window, NaN propagates.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/im2col.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

template <class S>
class MaxPool2d {
 public:
  using Scalar = S;
  /// What backward needs from forward: for each output, the input position (within its
  /// image) of the maximum.
  struct Cache {
    std::vector<std::int32_t> argmax;
    Eigen::Index batch = 0;
  };

  MaxPool2d() = default;
  MaxPool2d(int channels, int kernel, int stride, int in_height, int in_width,
            const std::string& name = "max_pool")
      : name_(name),
        channels_(positive(channels, name)),
        kernel_(kernel),
        stride_(stride),
        in_h_(in_height),
        in_w_(in_width),
        out_h_(conv_output_size(in_height, kernel, stride, 0, name)),
        out_w_(conv_output_size(in_width, kernel, stride, 0, name)) {}

  int out_height() const { return out_h_; }
  int out_width() const { return out_w_; }
  Eigen::Index in_features() const { return Eigen::Index{channels_} * in_h_ * in_w_; }
  Eigen::Index out_features() const { return Eigen::Index{channels_} * out_h_ * out_w_; }

  void forward(const Tensor<S>& x, Tensor<S>& y) const { run(x, y, nullptr); }
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    cache.argmax.resize(static_cast<std::size_t>(x.rows() * out_features()));
    cache.batch = x.rows();
    run(x, y, cache.argmax.data());
  }
  /// Routes each output gradient to the input that was the maximum.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    if (dy.rows() != cache.batch || dy.cols() != out_features())
      throw std::invalid_argument(name_ + ": output gradient is " + std::to_string(dy.rows()) +
                                  "x" + std::to_string(dy.cols()) + ", expected " +
                                  std::to_string(cache.batch) + "x" +
                                  std::to_string(out_features()));
    if (!dx) return;
    dx->resize(cache.batch, in_features());
    const Eigen::Index in_area = Eigen::Index{in_h_} * in_w_,
                       out_area = Eigen::Index{out_h_} * out_w_;
    parallel_for(0, cache.batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      // Each chunk zeroes its own samples: one pass over memory it is about to touch anyway.
      std::fill(dx->data() + lo * in_features(), dx->data() + hi * in_features(), S(0));
      for (std::ptrdiff_t b = lo; b < hi; ++b)
        for (int c = 0; c < channels_; ++c) {
          const Eigen::Index o = b * out_features() + c * out_area;
          const std::int32_t* at = cache.argmax.data() + o;
          const S* g = dy.data() + o;
          S* d = dx->data() + b * in_features() + c * in_area;
          for (Eigen::Index p = 0; p < out_area; ++p) d[at[p]] += g[p];
        }
    });
  }

  ParameterList<S> parameters() { return {}; }

 private:
  static int positive(int channels, const std::string& name) {
    if (channels < 1) throw std::invalid_argument(name + ": channel count must be positive");
    return channels;
  }
  void run(const Tensor<S>& x, Tensor<S>& y, std::int32_t* argmax) const {
    if (x.cols() != in_features())
      throw std::invalid_argument(name_ + ": input has " + std::to_string(x.cols()) +
                                  " features, expected " + std::to_string(in_features()) + " (" +
                                  std::to_string(channels_) + "x" + std::to_string(in_h_) + "x" +
                                  std::to_string(in_w_) + ")");
    y.resize(x.rows(), out_features());
    const Eigen::Index in_area = Eigen::Index{in_h_} * in_w_,
                       out_area = Eigen::Index{out_h_} * out_w_;
    const int in_w = in_w_, stride = stride_, phase_w = (in_w + stride - 1) / stride;
    parallel_for(0, x.rows() * channels_, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      // The plane's columns split by phase (column mod stride), so that the inputs a window
      // tap sees across a row of outputs are contiguous and the loop over outputs vectorises.
      thread_local std::vector<S> phases;
      phases.resize(static_cast<std::size_t>(stride_) * in_h_ * phase_w);
      for (std::ptrdiff_t bc = lo; bc < hi; ++bc) {
        const S* in = x.data() + bc * in_area;
        for (int r = 0; r < stride_; ++r)
          for (int i = 0; i < in_h_; ++i) {
            S* dst = phases.data() + (static_cast<std::size_t>(r) * in_h_ + i) * phase_w;
            const S* src = in + i * in_w_ + r;
            for (int q = 0, n = (in_w - r + stride - 1) / stride; q < n; ++q)
              dst[q] = src[q * stride];
          }
        S* out = y.data() + bc * out_area;
        std::int32_t* at = argmax ? argmax + bc * out_area : nullptr;
        for (int oy = 0; oy < out_h_; ++oy) {
          S* best = out + oy * out_w_;
          std::int32_t* best_at = at ? at + oy * out_w_ : nullptr;
          for (int ox = 0; ox < out_w_; ++ox) best[ox] = -std::numeric_limits<S>::infinity();
          if (best_at)
            for (int ox = 0; ox < out_w_; ++ox) best_at[ox] = oy * stride_ * in_w_ + ox * stride_;
          // Window taps in row-major order, so ties resolve as in PyTorch.
          for (int i = oy * stride_; i < oy * stride_ + kernel_; ++i)
            for (int j = 0; j < kernel_; ++j) {
              const S* v = phases.data() +
                           (static_cast<std::size_t>(j % stride_) * in_h_ + i) * phase_w +
                           j / stride_;
              if (best_at)
                take_max<true>(v, best, best_at, i * in_w_ + j);
              else
                take_max<false>(v, best, nullptr, 0);
            }
        }
      }
    });
  }
  /// best[ox] = v[ox] where v[ox] > best[ox] or is NaN (PyTorch's rule: the first maximum
  /// wins, NaN wins), recording the input position first + ox * stride.
  template <bool Track>
  void take_max(const S* v, S* best, std::int32_t* best_at, int first) const {
    // Locals, not members: a store through best_at could otherwise alias them, and the loop
    // would not vectorise.
    const int n = out_w_, stride = stride_;
    for (int ox = 0; ox < n; ++ox) {
      const S value = v[ox];
      const bool take = (value > best[ox]) | (value != value);
      best[ox] = take ? value : best[ox];
      if constexpr (Track) best_at[ox] = take ? first + ox * stride : best_at[ox];
    }
  }

  std::string name_;
  int channels_ = 0, kernel_ = 1, stride_ = 1, in_h_ = 0, in_w_ = 0, out_h_ = 0, out_w_ = 0;
};

}  // namespace lookaround::nn
