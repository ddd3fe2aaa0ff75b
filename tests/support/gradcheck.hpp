// Finite-difference gradient checking for tests: central differences in double against an
// analytic gradient, reported as a relative error ||a - n|| / max(||a||, ||n||).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <lookaround/core/random.hpp>
#include <lookaround/nn/tensor.hpp>

namespace lookaround::testing {

/// Relative error between the analytic gradient `analytic` of `loss` with respect to the values
/// at `values` (count of them) and central differences of step `eps`. At most `max_checks`
/// coordinates are probed, spread evenly, so large tensors stay cheap. (A gradient that is zero
/// in exact arithmetic, like a bias feeding a training-mode BatchNorm, has no meaningful relative
/// error: check such a gradient for being zero instead.)
inline double gradient_error(double* values, std::size_t count, const double* analytic,
                             const std::function<double()>& loss, double eps = 1e-6,
                             std::size_t max_checks = 200) {
  const std::size_t stride = std::max<std::size_t>(1, count / max_checks);
  double diff2 = 0, a2 = 0, n2 = 0;
  for (std::size_t k = 0; k < count; k += stride) {
    const double saved = values[k];
    values[k] = saved + eps;
    const double up = loss();
    values[k] = saved - eps;
    const double down = loss();
    values[k] = saved;
    const double numeric = (up - down) / (2 * eps);
    diff2 += (numeric - analytic[k]) * (numeric - analytic[k]);
    a2 += analytic[k] * analytic[k];
    n2 += numeric * numeric;
  }
  const double scale = std::max({std::sqrt(a2), std::sqrt(n2), 1e-12});
  return std::sqrt(diff2) / scale;
}

inline double gradient_error(nn::Tensor<double>& values, const nn::Tensor<double>& analytic,
                             const std::function<double()>& loss, double eps = 1e-6,
                             std::size_t max_checks = 200) {
  return gradient_error(values.data(), static_cast<std::size_t>(values.size()), analytic.data(),
                        loss, eps, max_checks);
}

/// A tensor of uniform values in [lo, hi) (seeded), for inputs and loss weights.
inline nn::Tensor<double> random_tensor(Eigen::Index rows, Eigen::Index cols, Rng& rng,
                                        double lo = -1.0, double hi = 1.0) {
  nn::Tensor<double> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = uniform(rng, lo, hi);
  return t;
}

/// The test loss sum(y .* r): its gradient with respect to y is r, so a check of dL/dx and
/// dL/dW covers the whole Jacobian contracted with a random direction.
inline double weighted_sum(const nn::Tensor<double>& y, const nn::Tensor<double>& r) {
  return (y.array() * r.array()).sum();
}

/// Checks a layer with a weight and a bias (Linear, Conv2d, ConvTranspose2d, ...): dL/dx, dL/dW
/// and dL/db of L = sum(y .* r) for a random batch against central differences; returns the
/// three relative errors.
template <class Layer>
std::array<double, 3> layer_gradient_errors(Layer& layer, Eigen::Index batch, Rng& rng) {
  auto x = random_tensor(batch, layer.in_features(), rng);
  const auto r = random_tensor(batch, layer.out_features(), rng);
  nn::Tensor<double> y, dx;
  typename Layer::Cache cache;
  layer.forward(x, y, cache);
  layer.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    layer.forward(x, out);
    return weighted_sum(out, r);
  };
  return {gradient_error(x, dx, loss),
          gradient_error(layer.weight().value, layer.weight().grad, loss),
          gradient_error(layer.bias().value, layer.bias().grad, loss)};
}

}  // namespace lookaround::testing
