// The layer contract: what forward and backward of every feed-forward layer read, write and
// accumulate, as a concept, so that the kernels behind a layer can change without its callers.
#pragma once

#include <concepts>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A feed-forward layer over batches (rows of a Tensor):
///
/// - `forward(x, y)` (inference) READS x and the parameters and WRITES y, resizing it; it
///   keeps nothing. `forward(x, y, cache)` (training) does the same and also WRITES into
///   `cache` (a `L::Cache`, owned by the caller) what backward needs. The cache is all the
///   state between the two calls: one layer object serves any number of in-flight caches
///   (T glimpses, one cache each).
/// - `backward(dy, dx, cache)` READS dy, the cache and the parameters' values; it ACCUMULATES
///   (+=) into the gradient of every parameter that is not frozen (frozen ones stay untouched),
///   and, when dx is not null, WRITES (overwrites, resizing) dL/dx into *dx; with a null dx it
///   skips the input gradient. Calling backward twice with one cache therefore doubles the
///   parameter gradients and writes the same dx twice.
/// - Bad input (shapes, a training batch BatchNorm1d cannot normalise) throws
///   std::invalid_argument naming the layer.
/// - Scratch: besides tables fixed at construction, a layer keeps nothing between calls but
///   grow-only per-thread buffers (kernels/scratch.hpp), which steady-state calls reuse
///   without allocating.
/// - Aliasing: only the element-wise and row-wise layers (ReLU, LeakyReLU, Gelu, BatchNorm1d,
///   LayerNorm) accept y == x in forward and dx == dy in backward; every other layer needs
///   distinct tensors.
///
/// Forward is const except where it updates state by definition (BatchNorm1d's running
/// statistics in training mode; a Chain holding one, chain.hpp). Recurrent layers (LSTM) step
/// instead: see lstm.hpp.
template <class L>
concept Layer = Module<L> &&
    requires(L& layer, const Tensor<typename L::Scalar>& x, Tensor<typename L::Scalar>& y,
             typename L::Cache& cache, const typename L::Cache& kept,
             Tensor<typename L::Scalar>* dx) {
  typename L::Cache;
  requires std::default_initializable<typename L::Cache>;
  layer.forward(x, y);
  layer.forward(x, y, cache);
  layer.backward(x, dx, kept);
};

/// A layer whose forward leaves the layer unchanged (callable on a const layer), so that
/// threads may share it for inference.
template <class L>
concept ConstForwardLayer = Layer<L> &&
    requires(const L& layer, const Tensor<typename L::Scalar>& x, Tensor<typename L::Scalar>& y,
             typename L::Cache& cache) {
  layer.forward(x, y);
  layer.forward(x, y, cache);
};

}  // namespace lookaround::nn
