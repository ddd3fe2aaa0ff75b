// times_transposed: y = x W^T for a weight W (out x in, row-major) as Linear and LSTM store it,
// with the weight's rows split over the worker threads when the batch is too small to split.
#pragma once

#include <Eigen/Core>

#include "lookaround/core/parallel.hpp"

namespace lookaround::nn::kernels {

/// WRITES (add: ACCUMULATES) y = x W^T. At one or two rows a batch cannot be split, and the
/// product only reads W (the LSTM's is 2 MB, past a core's cache): each thread then reads
/// half of W. The split falls on multiples of 16 rows, so every output row is computed by the
/// same code as unsplit and the result does not depend on the thread count.
template <class Out, class X, class W>
void times_transposed(const X& x, const W& w, Out& y, bool add = false) {
  constexpr Eigen::Index block = 16, min_weights = Eigen::Index{1} << 17;
  const Eigen::Index n = w.rows();
  const bool split = x.rows() <= 2 && thread_count() > 1 && w.size() >= min_weights;
  if (!split) {
    if (add)
      y.noalias() += x * w.transpose();
    else
      y.noalias() = x * w.transpose();
    return;
  }
  if (!add) y.resize(x.rows(), n);
  parallel_for(0, (n + block - 1) / block, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
    const Eigen::Index a = lo * block, len = std::min(n, hi * block) - a;
    auto part = y.middleCols(a, len);
    if (add)
      part.noalias() += x * w.middleRows(a, len).transpose();
    else
      part.noalias() = x * w.middleRows(a, len).transpose();
  });
}

}  // namespace lookaround::nn::kernels
