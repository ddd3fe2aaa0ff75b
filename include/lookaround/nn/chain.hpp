// Chain: feed-forward layers applied in order, itself a Layer (layer.hpp), so that a model's
// repeated stages (Conv -> ReLU -> Pool, Linear -> ReLU -> BatchNorm1d) are written once.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

#include "lookaround/nn/layer.hpp"
#include "lookaround/nn/precision.hpp"

namespace lookaround::nn {

/// Feed-forward layers applied in order, itself a layer. Its forward is const exactly when every
/// layer's is: BatchNorm1d's training forward updates its running statistics, which are the
/// layer's state (its state_dict), not a pass's, so a chain holding one has non-const forwards
/// and is then a Layer but not a ConstForwardLayer.
template <Layer First, Layer... Rest>
requires(std::same_as<typename First::Scalar, typename Rest::Scalar>&&...) class Chain {
 public:
  using Scalar = typename First::Scalar;
  static constexpr std::size_t size = 1 + sizeof...(Rest);
  static constexpr bool const_forward =
      ConstForwardLayer<First> && (ConstForwardLayer<Rest> && ...);

  /// Every layer's cache, and the output of every layer but the last (the caller's y).
  struct Cache {
    std::tuple<typename First::Cache, typename Rest::Cache...> layers;
    std::array<Tensor<Scalar>, size - 1> outputs;
  };

  Chain() = default;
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
               Precision precision = Precision::fp32) const requires const_forward {
    infer<0>(*this, x, y, precision);
  }
  void forward(const Tensor<Scalar>& x, Tensor<Scalar>& y,
               Precision precision = Precision::fp32) requires(!const_forward) {
    infer<0>(*this, x, y, precision);
  }

  void forward(const Tensor<Scalar>& x, Tensor<Scalar>& y, Cache& c) const requires const_forward {
    train<0>(*this, x, y, c);
  }
  void forward(const Tensor<Scalar>& x, Tensor<Scalar>& y, Cache& c) requires(!const_forward) {
    train<0>(*this, x, y, c);
  }

  /// The intermediate gradients go to two per-thread buffers, used in turn.
  void backward(const Tensor<Scalar>& dy, Tensor<Scalar>* dx, const Cache& c) {
    back<size - 1>(dy, dx, c);
  }

  /// The layers' lists one after another, in layer order (buffers: of the layers with some).
  ParameterList<Scalar> parameters() {
    ParameterList<Scalar> p;
    std::apply([&p](auto&... l) { (append_parameters(p, l.parameters()), ...); }, layers_);
    return p;
  }
  ParameterList<Scalar> buffers() {
    ParameterList<Scalar> b;
    std::apply([&b](auto&... l) { (append_buffers(b, l), ...); }, layers_);
    return b;
  }
  /// Training or evaluation mode, for the layers that have one (BatchNorm1d).
  void set_training(bool on) {
    std::apply([on](auto&... l) { (set_layer_training(l, on), ...); }, layers_);
  }

 private:
  // Per thread and per Chain type; one chain's pass ends before the next one's starts.
  static Tensor<Scalar>& buffer(std::size_t k) {
    thread_local std::array<Tensor<Scalar>, 2> buffers;
    return buffers[k % 2];
  }

  template <class L>
  static void append_buffers(ParameterList<Scalar>& b, L& l) {
    if constexpr (requires { l.buffers(); }) append_parameters(b, l.buffers());
  }
  template <class L>
  static void set_layer_training(L& l, bool on) {
    if constexpr (requires { l.set_training(on); }) l.set_training(on);
  }

  template <class L>
  static void infer_layer(L& l, const Tensor<Scalar>& x, Tensor<Scalar>& y, Precision p) {
    if constexpr (requires { l.forward(x, y, p); })
      l.forward(x, y, p);
    else
      l.forward(x, y);
  }
  // Self is Chain or const Chain: the layers are reached with the chain's constness.
  template <std::size_t i, class Self>
  static void infer(Self& self, const Tensor<Scalar>& x, Tensor<Scalar>& y, Precision p) {
    if constexpr (i + 1 == size) {
      infer_layer(std::get<i>(self.layers_), x, y, p);
    } else {
      Tensor<Scalar>& out = buffer(i);
      infer_layer(std::get<i>(self.layers_), x, out, p);
      infer<i + 1>(self, out, y, p);
    }
  }

  template <std::size_t i, class Self>
  static void train(Self& self, const Tensor<Scalar>& x, Tensor<Scalar>& y, Cache& c) {
    if constexpr (i + 1 == size) {
      std::get<i>(self.layers_).forward(x, y, std::get<i>(c.layers));
    } else {
      std::get<i>(self.layers_).forward(x, c.outputs[i], std::get<i>(c.layers));
      train<i + 1>(self, c.outputs[i], y, c);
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
