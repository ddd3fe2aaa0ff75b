// MaxPool2d: PyTorch's nn.MaxPool2d without padding (floor output size), per channel over a
// batch of C*H*W images; ties go to the first maximum in the window, NaN propagates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/max_pool.hpp"
#include "lookaround/nn/kernels/pool_shape.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Max pooling without padding, as PyTorch's nn.MaxPool2d.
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
      : shape_(channels, kernel, stride, in_height, in_width, name) {}

  int out_height() const { return shape_.out_h; }
  int out_width() const { return shape_.out_w; }
  Eigen::Index in_features() const { return shape_.in_features(); }
  Eigen::Index out_features() const { return shape_.out_features(); }

  void forward(const Tensor<S>& x, Tensor<S>& y) const { run(x, y, nullptr); }
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    cache.argmax.resize(static_cast<std::size_t>(x.rows() * out_features()));
    cache.batch = x.rows();
    run(x, y, cache.argmax.data());
  }
  /// Routes each output gradient to the input that was the maximum.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    shape_.check_grad(dy.rows(), dy.cols(), cache.batch);
    if (!dx) return;
    dx->resize(cache.batch, in_features());
    const Eigen::Index in_area = shape_.in_area(), out_area = shape_.out_area();
    parallel_for(0, cache.batch * shape_.channels, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t bc = lo; bc < hi; ++bc)
        kernels::max_pool_plane_grad(shape_, cache.argmax.data() + bc * out_area,
                                     dy.data() + bc * out_area, dx->data() + bc * in_area);
    });
  }

  ParameterList<S> parameters() { return {}; }

 private:
  void run(const Tensor<S>& x, Tensor<S>& y, std::int32_t* argmax) const {
    shape_.check_input(x.cols());
    y.resize(x.rows(), out_features());
    const Eigen::Index in_area = shape_.in_area(), out_area = shape_.out_area();
    parallel_for(0, x.rows() * shape_.channels, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      for (std::ptrdiff_t bc = lo; bc < hi; ++bc)
        kernels::max_pool_plane(shape_, x.data() + bc * in_area, y.data() + bc * out_area,
                                argmax ? argmax + bc * out_area : nullptr);
    });
  }

  kernels::PoolShape shape_;
};

}  // namespace lookaround::nn
