// UNetGenerator: pix2pix's U-Net (Isola et al. 2017, networks.UnetGenerator) over one C x H x W
// image per row, here a decoded viewgrid stitched into one picture (canvas.hpp).
//
// Encoder block k: [LeakyReLU(0.2)] Conv(k4, s2, p1) [InstanceNorm] (no activation before the
// first, no norm on the first or the innermost, as pix2pix). Decoder block j: ReLU,
// ConvTranspose(k4, s2, p1), InstanceNorm, Dropout(0.5) in the first `dropout_blocks` blocks after
// the innermost; each decoder block but the innermost reads [skip, up] concatenated on channels;
// the outermost ends in Tanh instead of a norm. Channels double per level from `filters` up to
// 8 * filters. Dropout is active in training mode only (pix2pix keeps it at test time; a
// refinement for a figure should not change from one drawing to the next).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/conv2d.hpp"
#include "lookaround/nn/conv_transpose2d.hpp"
#include "lookaround/nn/dropout.hpp"
#include "lookaround/nn/instance_norm2d.hpp"
#include "lookaround/nn/leaky_relu.hpp"
#include "lookaround/nn/relu.hpp"
#include "lookaround/nn/tanh.hpp"
#include "lookaround/refine/init.hpp"

namespace lookaround::refine {

/// The shape of a U-Net generator.
struct UNetOptions {
  int in_channels = 3;
  int out_channels = 3;
  int height = 128;
  int width = 256;
  int depth = 5;           ///< stride-2 levels; height and width must divide by 2^depth
  int filters = 8;         ///< channels of the first level (pix2pix: 64)
  int dropout_blocks = 2;  ///< decoder blocks after the innermost with dropout (pix2pix: 3)
  std::uint64_t seed = 0;  ///< initial weights and dropout masks
};

/// pix2pix's U-Net generator.
template <class S>
class UNetGenerator {
 public:
  using Scalar = S;
  struct Cache {
    std::vector<typename nn::LeakyReLU<S>::Cache> act;
    std::vector<typename nn::Conv2d<S>::Cache> conv;
    std::vector<typename nn::InstanceNorm2d<S>::Cache> down_norm;
    std::vector<nn::Tensor<S>> down;  ///< each encoder block's output (the skips)
    std::vector<typename nn::ReLU<S>::Cache> relu;
    std::vector<typename nn::ConvTranspose2d<S>::Cache> up_conv;
    std::vector<typename nn::InstanceNorm2d<S>::Cache> up_norm;
    std::vector<typename nn::Dropout<S>::Cache> drop;
    typename nn::Tanh<S>::Cache tanh;
  };

  explicit UNetGenerator(const UNetOptions& o) : o_(o), act_(0.2, "unet.lrelu") {
    if (o.in_channels < 1 || o.out_channels < 1 || o.filters < 1 || o.depth < 2 ||
        o.dropout_blocks < 0)
      throw std::invalid_argument(
          "UNetGenerator: channels and filters must be positive, depth "
          ">= 2, dropout_blocks >= 0");
    const int f = 1 << o.depth;
    if (o.height < f || o.width < f || o.height % f || o.width % f)
      throw std::invalid_argument("UNetGenerator: a " + std::to_string(o.height) + "x" +
                                  std::to_string(o.width) + " image does not halve " +
                                  std::to_string(o.depth) + " times (needs multiples of " +
                                  std::to_string(f) + ")");
    Rng rng(o.seed);
    int h = o.height, w = o.width, cin = o.in_channels;
    for (int k = 0; k < o.depth; ++k) {
      const std::string name = "unet.down" + std::to_string(k);
      conv_.emplace_back(cin, channels(k), 4, 2, 1, h, w, name + ".conv");
      init_conv(conv_.back(), rng);
      h /= 2;
      w /= 2;
      if (k > 0 && k < o.depth - 1) {
        down_norm_.emplace_back(channels(k), h, w, name + ".norm");
        init_norm(down_norm_.back(), rng);
        freeze_bias(conv_.back());
      } else {
        down_norm_.emplace_back();
      }
      sizes_.push_back({h, w});
      cin = channels(k);
    }
    // Decoder block j reads level j's size and writes level j-1's (the image for j = 0).
    up_conv_.resize(o.depth);
    up_norm_.resize(o.depth);
    for (int j = o.depth - 1; j >= 0; --j) {
      const std::string name = "unet.up" + std::to_string(j);
      const int in = j == o.depth - 1 ? channels(j) : 2 * channels(j);
      const int out = j == 0 ? o.out_channels : channels(j - 1);
      up_conv_[j] = nn::ConvTranspose2d<S>(in, out, 4, 2, 1, 0, sizes_[j].first, sizes_[j].second,
                                           name + ".conv");
      init_conv(up_conv_[j], rng);
      if (j > 0) {
        up_norm_[j] =
            nn::InstanceNorm2d<S>(out, sizes_[j - 1].first, sizes_[j - 1].second, name + ".norm");
        init_norm(up_norm_[j], rng);
        freeze_bias(up_conv_[j]);
      }
    }
    for (int j = 0; j < o.depth; ++j)
      drop_.emplace_back(has_dropout(j) ? 0.5 : 0.0, o.seed * 7919 + static_cast<std::uint64_t>(j),
                         "unet.up" + std::to_string(j) + ".dropout");
  }

  const UNetOptions& options() const { return o_; }
  Eigen::Index in_features() const { return Eigen::Index{o_.in_channels} * o_.height * o_.width; }
  Eigen::Index out_features() const { return Eigen::Index{o_.out_channels} * o_.height * o_.width; }
  /// Channels of encoder level k.
  int channels(int k) const { return o_.filters * (1 << std::min(k, 3)); }
  bool has_dropout(int j) const {
    return j < o_.depth - 1 && j >= o_.depth - 1 - o_.dropout_blocks;
  }
  void set_training(bool on) {
    for (auto& d : drop_) d.set_training(on);
  }
  /// Restarts every dropout mask stream (so a gradient check sees the same masks twice).
  void reseed_dropout(std::uint64_t s) {
    for (std::size_t j = 0; j < drop_.size(); ++j) drop_[j].seed(s * 7919 + j);
  }

  /// Inference (dropout only in training mode).
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y) {
    Cache scratch;
    forward(x, y, scratch);
  }
  /// Training: as above, keeping what backward needs.
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y, Cache& c) {
    nn::check_input_features("UNetGenerator", x, in_features(),
                             nn::chw(o_.in_channels, o_.height, o_.width));
    const int D = o_.depth;
    c.act.resize(D);
    c.conv.resize(D);
    c.down_norm.resize(D);
    c.down.resize(D);
    c.relu.resize(D);
    c.up_conv.resize(D);
    c.up_norm.resize(D);
    c.drop.resize(D);
    nn::Tensor<S> a, t;
    for (int k = 0; k < D; ++k) {
      const nn::Tensor<S>& in = k == 0 ? x : c.down[k - 1];
      if (k > 0) act_.forward(in, a, c.act[k]);
      conv_[k].forward(k == 0 ? x : a, t, c.conv[k]);
      if (down_norm_[k].channels() > 0)
        down_norm_[k].forward(t, c.down[k], c.down_norm[k]);
      else
        c.down[k] = t;
    }
    nn::Tensor<S> u, cat;
    for (int j = D - 1; j >= 0; --j) {
      if (j == D - 1) {
        relu_.forward(c.down[j], a, c.relu[j]);
      } else {
        concat(c.down[j], u, cat);
        relu_.forward(cat, a, c.relu[j]);
      }
      up_conv_[j].forward(a, t, c.up_conv[j]);
      if (j == 0) {
        tanh_.forward(t, y, c.tanh);
      } else {
        up_norm_[j].forward(t, t, c.up_norm[j]);
        drop_[j].forward(t, u, c.drop[j]);
      }
    }
  }

  /// Accumulates every parameter's gradient and writes dL/dx when dx is not null.
  void backward(const nn::Tensor<S>& dy, nn::Tensor<S>* dx, const Cache& c) {
    const int D = o_.depth;
    if (static_cast<int>(c.down.size()) != D)
      throw std::invalid_argument("UNetGenerator: backward without a training forward");
    nn::check_output_gradient("UNetGenerator", dy, c.down[0].rows(), out_features());
    std::vector<nn::Tensor<S>> g_down(D);
    nn::Tensor<S> g, gu;
    for (int j = 0; j < D; ++j) {
      if (j == 0) {
        tanh_.backward(dy, &g, c.tanh);
      } else {
        drop_[j].backward(gu, &g, c.drop[j]);
        up_norm_[j].backward(g, &g, c.up_norm[j]);
      }
      nn::Tensor<S> ga;
      up_conv_[j].backward(g, &ga, c.up_conv[j]);
      relu_.backward(ga, &ga, c.relu[j]);
      if (j == D - 1) {
        g_down[j] = ga;
      } else {
        const Eigen::Index skip = c.down[j].cols();
        g_down[j] = ga.leftCols(skip);
        gu = ga.rightCols(ga.cols() - skip);
      }
    }
    for (int k = D - 1; k >= 0; --k) {
      nn::Tensor<S>& gk = g_down[k];
      if (down_norm_[k].channels() > 0) down_norm_[k].backward(gk, &gk, c.down_norm[k]);
      if (k == 0) {
        conv_[0].backward(gk, dx, c.conv[0]);
      } else {
        nn::Tensor<S> ga;
        conv_[k].backward(gk, &ga, c.conv[k]);
        act_.backward(ga, &ga, c.act[k]);
        g_down[k - 1] += ga;
      }
    }
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> out;
    for (int k = 0; k < o_.depth; ++k) {
      nn::append_parameters(out, conv_[k].parameters());
      if (down_norm_[k].channels() > 0) nn::append_parameters(out, down_norm_[k].parameters());
    }
    for (int j = o_.depth - 1; j >= 0; --j) {
      nn::append_parameters(out, up_conv_[j].parameters());
      if (j > 0) nn::append_parameters(out, up_norm_[j].parameters());
    }
    return out;
  }

 private:
  /// [a, b] on channels: rows are C*H*W with channels outermost, so the rows join end to end.
  static void concat(const nn::Tensor<S>& a, const nn::Tensor<S>& b, nn::Tensor<S>& out) {
    out.resize(a.rows(), a.cols() + b.cols());
    out.leftCols(a.cols()) = a;
    out.rightCols(b.cols()) = b;
  }
  UNetOptions o_;
  std::vector<std::pair<int, int>> sizes_;  // each encoder level's output size
  std::vector<nn::Conv2d<S>> conv_;
  std::vector<nn::InstanceNorm2d<S>> down_norm_;  // default-constructed (0 channels): none
  std::vector<nn::ConvTranspose2d<S>> up_conv_;
  std::vector<nn::InstanceNorm2d<S>> up_norm_;
  std::vector<nn::Dropout<S>> drop_;
  nn::LeakyReLU<S> act_;
  nn::ReLU<S> relu_;
  nn::Tanh<S> tanh_;
};

}  // namespace lookaround::refine
