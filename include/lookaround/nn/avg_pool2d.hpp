// AvgPool2d: PyTorch's nn.AvgPool2d without padding (floor output size): the mean of each
// kernel x kernel window, per channel over a batch of C*H*W images.
#pragma once

#include <string>

#include "lookaround/nn/kernels/avg_pool.hpp"
#include "lookaround/nn/kernels/pool_shape.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Average pooling without padding, as PyTorch's nn.AvgPool2d.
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
      : shape_(channels, kernel, stride, in_height, in_width, name), kernel_(shape_) {}

  int out_height() const { return shape_.out_h; }
  int out_width() const { return shape_.out_w; }
  Eigen::Index in_features() const { return shape_.in_features(); }
  Eigen::Index out_features() const { return shape_.out_features(); }

  void forward(const Tensor<S>& x, Tensor<S>& y) const {
    shape_.check_input(x.cols());
    y.resize(x.rows(), out_features());
    kernel_.forward(x.data(), x.rows() * shape_.channels, y.data());
  }
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    forward(x, y);
    cache.batch = x.rows();
  }
  /// Spreads each output gradient evenly over its window.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    shape_.check_grad(dy.rows(), dy.cols(), cache.batch);
    if (!dx) return;
    dx->resize(cache.batch, in_features());
    kernel_.backward(dy.data(), cache.batch * shape_.channels, dx->data());
  }

  ParameterList<S> parameters() { return {}; }

 private:
  kernels::PoolShape shape_;
  kernels::AvgPoolKernel<S> kernel_;
};

}  // namespace lookaround::nn
