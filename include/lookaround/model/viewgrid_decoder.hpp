// ViewgridDecoder: DECODE. BatchNorm1d(256) -> Linear(256 -> 1024) -> LeakyReLU(0.2) -> 64x4x4 ->
// one stride-2 ConvTranspose(5) per scale step (4 -> 8 -> ... -> H), LeakyReLU(0.2) between and
// LeakyReLU(0.8) after the last, which emits N*M*C maps: the whole viewgrid (N, M, C, H, W).
#pragma once

#include <array>
#include <string>
#include <utility>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/batch_norm1d.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/conv_transpose2d_leaky_relu.hpp"
#include "lookaround/nn/leaky_relu.hpp"
#include "lookaround/nn/linear.hpp"

namespace lookaround::model {

/// DECODE: the aggregated state to the whole viewgrid. The dense front is a Chain; the up-steps
/// are not, since a chain's caches would keep every map (12.5 MB at the largest scale) twice more.
template <ViewgridGeometry G, class S>
class ViewgridDecoder {
 public:
  static constexpr int in_features = 256;
  static constexpr int ups = G::scale_steps;
  static constexpr int out_maps = G::views * G::channels;

  /// Input channels of up-convolution k: 64, 256, 128, 128, ...; the last emits N*M*C maps.
  static constexpr int up_in(int k) { return k == 0 ? 64 : (k == 1 ? 256 : 128); }
  static constexpr int up_out(int k) { return k == ups - 1 ? out_maps : up_in(k + 1); }

  /// BatchNorm1d -> Linear -> LeakyReLU(0.2), on (batch, 256).
  using Front = nn::Chain<nn::BatchNorm1d<S>, nn::Linear<S>, nn::LeakyReLU<S>>;
  /// One scale step: a stride-2 ConvTranspose(5), then LeakyReLU, fused in one pass.
  using Up = nn::ConvTranspose2dLeakyReLU<S>;

  /// Every map is kept once: an up-step's input is the previous step's output (the first's is
  /// fc_act_out) and the last step's output is the caller's y, which backward reads back.
  struct Cache {
    typename Front::Cache front;
    nn::Tensor<S> fc_act_out;
    std::array<nn::Tensor<S>, ups - 1> up_out;  ///< every up-step's output but the last (y)
  };

  /// Names follow the published Sequential: "<prefix>.0" BatchNorm, ".1" Linear, ".4" ... up-convs.
  explicit ViewgridDecoder(const std::string& prefix = "decode")
      : front_(nn::BatchNorm1d<S>(in_features, prefix + ".0"),
               nn::Linear<S>(in_features, 64 * 4 * 4, prefix + ".1"), nn::LeakyReLU<S>(S(0.2))),
        up_(make_ups(prefix, std::make_integer_sequence<int, ups>{})) {}

  void reset_parameters(nn::Init init, Rng& rng) {
    front_.template layer<1>().reset_parameters(init, rng);
    for (auto& u : up_) u.conv().reset_parameters(init, rng);
  }
  void set_training(bool on) { front_.set_training(on); }
  /// The up-convolutions' precision (nn/precision.hpp): ~95 % of DECODE's multiply-adds.
  void set_precision(nn::Precision p) {
    for (auto& u : up_) u.conv().set_precision(p);
  }

  /// h: (batch, 256); y: (batch, N*M*C*H*W), the viewgrid in (N, M, C, H, W) order.
  void forward(const nn::Tensor<S>& h, nn::Tensor<S>& y, Cache& c) {
    front_.forward(h, c.fc_act_out, c.front);
    for (std::size_t k = 0; k < up_.size(); ++k) up_[k].forward(up_input(c, k), up_output(c, y, k));
  }

  /// Accumulates parameter gradients and writes dL/dh. y is forward's output: the last
  /// LeakyReLU's derivative reads its sign. An entry of y changed since forward must have a zero
  /// gradient in dy (memorisation pastes the seen views over y; their loss gradient is 0).
  void backward(const nn::Tensor<S>& dy, const nn::Tensor<S>& y, nn::Tensor<S>& dh,
                const Cache& c) {
    const nn::Tensor<S>* g = &dy;
    for (std::size_t k = up_.size(); k-- > 0; g = &scratch_b_) {
      up_[k].backward(*g, &scratch_a_, up_input(c, k), up_output(c, y, k));
      std::swap(scratch_a_, scratch_b_);
    }
    front_.backward(scratch_b_, &dh, c.front);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = front_.parameters();
    for (auto& u : up_) nn::append_parameters(p, u.parameters());
    return p;
  }
  nn::ParameterList<S> buffers() { return front_.buffers(); }

 private:
  static const nn::Tensor<S>& up_input(const Cache& c, std::size_t k) {
    return k == 0 ? c.fc_act_out : c.up_out[k - 1];
  }
  template <class Y, class C>
  static Y& up_output(C& c, Y& y, std::size_t k) {
    return k + 1 == ups ? y : c.up_out[k];
  }

  template <int... k>
  static std::array<Up, ups> make_ups(const std::string& prefix, std::integer_sequence<int, k...>) {
    return {Up(nn::ConvTranspose2d<S>(up_in(k), up_out(k), 5, 2, 2, 1, 4 << k, 4 << k,
                                      prefix + "." + std::to_string(4 + 2 * k)),
               k == ups - 1 ? 0.8 : 0.2)...};
  }

  Front front_;
  std::array<Up, ups> up_;
  nn::Tensor<S> scratch_a_, scratch_b_;  // backward's intermediate gradients, reused
};

}  // namespace lookaround::model
