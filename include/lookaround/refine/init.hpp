// pix2pix's initialisation (networks.init_weights, 'normal'): convolution weights N(0, 0.02),
// biases 0 (frozen before a norm), normalisation weights N(1, 0.02), drawn from the refiner's
// own lookaround::Rng.
#pragma once

#include "lookaround/core/random.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::refine {

/// Fills `p` with draws from N(mean, std).
template <class S>
void fill_normal(nn::Parameter<S>& p, double mean, double std, Rng& rng) {
  for (Eigen::Index k = 0; k < p.value.size(); ++k)
    p.value.data()[k] = static_cast<S>(mean + std * normal01(rng));
}

/// A convolution (or transposed one): weight N(0, 0.02), bias 0.
template <class Conv>
void init_conv(Conv& conv, Rng& rng) {
  fill_normal(conv.weight(), 0.0, 0.02, rng);
  conv.bias().value.setZero();
}

/// A normalisation layer: weight N(1, 0.02), bias 0.
template <class Norm>
void init_norm(Norm& norm, Rng& rng) {
  fill_normal(norm.weight(), 1.0, 0.02, rng);
  norm.bias().value.setZero();
}

/// A convolution followed by a norm has no bias in pix2pix's BatchNorm configuration (the
/// norm's mean removes it, so its gradient is 0): kept at 0 and frozen, so Adam skips it.
template <class Conv>
void freeze_bias(Conv& conv) {
  conv.bias().value.setZero();
  conv.bias().frozen = true;
}

}  // namespace lookaround::refine
