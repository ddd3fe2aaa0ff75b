// ImageEncoder: SENSE for images. Conv(C->32, 5) -> MaxPool(3, 2) -> ReLU, then per further
// scale step Conv(5) -> ReLU -> AvgPool(3, 2), then Linear(64*3*3 -> 256) -> ReLU. The number of
// poolings follows from the view size (32 -> 15 -> 7 -> 3 for the published 32x32 views).
#pragma once

#include <array>
#include <string>
#include <utility>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/avg_pool2d.hpp"
#include "lookaround/nn/chain.hpp"
#include "lookaround/nn/conv2d.hpp"
#include "lookaround/nn/linear.hpp"
#include "lookaround/nn/max_pool2d.hpp"
#include "lookaround/nn/relu.hpp"

namespace lookaround::model {

namespace detail {
constexpr int pooled(int n) {
  return (n - 3) / 2 + 1;
}
constexpr int pooled_times(int n, int k) {
  return k == 0 ? n : pooled_times(pooled(n), k - 1);
}
}  // namespace detail

/// SENSE for images: convolutions and pooling down to 256 features.
template <ViewgridGeometry G, class S>
class ImageEncoder {
 public:
  static constexpr int pools = G::scale_steps;
  static constexpr int extra_stages = pools - 1;
  static constexpr int final_size = detail::pooled_times(G::height, pools);
  static_assert(final_size == 3, "ImageEncoder: the view size must pool down to 3x3");
  static constexpr int final_channels = 64;
  static constexpr int flat_features = final_channels * final_size * final_size;
  static constexpr int out_features = 256;

  /// Output channels of stage s (0 = the first convolution): 32, except 64 for the last.
  static constexpr int stage_channels(int s) { return s == pools - 1 ? final_channels : 32; }

  /// The first scale step pools before its ReLU (as published; max pooling commutes with it),
  /// each further one after.
  using FirstStage = nn::Chain<nn::Conv2d<S>, nn::MaxPool2d<S>, nn::ReLU<S>>;
  using Stage = nn::Chain<nn::Conv2d<S>, nn::ReLU<S>, nn::AvgPool2d<S>>;

  /// What backward needs from forward.
  struct Cache {
    typename FirstStage::Cache first;
    nn::Tensor<S> first_out;
    std::array<typename Stage::Cache, extra_stages> stages;
    std::array<nn::Tensor<S>, extra_stages> stage_out;
    typename nn::Linear<S>::Cache fc;
    typename nn::ReLU<S>::Cache fc_relu;
    nn::Tensor<S> fc_out;
  };

  /// Parameter names follow the published nn.Sequential: "<prefix>.0" conv, "<prefix>.3", ...
  explicit ImageEncoder(const std::string& prefix = "sense_im")
      : first_(nn::Conv2d<S>(G::channels, stage_channels(0), 5, 1, 2, G::height, G::width,
                             prefix + ".0"),
               nn::MaxPool2d<S>(stage_channels(0), 3, 2, G::height, G::width), nn::ReLU<S>()),
        stages_(make_stages(prefix)),
        fc_(flat_features, out_features, prefix + "." + std::to_string(3 * pools + 1)) {}

  void reset_parameters(nn::Init init, Rng& rng) {
    first_.template layer<0>().reset_parameters(init, rng);
    for (auto& s : stages_) s.template layer<0>().reset_parameters(init, rng);
    fc_.reset_parameters(init, rng);
  }

  /// x: (batch, C*H*W) views; y: (batch, 256) features.
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y, Cache& c) const {
    first_.forward(x, c.first_out, c.first);
    const nn::Tensor<S>* in = &c.first_out;
    for (std::size_t s = 0; s < stages_.size(); ++s) {
      stages_[s].forward(*in, c.stage_out[s], c.stages[s]);
      in = &c.stage_out[s];
    }
    fc_.forward(*in, c.fc_out, c.fc);
    fc_relu_.forward(c.fc_out, y, c.fc_relu);
  }

  /// The same without caches: inference, or a frozen SENSE in training (its backward never
  /// runs), whose caches would be most of a glimpse's memory below DECODE. Same values at
  /// fp32; `conv_precision` bf16 runs the convolutions after the first in bf16 (Conv2d).
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y,
               nn::Precision conv_precision = nn::Precision::fp32) const {
    thread_local std::array<nn::Tensor<S>, 2> buffers;  // one pass ends before the next starts
    first_.forward(x, buffers[0], conv_precision);
    std::size_t at = 0;
    for (const auto& stage : stages_) {
      stage.forward(buffers[at], buffers[1 - at], conv_precision);
      at = 1 - at;
    }
    fc_.forward(buffers[at], buffers[1 - at]);
    fc_relu_.forward(buffers[1 - at], y);
  }

  /// Accumulates parameter gradients; writes dx when not null (it never is needed for images).
  void backward(const nn::Tensor<S>& dy, const Cache& c, nn::Tensor<S>& scratch_a,
                nn::Tensor<S>& scratch_b) {
    fc_relu_.backward(dy, &scratch_a, c.fc_relu);
    fc_.backward(scratch_a, &scratch_b, c.fc);
    for (std::size_t s = stages_.size(); s-- > 0;) {
      stages_[s].backward(scratch_b, &scratch_a, c.stages[s]);
      std::swap(scratch_a, scratch_b);
    }
    first_.backward(scratch_b, nullptr, c.first);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = first_.parameters();
    for (auto& s : stages_) nn::append_parameters(p, s.parameters());
    nn::append_parameters(p, fc_.parameters());
    return p;
  }

 private:
  static std::array<Stage, extra_stages> make_stages(const std::string& prefix) {
    return make_stages_impl(prefix, std::make_integer_sequence<int, extra_stages>{});
  }
  template <int... s>
  static std::array<Stage, extra_stages> make_stages_impl(const std::string& prefix,
                                                          std::integer_sequence<int, s...>) {
    return {make_stage(prefix, s + 1)...};
  }
  // Stage k >= 1 works on the size after k poolings; its conv is layer 3k of the Sequential.
  static Stage make_stage(const std::string& prefix, int k) {
    const int size = detail::pooled_times(G::height, k);
    return Stage(nn::Conv2d<S>(stage_channels(k - 1), stage_channels(k), 5, 1, 2, size, size,
                               prefix + "." + std::to_string(3 * k)),
                 nn::ReLU<S>(), nn::AvgPool2d<S>(stage_channels(k), 3, 2, size, size));
  }

  FirstStage first_;
  std::array<Stage, extra_stages> stages_;
  nn::Linear<S> fc_;
  nn::ReLU<S> fc_relu_;
};

}  // namespace lookaround::model
