// Dropout: PyTorch's nn.Dropout(p): in training mode each value is zeroed with probability p and
// the rest scaled by 1/(1-p); in evaluation mode the identity. The masks come from the layer's own
// seeded lookaround::Rng, so a run is reproducible and draws from no other stream.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// Dropout, as PyTorch's nn.Dropout (new layers are in training mode, as in PyTorch).
template <class S>
class Dropout {
 public:
  using Scalar = S;
  /// What backward needs: the mask applied (0 or 1/(1-p) per value; empty: the identity).
  struct Cache {
    Tensor<S> mask;
  };

  explicit Dropout(double p = 0.5, std::uint64_t seed = 0, std::string name = "dropout")
      : p_(p), rng_(seed), name_(std::move(name)) {
    if (!(p >= 0.0 && p <= 1.0))
      throw std::invalid_argument(name_ + ": probability " + std::to_string(p) +
                                  " must be in [0, 1]");
  }

  double p() const { return p_; }
  const std::string& name() const { return name_; }
  void set_training(bool on) { training_ = on; }
  bool training() const { return training_; }
  /// Restarts the mask stream.
  void seed(std::uint64_t s) { rng_.seed(s); }

  /// Inference (or training without a backward); y may be x itself. In training mode this draws
  /// a mask, so it is not const (like BatchNorm1d's running statistics).
  void forward(const Tensor<S>& x, Tensor<S>& y) {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping the mask for backward.
  void forward(const Tensor<S>& x, Tensor<S>& y, Cache& cache) {
    if (!training_ || p_ == 0.0) {
      cache.mask.resize(0, 0);
      if (&y != &x) y = x;
      return;
    }
    // p = 1 zeroes everything (PyTorch does the same rather than divide by zero).
    const S keep = p_ >= 1.0 ? S(0) : static_cast<S>(1.0 / (1.0 - p_));
    cache.mask.resize(x.rows(), x.cols());
    y.resize(x.rows(), x.cols());
    S* m = cache.mask.data();
    const S* in = x.data();
    S* out = y.data();
    for (Eigen::Index k = 0, n = x.size(); k < n; ++k) {
      m[k] = uniform01(rng_) < p_ ? S(0) : keep;
      out[k] = in[k] * m[k];
    }
  }
  /// Writes dL/dx when dx is not null (no parameters); dx may be dy itself.
  void backward(const Tensor<S>& dy, Tensor<S>* dx, const Cache& cache) const {
    if (cache.mask.size() != 0 &&
        (dy.rows() != cache.mask.rows() || dy.cols() != cache.mask.cols()))
      throw std::invalid_argument(name_ + ": gradient is " + std::to_string(dy.rows()) + "x" +
                                  std::to_string(dy.cols()) + ", input was " +
                                  std::to_string(cache.mask.rows()) + "x" +
                                  std::to_string(cache.mask.cols()));
    if (!dx) return;
    if (cache.mask.size() == 0) {
      if (dx != &dy) *dx = dy;
      return;
    }
    dx->resize(dy.rows(), dy.cols());
    *dx = (dy.array() * cache.mask.array()).matrix();
  }

  ParameterList<S> parameters() { return {}; }

 private:
  double p_;
  Rng rng_;
  std::string name_;
  bool training_ = true;
};

}  // namespace lookaround::nn
