// ViewgridDecoder: DECODE. BatchNorm1d(256) -> Linear(256 -> 1024) -> LeakyReLU(0.2) -> 64x4x4 ->
// one stride-2 ConvTranspose(5) per scale step (4 -> 8 -> ... -> H), LeakyReLU(0.2) between and
// LeakyReLU(0.8) after the last, which emits N*M*C maps: the whole viewgrid (N, M, C, H, W).
#pragma once

#include <array>
#include <string>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/conv_transpose2d.hpp"
#include "lookaround/nn/leaky_relu.hpp"
#include "lookaround/nn/linear.hpp"

namespace lookaround::model {

template <ViewgridGeometry G, class S>
class ViewgridDecoder {
 public:
  static constexpr int in_features = 256;
  static constexpr int ups = G::scale_steps;
  static constexpr int out_maps = G::views * G::channels;

  /// Input channels of up-convolution k: 64, 256, 128, 128, ...; the last emits N*M*C maps.
  static constexpr int up_in(int k) { return k == 0 ? 64 : (k == 1 ? 256 : 128); }
  static constexpr int up_out(int k) { return k == ups - 1 ? out_maps : up_in(k + 1); }

  struct UpCache {
    typename nn::ConvTranspose2d<S>::Cache conv;
    typename nn::LeakyReLU<S>::Cache act;
    nn::Tensor<S> conv_out, act_out;
  };
  struct Cache {
    typename nn::BatchNorm1d<S>::Cache bn;
    typename nn::Linear<S>::Cache fc;
    typename nn::LeakyReLU<S>::Cache fc_act;
    nn::Tensor<S> bn_out, fc_out, fc_act_out;
    std::array<UpCache, ups> up;
  };

  /// Names follow the published Sequential: "<prefix>.0" BatchNorm, ".1" Linear, ".4" ... up-convs.
  explicit ViewgridDecoder(const std::string& prefix = "decode")
      : bn_(in_features, prefix + ".0"),
        fc_(in_features, 64 * 4 * 4, prefix + ".1"),
        fc_act_(S(0.2)),
        up_(make_ups(prefix, std::make_integer_sequence<int, ups>{})) {}

  void reset_parameters(nn::Init init, Rng& rng) {
    fc_.reset_parameters(init, rng);
    for (auto& u : up_) u.conv.reset_parameters(init, rng);
  }
  void set_training(bool on) { bn_.set_training(on); }

  /// h: (batch, 256); y: (batch, N*M*C*H*W), the viewgrid in (N, M, C, H, W) order.
  void forward(const nn::Tensor<S>& h, nn::Tensor<S>& y, Cache& c) {
    bn_.forward(h, c.bn_out, c.bn);
    fc_.forward(c.bn_out, c.fc_out, c.fc);
    fc_act_.forward(c.fc_out, c.fc_act_out, c.fc_act);
    const nn::Tensor<S>* in = &c.fc_act_out;
    for (int k = 0; k < ups; ++k) {
      auto& uc = c.up[static_cast<std::size_t>(k)];
      const auto& u = up_[static_cast<std::size_t>(k)];
      u.conv.forward(*in, uc.conv_out, uc.conv);
      if (k == ups - 1) {
        u.act.forward(uc.conv_out, y, uc.act);
      } else {
        u.act.forward(uc.conv_out, uc.act_out, uc.act);
        in = &uc.act_out;
      }
    }
  }

  /// Accumulates parameter gradients and writes dL/dh.
  void backward(const nn::Tensor<S>& dy, nn::Tensor<S>& dh, const Cache& c) {
    const nn::Tensor<S>* g = &dy;
    for (int k = ups - 1; k >= 0; --k) {
      auto& u = up_[static_cast<std::size_t>(k)];
      const auto& uc = c.up[static_cast<std::size_t>(k)];
      u.act.backward(*g, &scratch_a_, uc.act);
      u.conv.backward(scratch_a_, &scratch_b_, uc.conv);
      g = &scratch_b_;
    }
    fc_act_.backward(scratch_b_, &scratch_a_, c.fc_act);
    fc_.backward(scratch_a_, &scratch_b_, c.fc);
    bn_.backward(scratch_b_, &dh, c.bn);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = bn_.parameters();
    nn::append_parameters(p, fc_.parameters());
    for (auto& u : up_) nn::append_parameters(p, u.conv.parameters());
    return p;
  }
  nn::ParameterList<S> buffers() { return bn_.buffers(); }

 private:
  struct Up {
    nn::ConvTranspose2d<S> conv;
    nn::LeakyReLU<S> act;
  };
  template <int... k>
  static std::array<Up, ups> make_ups(const std::string& prefix, std::integer_sequence<int, k...>) {
    return {Up{nn::ConvTranspose2d<S>(up_in(k), up_out(k), 5, 2, 2, 1, 4 << k, 4 << k,
                                      prefix + "." + std::to_string(4 + 2 * k)),
               nn::LeakyReLU<S>(k == ups - 1 ? S(0.8) : S(0.2))}...};
  }

  nn::BatchNorm1d<S> bn_;
  nn::Linear<S> fc_;
  nn::LeakyReLU<S> fc_act_;
  std::array<Up, ups> up_;
  nn::Tensor<S> scratch_a_, scratch_b_;  // backward's intermediate gradients, reused
};

}  // namespace lookaround::model
