// CriticFuse: the asymmetric critic's view of the whole viewgrid (the published critic_fuse of
// --critic_full_obs): SENSE features of every view -> Linear(256 -> 128) -> BatchNorm1d -> ReLU
// -> the N*M views side by side -> Linear(N*M*128 -> 256) -> BatchNorm1d(256).
#pragma once

#include <string>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

/// The asymmetric critic's view of the whole viewgrid (published critic_fuse).
template <ViewgridGeometry G, class S>
class CriticFuse {
 public:
  using Tensor = nn::Tensor<S>;
  static constexpr int view_features = 256;  ///< SENSE's output per view
  static constexpr int out_features = 256;
  /// What backward needs from forward.
  struct Cache {
    typename nn::Linear<S>::Cache fc0, fc4;
    typename nn::BatchNorm1d<S>::Cache bn1, bn5;
    typename nn::ReLU<S>::Cache relu2;
    Tensor a0, a1, a2, flat, a4;
  };

  CriticFuse() = default;
  /// Names follow the published Sequential: "<prefix>.0", ".1" (BatchNorm), ".4", ".5".
  explicit CriticFuse(const std::string& prefix)
      : fc0_(view_features, 128, prefix + ".0"),
        bn1_(128, prefix + ".1"),
        fc4_(G::views * 128, out_features, prefix + ".4"),
        bn5_(out_features, prefix + ".5") {}

  void reset_parameters(nn::Init init, Rng& rng) {
    fc0_.reset_parameters(init, rng);
    fc4_.reset_parameters(init, rng);
  }
  void set_training(bool on) {
    bn1_.set_training(on);
    bn5_.set_training(on);
  }

  /// x: (batch * N*M, 256), the views of item 0, then of item 1, ...; y: (batch, 256).
  void forward(const Tensor& x, Tensor& y, Cache& c) {
    const Eigen::Index batch = x.rows() / G::views;
    fc0_.forward(x, c.a0, c.fc0);
    bn1_.forward(c.a0, c.a1, c.bn1);
    relu2_.forward(c.a1, c.a2, c.relu2);
    // Row-major: an item's N*M rows of 128 are one row of N*M*128 (the published View).
    c.flat = Eigen::Map<const Tensor>(c.a2.data(), batch, G::views * 128);
    fc4_.forward(c.flat, c.a4, c.fc4);
    bn5_.forward(c.a4, y, c.bn5);
  }
  /// Accumulates the parameter gradients of dy (batch, 256); no gradient goes on to SENSE.
  void backward(const Tensor& dy, const Cache& c) {
    bn5_.backward(dy, &g_a_, c.bn5);
    fc4_.backward(g_a_, &g_b_, c.fc4);
    g_a_ = Eigen::Map<const Tensor>(g_b_.data(), g_b_.rows() * G::views, 128);
    relu2_.backward(g_a_, &g_b_, c.relu2);
    bn1_.backward(g_b_, &g_a_, c.bn1);
    fc0_.backward(g_a_, nullptr, c.fc0);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = fc0_.parameters();
    nn::append_parameters(p, bn1_.parameters());
    nn::append_parameters(p, fc4_.parameters());
    nn::append_parameters(p, bn5_.parameters());
    return p;
  }
  nn::ParameterList<S> buffers() {
    nn::ParameterList<S> b = bn1_.buffers();
    nn::append_parameters(b, bn5_.buffers());
    return b;
  }

 private:
  nn::Linear<S> fc0_;
  nn::BatchNorm1d<S> bn1_;
  nn::ReLU<S> relu2_;
  nn::Linear<S> fc4_;
  nn::BatchNorm1d<S> bn5_;
  Tensor g_a_, g_b_;
};

}  // namespace lookaround::model
