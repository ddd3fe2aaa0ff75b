// normalize_run: one contiguous run of values standardised to zero mean and unit (biased)
// variance, the step LayerNorm (a row) and InstanceNorm2d (a channel of an image) share.
#pragma once

#include <cmath>
#include <cstddef>

namespace lookaround::nn::kernels {

/// xhat[k] = (x[k] - mean) / sqrt(var + eps) over the n values of x; returns 1 / sqrt(var + eps).
/// Two passes in double, as BatchNorm1d: the float result then matches PyTorch's.
template <class S, class Index>
double normalize_run(const S* x, Index n, double eps, S* xhat) {
  const double count = static_cast<double>(n);
  double mean = 0;
  for (Index k = 0; k < n; ++k) mean += static_cast<double>(x[k]);
  mean /= count;
  double ss = 0;
  for (Index k = 0; k < n; ++k) {
    const double d = static_cast<double>(x[k]) - mean;
    ss += d * d;
  }
  const double inv_std = 1.0 / std::sqrt(ss / count + eps);
  for (Index k = 0; k < n; ++k)
    xhat[k] = static_cast<S>((static_cast<double>(x[k]) - mean) * inv_std);
  return inv_std;
}

}  // namespace lookaround::nn::kernels
