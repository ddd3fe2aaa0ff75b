// Parameter initialisation: Xavier (as published) and PyTorch's defaults, drawn from
// lookaround::Rng.
#pragma once

#include <cmath>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

enum class Init {
  xavier,  ///< weights Xavier-uniform U(-a, a), a = sqrt(6 / (fan_in + fan_out)); biases zero
  pytorch  ///< PyTorch's layer defaults: weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in))
};

/// Fills `t` with draws from U(-bound, bound).
template <class Scalar>
void fill_uniform(Tensor<Scalar>& t, double bound, Rng& rng) {
  for (Eigen::Index k = 0; k < t.size(); ++k)
    t.data()[k] = static_cast<Scalar>(uniform(rng, -bound, bound));
}

/// Initialises a weight of the given fans and its bias (may be null) by `init`.
template <class Scalar>
void initialise(Parameter<Scalar>& weight, Parameter<Scalar>* bias, double fan_in, double fan_out,
                Init init, Rng& rng) {
  if (init == Init::xavier) {
    fill_uniform(weight.value, std::sqrt(6.0 / (fan_in + fan_out)), rng);
    if (bias) bias->value.setZero();
  } else {
    // kaiming_uniform_(a = sqrt(5)) reduces to U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
    const double bound = 1.0 / std::sqrt(fan_in);
    fill_uniform(weight.value, bound, rng);
    if (bias) fill_uniform(bias->value, bound, rng);
  }
}

}  // namespace lookaround::nn
