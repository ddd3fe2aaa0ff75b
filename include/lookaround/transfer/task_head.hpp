// TaskHead: a small task network on the aggregated state h after the last glimpse,
// Linear(in -> hidden) -> ReLU -> Linear(hidden -> out): class logits or a regressed value.
#pragma once

#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::transfer {

template <class S>
using TaskStack = nn::Chain<nn::Linear<S>, nn::ReLU<S>, nn::Linear<S>>;

/// A small task network on the aggregated state: class logits or a value. A Chain
/// (nn/chain.hpp), so forward, backward and parameters are the chain's.
template <class S>
class TaskHead : public TaskStack<S> {
 public:
  using Tensor = nn::Tensor<S>;

  TaskHead() = default;
  /// Names follow a PyTorch Sequential: "<name>.0" and "<name>.2".
  TaskHead(int in_features, int hidden, int out_features, const std::string& name = "head")
      : TaskStack<S>(nn::Linear<S>(in_features, hidden, name + ".0"), nn::ReLU<S>(name + ".1"),
                     nn::Linear<S>(hidden, out_features, name + ".2")) {}

  int in_features() const { return this->template layer<0>().in_features(); }
  int out_features() const { return this->template layer<2>().out_features(); }

  void reset_parameters(nn::Init init, Rng& rng) {
    this->template layer<0>().reset_parameters(init, rng);
    this->template layer<2>().reset_parameters(init, rng);
  }
};

}  // namespace lookaround::transfer
