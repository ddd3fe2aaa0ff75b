// clip_grad_norm: PyTorch's torch.nn.utils.clip_grad_norm_ (global L2 norm over the gradients of
// all non-frozen parameters), refusing a non-finite norm instead of spreading NaN.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::optim {

/// The L2 norm of all non-frozen gradients taken together, summed in double.
template <class S>
double grad_norm(const nn::ParameterList<S>& params) {
  double sum = 0;
  for (const nn::Parameter<S>* p : params) {
    if (!p) throw std::invalid_argument("clip_grad_norm: null parameter");
    if (p->frozen) continue;
    double mine = 0;
    for (Eigen::Index k = 0; k < p->grad.size(); ++k) {
      const double g = static_cast<double>(p->grad.data()[k]);
      mine += g * g;
    }
    if (!std::isfinite(mine))
      throw std::domain_error("clip_grad_norm: the gradient of " + p->name +
                              " is not finite (NaN or inf), so it cannot be clipped");
    sum += mine;
  }
  return std::sqrt(sum);
}

/// Scales every non-frozen gradient by max_norm / (total + 1e-6) when the total norm exceeds
/// max_norm (as PyTorch does, so the result lands just under max_norm); returns the total norm
/// before clipping. A NaN or infinite gradient is an error naming the parameter.
template <class S>
double clip_grad_norm(const nn::ParameterList<S>& params, double max_norm) {
  if (!(max_norm > 0) || !std::isfinite(max_norm))
    throw std::invalid_argument("clip_grad_norm: max_norm must be positive and finite, got " +
                                std::to_string(max_norm));
  const double total = grad_norm(params);
  if (!std::isfinite(total))
    throw std::domain_error("clip_grad_norm: the total gradient norm overflows");
  const double coef = max_norm / (total + 1e-6);
  if (coef < 1.0)
    for (nn::Parameter<S>* p : params)
      if (!p->frozen) p->grad *= static_cast<S>(coef);
  return total;
}

}  // namespace lookaround::optim
