// The shape checks every weight layer makes before touching memory, with the error text that
// names the layer (by its weight's name) and what it expected.
#pragma once

#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// "CxHxW", for messages about image-shaped features.
inline std::string chw(int c, int h, int w) {
  return std::to_string(c) + "x" + std::to_string(h) + "x" + std::to_string(w);
}

/// Throws std::invalid_argument unless x has `features` columns; `shape` (e.g. chw(...)) is
/// appended to the message when given.
template <class S>
void check_input_features(const std::string& layer, const Tensor<S>& x, Eigen::Index features,
                          const std::string& shape = "") {
  if (x.cols() != features)
    throw std::invalid_argument(layer + ": input has " + std::to_string(x.cols()) +
                                " features, expected " + std::to_string(features) +
                                (shape.empty() ? "" : " (" + shape + ")"));
}

/// Throws std::invalid_argument unless the output gradient dy is batch x features.
template <class S>
void check_output_gradient(const std::string& layer, const Tensor<S>& dy, Eigen::Index batch,
                           Eigen::Index features) {
  if (dy.rows() != batch || dy.cols() != features)
    throw std::invalid_argument(layer + ": output gradient is " + std::to_string(dy.rows()) + "x" +
                                std::to_string(dy.cols()) + ", expected " + std::to_string(batch) +
                                "x" + std::to_string(features));
}

}  // namespace lookaround::nn
