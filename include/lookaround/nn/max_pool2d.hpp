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
    dx->setZero(cache.batch, in_features());
    const Eigen::Index in_area = Eigen::Index{in_h_} * in_w_,
                       out_area = Eigen::Index{out_h_} * out_w_;
    parallel_for(0, cache.batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t b = lo; b < hi; ++b)
        for (int c = 0; c < channels_; ++c) {
          const Eigen::Index o = b * out_features() + c * out_area;
          S* d = dx->data() + b * in_features() + c * in_area;
          for (Eigen::Index p = 0; p < out_area; ++p)
            d[cache.argmax[static_cast<std::size_t>(o + p)]] += dy.data()[o + p];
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
    parallel_for(0, x.rows(), [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t b = lo; b < hi; ++b)
        for (int c = 0; c < channels_; ++c) {
          const S* in = x.data() + b * in_features() + c * in_area;
          const Eigen::Index o = b * out_features() + c * out_area;
          S* out = y.data() + o;
          std::int32_t* at = argmax ? argmax + o : nullptr;
          // Window positions outermost, outputs of a row innermost: every output still sees its
          // window in row-major order (so ties resolve as in PyTorch), while the independent
          // outputs of a row overlap instead of forming one long dependency chain.
          for (int oy = 0; oy < out_h_; ++oy) {
            S* best = out + oy * out_w_;
            std::int32_t* best_at = at ? at + oy * out_w_ : nullptr;
            for (int ox = 0; ox < out_w_; ++ox) best[ox] = -std::numeric_limits<S>::infinity();
            if (best_at)
              for (int ox = 0; ox < out_w_; ++ox) best_at[ox] = oy * stride_ * in_w_ + ox * stride_;
            for (int i = oy * stride_; i < oy * stride_ + kernel_; ++i)
              for (int j = 0; j < kernel_; ++j) {
                const S* row = in + i * in_w_ + j;
                for (int ox = 0; ox < out_w_; ++ox) {
                  const S v = row[ox * stride_];
                  // PyTorch's rule: the first maximum wins, NaN wins.
                  const bool take = v > best[ox] || v != v;
                  best[ox] = take ? v : best[ox];
                  if (best_at) best_at[ox] = take ? i * in_w_ + ox * stride_ + j : best_at[ox];
                }
              }
          }
        }
    });
  }

  std::string name_;
  int channels_ = 0, kernel_ = 1, stride_ = 1, in_h_ = 0, in_w_ = 0, out_h_ = 0, out_w_ = 0;
};

}  // namespace lookaround::nn
