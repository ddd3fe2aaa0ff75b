// PoolShape: the shape of a 2-D pooling without padding (PyTorch's floor output size) and the
// checks both pooling layers make of their inputs and gradients.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "lookaround/nn/kernels/conv_geometry.hpp"

namespace lookaround::nn::kernels {

struct PoolShape {
  std::string name;
  int channels = 0, kernel = 1, stride = 1, in_h = 0, in_w = 0, out_h = 0, out_w = 0;

  PoolShape() = default;
  PoolShape(int channel_count, int kernel_size, int stride_, int in_height, int in_width,
            const std::string& layer)
      : name(layer),
        channels(positive(channel_count, layer)),
        kernel(kernel_size),
        stride(stride_),
        in_h(in_height),
        in_w(in_width),
        out_h(conv_output_size(in_height, kernel_size, stride_, 0, layer)),
        out_w(conv_output_size(in_width, kernel_size, stride_, 0, layer)) {}

  Eigen::Index in_area() const { return Eigen::Index{in_h} * in_w; }
  Eigen::Index out_area() const { return Eigen::Index{out_h} * out_w; }
  Eigen::Index in_features() const { return channels * in_area(); }
  Eigen::Index out_features() const { return channels * out_area(); }

  /// Throws unless an input has in_features() columns.
  void check_input(Eigen::Index cols) const {
    if (cols != in_features())
      throw std::invalid_argument(name + ": input has " + std::to_string(cols) +
                                  " features, expected " + std::to_string(in_features()) + " (" +
                                  std::to_string(channels) + "x" + std::to_string(in_h) + "x" +
                                  std::to_string(in_w) + ")");
  }
  /// Throws unless an output gradient is batch x out_features().
  void check_grad(Eigen::Index rows, Eigen::Index cols, Eigen::Index batch) const {
    if (rows != batch || cols != out_features())
      throw std::invalid_argument(name + ": output gradient is " + std::to_string(rows) + "x" +
                                  std::to_string(cols) + ", expected " + std::to_string(batch) +
                                  "x" + std::to_string(out_features()));
  }

 private:
  static int positive(int count, const std::string& layer) {
    if (count < 1) throw std::invalid_argument(layer + ": channel count must be positive");
    return count;
  }
};

}  // namespace lookaround::nn::kernels
