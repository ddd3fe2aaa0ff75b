// PolicyHead: the ACT and critic stacks. Linear(in -> 128) -> ReLU -> Linear(128 -> 128) -> ReLU
// -> BatchNorm1d(128) -> Linear(128 -> out): action logits (out = A) or a value (out = 1).
#pragma once

#include <string>

#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

template <class S>
using PolicyStack = nn::Chain<nn::Linear<S>, nn::ReLU<S>, nn::Linear<S>, nn::ReLU<S>,
                              nn::BatchNorm1d<S>, nn::Linear<S>>;

/// The ACT and critic stacks: action logits or a value. A Chain (nn/chain.hpp), so forward,
/// backward (which writes dL/dx), parameters, buffers and set_training are the chain's.
template <class S>
class PolicyHead : public PolicyStack<S> {
 public:
  PolicyHead() = default;
  /// Names follow the published Sequential: "<prefix>.0", ".2", ".4" (BatchNorm), ".5".
  PolicyHead(int in_features, int out_features, const std::string& prefix)
      : PolicyStack<S>(nn::Linear<S>(in_features, 128, prefix + ".0"), nn::ReLU<S>(),
                       nn::Linear<S>(128, 128, prefix + ".2"), nn::ReLU<S>(),
                       nn::BatchNorm1d<S>(128, prefix + ".4"),
                       nn::Linear<S>(128, out_features, prefix + ".5")) {}

  /// Only the Linear layers draw, in order; the BatchNorm keeps its values.
  void reset_parameters(nn::Init init, Rng& rng) {
    this->template layer<0>().reset_parameters(init, rng);
    this->template layer<2>().reset_parameters(init, rng);
    this->template layer<5>().reset_parameters(init, rng);
  }
};

}  // namespace lookaround::model
