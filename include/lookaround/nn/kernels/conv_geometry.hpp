// ConvGeometry: a convolution's shape seen from its column matrix, and PyTorch's output-size
// rule, shared by the convolution and pooling layers and their kernels.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace lookaround::nn {

/// A convolution seen from its column matrix. The "image" side is the tensor the kernel slides
/// over (Conv2d's input, ConvTranspose2d's output), the "grid" side the tensor with one column
/// per kernel position (Conv2d's output, ConvTranspose2d's input). The column matrix has
/// channels * kernel^2 rows, ordered (c, ki, kj) as PyTorch's weights, and grid_h * grid_w columns.
struct ConvGeometry {
  int channels = 0, height = 0, width = 0;
  int kernel = 1, stride = 1, padding = 0;
  int grid_h = 0, grid_w = 0;

  Eigen::Index rows() const { return Eigen::Index{channels} * kernel * kernel; }
  Eigen::Index cols() const { return Eigen::Index{grid_h} * grid_w; }
  Eigen::Index image_size() const { return Eigen::Index{channels} * height * width; }
  /// The grid positions g in [lo, hi) with 0 <= g * stride + offset < extent.
  void valid_range(int offset, int extent, int count, int& lo, int& hi) const {
    lo = offset >= 0 ? 0 : (-offset + stride - 1) / stride;
    hi = extent - 1 - offset < 0 ? 0 : std::min(count, (extent - 1 - offset) / stride + 1);
    lo = std::min(lo, hi);
  }
};

/// PyTorch's output size of a convolution, floor((in + 2 pad - kernel) / stride) + 1; throws
/// when the kernel does not fit.
inline int conv_output_size(int in, int kernel, int stride, int padding, const std::string& who) {
  if (in < 1 || kernel < 1 || stride < 1 || padding < 0)
    throw std::invalid_argument(who + ": sizes must be positive (input " + std::to_string(in) +
                                ", kernel " + std::to_string(kernel) + ", stride " +
                                std::to_string(stride) + ", padding " + std::to_string(padding) +
                                ")");
  if (in + 2 * padding < kernel)
    throw std::invalid_argument(who + ": kernel " + std::to_string(kernel) +
                                " is larger than the padded input " +
                                std::to_string(in + 2 * padding));
  return (in + 2 * padding - kernel) / stride + 1;
}

}  // namespace lookaround::nn
