// CriticFuse: the asymmetric critic's view of the whole viewgrid (the published critic_fuse of
// --critic_full_obs): SENSE features of every view -> Linear(256 -> 128) -> BatchNorm1d -> ReLU
// -> the N*M views side by side -> Linear(N*M*128 -> 256) -> BatchNorm1d(256).
#pragma once

#include <string>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

/// The asymmetric critic's view of the whole viewgrid (published critic_fuse): two Chains, per
/// view and per item, with the reshape between them (rows of views become one row per item).
template <ViewgridGeometry G, class S>
class CriticFuse {
 public:
  using Tensor = nn::Tensor<S>;
  static constexpr int view_features = 256;  ///< SENSE's output per view
  static constexpr int out_features = 256;
  using PerView = nn::Chain<nn::Linear<S>, nn::BatchNorm1d<S>, nn::ReLU<S>>;
  using PerItem = nn::Chain<nn::Linear<S>, nn::BatchNorm1d<S>>;
  /// What backward needs from forward.
  struct Cache {
    typename PerView::Cache views;
    typename PerItem::Cache items;
    Tensor view_out, flat;
  };

  CriticFuse() = default;
  /// Names follow the published Sequential: "<prefix>.0", ".1" (BatchNorm), ".4", ".5".
  explicit CriticFuse(const std::string& prefix)
      : views_(nn::Linear<S>(view_features, 128, prefix + ".0"),
               nn::BatchNorm1d<S>(128, prefix + ".1"), nn::ReLU<S>()),
        items_(nn::Linear<S>(G::views * 128, out_features, prefix + ".4"),
               nn::BatchNorm1d<S>(out_features, prefix + ".5")) {}

  void reset_parameters(nn::Init init, Rng& rng) {
    views_.template layer<0>().reset_parameters(init, rng);
    items_.template layer<0>().reset_parameters(init, rng);
  }
  void set_training(bool on) {
    views_.set_training(on);
    items_.set_training(on);
  }

  /// x: (batch * N*M, 256), the views of item 0, then of item 1, ...; y: (batch, 256).
  void forward(const Tensor& x, Tensor& y, Cache& c) {
    const Eigen::Index batch = x.rows() / G::views;
    views_.forward(x, c.view_out, c.views);
    // Row-major: an item's N*M rows of 128 are one row of N*M*128 (the published View).
    c.flat = Eigen::Map<const Tensor>(c.view_out.data(), batch, G::views * 128);
    items_.forward(c.flat, y, c.items);
  }
  /// Accumulates the parameter gradients of dy (batch, 256); no gradient goes on to SENSE.
  void backward(const Tensor& dy, const Cache& c) {
    items_.backward(dy, &g_items_, c.items);
    g_views_ = Eigen::Map<const Tensor>(g_items_.data(), g_items_.rows() * G::views, 128);
    views_.backward(g_views_, nullptr, c.views);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = views_.parameters();
    nn::append_parameters(p, items_.parameters());
    return p;
  }
  nn::ParameterList<S> buffers() {
    nn::ParameterList<S> b = views_.buffers();
    nn::append_parameters(b, items_.buffers());
    return b;
  }

 private:
  PerView views_;
  PerItem items_;
  Tensor g_items_, g_views_;
};

}  // namespace lookaround::model
