// ConvTranspose2dLeakyReLU: ConvTranspose2d followed by LeakyReLU(slope > 0) as one layer, the
// activation applied in the convolution's epilogue and its derivative as backward reads dy, so
// that neither pass writes or reads the pre-activation (DECODE's up-steps: 12.5 MB each at the
// largest scale and batch 32). Parameters and results are those of the two layers in a Chain.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "lookaround/nn/conv_transpose2d.hpp"

namespace lookaround::nn {

/// A transposed convolution and LeakyReLU fused into one layer.
template <class S>
class ConvTranspose2dLeakyReLU {
 public:
  using Scalar = S;
  /// What backward needs: the convolution's (its input) and the output, whose sign is the
  /// pre-activation's.
  struct Cache {
    typename ConvTranspose2d<S>::Cache conv;
    Tensor<S> y;
  };

  ConvTranspose2dLeakyReLU(ConvTranspose2d<S> conv, double negative_slope)
      : conv_(std::move(conv)), slope_(static_cast<S>(negative_slope)) {
    if (!std::isfinite(negative_slope) || negative_slope <= 0)
      throw std::invalid_argument(conv_.weight().name +
                                  ": a fused LeakyReLU needs a positive finite slope");
  }

  ConvTranspose2d<S>& conv() { return conv_; }
  const ConvTranspose2d<S>& conv() const { return conv_; }
  S negative_slope() const { return slope_; }
  Eigen::Index in_features() const { return conv_.in_features(); }
  Eigen::Index out_features() const { return conv_.out_features(); }

  /// Inference.
  void forward(const Tensor<S>& x, Tensor<S>& y) const { conv_.forward_leaky_relu(x, y, slope_); }
  /// Training: as above, keeping the input and the output for backward.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) const {
    conv_.forward_leaky_relu(x, y, slope_);
    cache.conv.x = x;
    cache.y = y;
  }
  /// Accumulates the convolution's parameter gradients (unless frozen) and writes dL/dx when dx
  /// is not null.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) {
    backward(dy, dx, cache.conv.x, cache.y);
  }
  /// The same for a caller that keeps forward's input x and output y itself: in a stack of
  /// these (DECODE) each output is the next input, and Caches would hold every map twice more.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Tensor<S>& x, const Tensor<S>& y) {
    conv_.backward_leaky_relu(dy, dx, x, y, slope_);
  }

  ParameterList<S> parameters() { return conv_.parameters(); }

 private:
  ConvTranspose2d<S> conv_;
  S slope_;
};

}  // namespace lookaround::nn
