// ImageEncoder: SENSE for images. Conv(C->32, 5) -> MaxPool(3, 2) -> ReLU, then per further
// scale step Conv(5) -> ReLU -> AvgPool(3, 2), then Linear(64*3*3 -> 256) -> ReLU. The number of
// poolings follows from the view size (32 -> 15 -> 7 -> 3 for the published 32x32 views).
#pragma once

#include <array>
#include <string>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/avg_pool2d.hpp"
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

  struct Stage {
    nn::Conv2d<S> conv;
    nn::ReLU<S> relu;
    nn::AvgPool2d<S> pool;
  };
  struct StageCache {
    typename nn::Conv2d<S>::Cache conv;
    typename nn::ReLU<S>::Cache relu;
    typename nn::AvgPool2d<S>::Cache pool;
    nn::Tensor<S> conv_out, relu_out, pool_out;
  };
  struct Cache {
    typename nn::Conv2d<S>::Cache conv0;
    typename nn::MaxPool2d<S>::Cache pool0;
    typename nn::ReLU<S>::Cache relu0;
    nn::Tensor<S> conv0_out, pool0_out, relu0_out;
    std::array<StageCache, extra_stages> stages;
    typename nn::Linear<S>::Cache fc;
    typename nn::ReLU<S>::Cache fc_relu;
    nn::Tensor<S> fc_out;
  };

  /// Parameter names follow the published nn.Sequential: "<prefix>.0" conv, "<prefix>.3", ...
  explicit ImageEncoder(const std::string& prefix = "sense_im")
      : conv0_(G::channels, stage_channels(0), 5, 1, 2, G::height, G::width, prefix + ".0"),
        pool0_(stage_channels(0), 3, 2, G::height, G::width),
        stages_(make_stages(prefix)),
        fc_(flat_features, out_features, prefix + "." + std::to_string(3 * pools + 1)) {}

  void reset_parameters(nn::Init init, Rng& rng) {
    conv0_.reset_parameters(init, rng);
    for (auto& s : stages_) s.conv.reset_parameters(init, rng);
    fc_.reset_parameters(init, rng);
  }

  /// x: (batch, C*H*W) views; y: (batch, 256) features.
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y, Cache& c) const {
    conv0_.forward(x, c.conv0_out, c.conv0);
    pool0_.forward(c.conv0_out, c.pool0_out, c.pool0);
    relu0_.forward(c.pool0_out, c.relu0_out, c.relu0);
    const nn::Tensor<S>* in = &c.relu0_out;
    for (int s = 0; s < extra_stages; ++s) {
      auto& sc = c.stages[static_cast<std::size_t>(s)];
      const auto& st = stages_[static_cast<std::size_t>(s)];
      st.conv.forward(*in, sc.conv_out, sc.conv);
      st.relu.forward(sc.conv_out, sc.relu_out, sc.relu);
      st.pool.forward(sc.relu_out, sc.pool_out, sc.pool);
      in = &sc.pool_out;
    }
    fc_.forward(*in, c.fc_out, c.fc);
    fc_relu_.forward(c.fc_out, y, c.fc_relu);
  }

  /// Accumulates parameter gradients; writes dx when not null (it never is needed for images).
  void backward(const nn::Tensor<S>& dy, const Cache& c, nn::Tensor<S>& scratch_a,
                nn::Tensor<S>& scratch_b) {
    fc_relu_.backward(dy, &scratch_a, c.fc_relu);
    fc_.backward(scratch_a, &scratch_b, c.fc);
    for (int s = extra_stages - 1; s >= 0; --s) {
      auto& st = stages_[static_cast<std::size_t>(s)];
      const auto& sc = c.stages[static_cast<std::size_t>(s)];
      st.pool.backward(scratch_b, &scratch_a, sc.pool);
      st.relu.backward(scratch_a, &scratch_b, sc.relu);
      st.conv.backward(scratch_b, &scratch_a, sc.conv);
      std::swap(scratch_a, scratch_b);
    }
    relu0_.backward(scratch_b, &scratch_a, c.relu0);
    pool0_.backward(scratch_a, &scratch_b, c.pool0);
    conv0_.backward(scratch_b, nullptr, c.conv0);
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> p = conv0_.parameters();
    for (auto& s : stages_) nn::append_parameters(p, s.conv.parameters());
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
    return Stage{nn::Conv2d<S>(stage_channels(k - 1), stage_channels(k), 5, 1, 2, size, size,
                               prefix + "." + std::to_string(3 * k)),
                 nn::ReLU<S>(), nn::AvgPool2d<S>(stage_channels(k), 3, 2, size, size)};
  }

  nn::Conv2d<S> conv0_;
  nn::MaxPool2d<S> pool0_;
  nn::ReLU<S> relu0_;
  std::array<Stage, extra_stages> stages_;
  nn::Linear<S> fc_;
  nn::ReLU<S> fc_relu_;
};

}  // namespace lookaround::model
