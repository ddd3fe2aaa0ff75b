// PolicyHead: the ACT and critic stacks. Linear(in -> 128) -> ReLU -> Linear(128 -> 128) -> ReLU
// -> BatchNorm1d(128) -> Linear(128 -> out): action logits (out = A) or a value (out = 1).
#pragma once

#include <string>

#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

/// The ACT and critic stacks: action logits or a value.
template <class S>
class PolicyHead {
 public:
  using Scalar = S;
  /// What backward needs from forward.
  struct Cache {
    typename nn::Linear<S>::Cache fc0, fc2, fc5;
    typename nn::ReLU<S>::Cache relu1, relu3;
    typename nn::BatchNorm1d<S>::Cache bn4;
    nn::Tensor<S> a0, a1, a2, a3, a4;
  };

  PolicyHead() = default;
  /// Names follow the published Sequential: "<prefix>.0", ".2", ".4" (BatchNorm), ".5".
  PolicyHead(int in_features, int out_features, const std::string& prefix)
      : fc0_(in_features, 128, prefix + ".0"),
        fc2_(128, 128, prefix + ".2"),
        bn4_(128, prefix + ".4"),
        fc5_(128, out_features, prefix + ".5") {}

  void reset_parameters(nn::Init init, Rng& rng) {
    fc0_.reset_parameters(init, rng);
    fc2_.reset_parameters(init, rng);
    fc5_.reset_parameters(init, rng);
  }
  void set_training(bool on) { bn4_.set_training(on); }

  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y, Cache& c) {
    fc0_.forward(x, c.a0, c.fc0);
    relu1_.forward(c.a0, c.a1, c.relu1);
    fc2_.forward(c.a1, c.a2, c.fc2);
    relu3_.forward(c.a2, c.a3, c.relu3);
    bn4_.forward(c.a3, c.a4, c.bn4);
    fc5_.forward(c.a4, y, c.fc5);
  }
  /// Accumulates parameter gradients; adds dL/dx into dx (which must be sized) when not null.
  void backward(const nn::Tensor<S>& dy, nn::Tensor<S>* dx, const Cache& c) {
    fc5_.backward(dy, &g_a_, c.fc5);
    bn4_.backward(g_a_, &g_b_, c.bn4);
    relu3_.backward(g_b_, &g_a_, c.relu3);
    fc2_.backward(g_a_, &g_b_, c.fc2);
    relu1_.backward(g_b_, &g_a_, c.relu1);
    if (dx) {
      fc0_.backward(g_a_, &g_b_, c.fc0);
      *dx += g_b_;
    } else {
      fc0_.backward(g_a_, nullptr, c.fc0);
    }
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = fc0_.parameters();
    nn::append_parameters(p, fc2_.parameters());
    nn::append_parameters(p, bn4_.parameters());
    nn::append_parameters(p, fc5_.parameters());
    return p;
  }
  nn::ParameterList<S> buffers() { return bn4_.buffers(); }

 private:
  nn::Linear<S> fc0_, fc2_;
  nn::ReLU<S> relu1_, relu3_;
  nn::BatchNorm1d<S> bn4_;
  nn::Linear<S> fc5_;
  nn::Tensor<S> g_a_, g_b_;
};

}  // namespace lookaround::model
