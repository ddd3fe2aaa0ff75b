// One training pass of a weight-and-bias layer on a given number of worker threads, for the
// tests that check a kernel gives the same bits whatever the thread count.
#pragma once

#include <lookaround/core/parallel.hpp>
#include <lookaround/nn/tensor.hpp>

namespace lookaround::testing {

/// What one forward + backward wrote (y, dx) and accumulated from zero (dW, db).
template <class S>
struct LayerPass {
  nn::Tensor<S> y, dx, dw, db;
};

/// forward(x) then backward(r) into `cache` on `threads` worker threads, from zeroed parameter
/// gradients (the layer keeps this pass's gradients and cache); the thread count is restored.
template <class Layer, class S>
LayerPass<S> pass_on_threads(Layer& layer, const nn::Tensor<S>& x, const nn::Tensor<S>& r,
                             int threads, typename Layer::Cache& cache) {
  const int saved = thread_count();
  set_thread_count(threads);
  layer.weight().zero_grad();
  layer.bias().zero_grad();
  LayerPass<S> p;
  layer.forward(x, p.y, cache);
  layer.backward(r, &p.dx, cache);
  set_thread_count(saved);
  p.dw = layer.weight().grad;
  p.db = layer.bias().grad;
  return p;
}

}  // namespace lookaround::testing
