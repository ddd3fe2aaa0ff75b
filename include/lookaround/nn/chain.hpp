// Chain: feed-forward layers applied in order, itself a Layer (layer.hpp), so that a model's
// repeated stages (Conv -> ReLU -> Pool, ConvTranspose -> LeakyReLU) are written once.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

#include "lookaround/nn/layer.hpp"
#include "lookaround/nn/precision.hpp"

namespace lookaround::nn {

/// Feed-forward layers applied in order, itself a layer.
template <ConstForwardLayer First, ConstForwardLayer... Rest>
requires(std::same_as<typename First::Scalar, typename Rest::Scalar>&&...) class Chain {
 public:
  using Scalar = typename First::Scalar;
  static constexpr std::size_t size = 1 + sizeof...(Rest);

  /// Every layer's cache, and the output of every layer but the last (the caller's y).
  struct Cache {
    std::tuple<typename First::Cache, typename Rest::Cache...> layers;
    std::array<Tensor<Scalar>, size - 1> outputs;
  };

  explicit Chain(First first, Rest... rest) : layers_(std::move(first), std::move(rest)...) {}

  template <std::size_t i>
  auto& layer() {
    return std::get<i>(layers_);
  }
  template <std::size_t i>
  const auto& layer() const {
    return std::get<i>(layers_);
  }

  /// Inference: the intermediate outputs go to per-thread buffers. `precision` reaches the
  /// layers whose inference forward takes one (Conv2d); the others compute as they do.
  void forward(const Tensor<Scalar>& x, Tensor<Scalar>& y,
               Precision precision = Precision::fp32) const {
    infer<0>(x, y, precision);
  }

  void forward(const Tensor<Scalar>& x, Tensor<Scalar>& y, Cache& c) const { train<0>(x, y, c); }

  /// The intermediate gradients go to two per-thread buffers, used in turn.
  void backward(const Tensor<Scalar>& dy, Tensor<Scalar>* dx, const Cache& c) {
    back<size - 1>(dy, dx, c);
  }

  ParameterList<Scalar> parameters() {
    ParameterList<Scalar> p;
    std::apply([&p](auto&... l) { (append_parameters(p, l.parameters()), ...); }, layers_);
    return p;
  }

 private:
  // Per thread and per Chain type; one chain's pass ends before the next one's starts.
  static Tensor<Scalar>& buffer(std::size_t k) {
    thread_local std::array<Tensor<Scalar>, 2> buffers;
    return buffers[k % 2];
  }

  template <class L>
  static void infer_layer(const L& l, const Tensor<Scalar>& x, Tensor<Scalar>& y, Precision p) {
    if constexpr (requires { l.forward(x, y, p); })
      l.forward(x, y, p);
    else
      l.forward(x, y);
  }
  template <std::size_t i>
  void infer(const Tensor<Scalar>& x, Tensor<Scalar>& y, Precision p) const {
    if constexpr (i + 1 == size) {
      infer_layer(std::get<i>(layers_), x, y, p);
    } else {
      Tensor<Scalar>& out = buffer(i);
      infer_layer(std::get<i>(layers_), x, out, p);
      infer<i + 1>(out, y, p);
    }
  }

  template <std::size_t i>
  void train(const Tensor<Scalar>& x, Tensor<Scalar>& y, Cache& c) const {
    if constexpr (i + 1 == size) {
      std::get<i>(layers_).forward(x, y, std::get<i>(c.layers));
    } else {
      std::get<i>(layers_).forward(x, c.outputs[i], std::get<i>(c.layers));
      train<i + 1>(c.outputs[i], y, c);
    }
  }

  template <std::size_t i>
  void back(const Tensor<Scalar>& dy, Tensor<Scalar>* dx, const Cache& c) {
    if constexpr (i == 0) {
      std::get<0>(layers_).backward(dy, dx, std::get<0>(c.layers));
    } else {
      Tensor<Scalar>& g = buffer(i);
      std::get<i>(layers_).backward(dy, &g, std::get<i>(c.layers));
      back<i - 1>(g, dx, c);
    }
  }

  std::tuple<First, Rest...> layers_;
};

}  // namespace lookaround::nn
