// TaskHead: a small task network on the aggregated state h after the last glimpse,
// Linear(in -> hidden) -> ReLU -> Linear(hidden -> out): class logits or a regressed value.
#pragma once

#include <string>

#include "lookaround/core/random.hpp"
#include "lookaround/nn/init.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::transfer {

/// A small task network on the aggregated state: class logits or a value.
template <class S>
class TaskHead {
 public:
  using Scalar = S;
  using Tensor = nn::Tensor<S>;
  /// What backward needs from forward.
  struct Cache {
    typename nn::Linear<S>::Cache fc0, fc2;
    typename nn::ReLU<S>::Cache relu1;
    Tensor a0, a1, g;
  };

  TaskHead() = default;
  /// Names follow a PyTorch Sequential: "<name>.0" and "<name>.2".
  TaskHead(int in_features, int hidden, int out_features, const std::string& name = "head")
      : fc0_(in_features, hidden, name + ".0"),
        relu1_(name + ".1"),
        fc2_(hidden, out_features, name + ".2") {}

  int in_features() const { return fc0_.in_features(); }
  int out_features() const { return fc2_.out_features(); }

  void reset_parameters(nn::Init init, Rng& rng) {
    fc0_.reset_parameters(init, rng);
    fc2_.reset_parameters(init, rng);
  }

  /// Inference.
  void forward(const Tensor& x, Tensor& y) const {
    Tensor a;
    fc0_.forward(x, a);
    relu1_.forward(a, a);
    fc2_.forward(a, y);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const Tensor& x, Tensor& y, Cache& c) const {
    fc0_.forward(x, c.a0, c.fc0);
    relu1_.forward(c.a0, c.a1, c.relu1);
    fc2_.forward(c.a1, y, c.fc2);
  }
  /// Accumulates parameter gradients; writes dL/dx when dx is not null.
  void backward(const Tensor& dy, Tensor* dx, Cache& c) {
    fc2_.backward(dy, &c.g, c.fc2);
    relu1_.backward(c.g, &c.g, c.relu1);
    fc0_.backward(c.g, dx, c.fc0);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = fc0_.parameters();
    nn::append_parameters(p, fc2_.parameters());
    return p;
  }

 private:
  nn::Linear<S> fc0_;
  nn::ReLU<S> relu1_;
  nn::Linear<S> fc2_;
};

}  // namespace lookaround::transfer
