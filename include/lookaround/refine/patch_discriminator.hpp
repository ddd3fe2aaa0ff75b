// PatchDiscriminator: pix2pix's PatchGAN (networks.NLayerDiscriminator): it scores overlapping
// patches of an (input, output) pair, concatenated on channels, as real or fake: one logit per
// patch. Layers C(f)-C(2f)-...: Conv(k4, s2, p1) + InstanceNorm + LeakyReLU(0.2) (no norm on the
// first), then one stride-1 block and a stride-1 convolution to one channel. Three stride-2 layers
// give pix2pix's 70x70 receptive field.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/conv2d.hpp"
#include "lookaround/nn/instance_norm2d.hpp"
#include "lookaround/nn/leaky_relu.hpp"
#include "lookaround/refine/init.hpp"

namespace lookaround::refine {

/// The shape of a PatchGAN discriminator.
struct PatchOptions {
  int in_channels = 6;  ///< input and output channels together
  int height = 128;
  int width = 256;
  int layers = 3;   ///< stride-2 layers (pix2pix: 3)
  int filters = 8;  ///< channels of the first layer (pix2pix: 64)
  std::uint64_t seed = 0;
};

/// pix2pix's PatchGAN discriminator (logits, no sigmoid: the loss takes them).
template <class S>
class PatchDiscriminator {
 public:
  using Scalar = S;
  struct Cache {
    std::vector<typename nn::Conv2d<S>::Cache> conv;
    std::vector<typename nn::InstanceNorm2d<S>::Cache> norm;
    std::vector<typename nn::LeakyReLU<S>::Cache> act;
  };

  explicit PatchDiscriminator(const PatchOptions& o) : o_(o), act_(0.2, "patch.lrelu") {
    if (o.in_channels < 1 || o.filters < 1 || o.layers < 1)
      throw std::invalid_argument(
          "PatchDiscriminator: channels, filters and layers must be "
          "positive");
    Rng rng(o.seed);
    int h = o.height, w = o.width, cin = o.in_channels;
    // layers stride-2 blocks, one stride-1 block, the stride-1 output convolution.
    for (int k = 0; k <= o.layers + 1; ++k) {
      const bool last = k == o.layers + 1;
      const int stride = k < o.layers ? 2 : 1;
      const int cout = last ? 1 : o.filters * (1 << std::min(k, 3));
      const std::string name = "patch.layer" + std::to_string(k);
      const int oh = (h + 2 - 4) / stride + 1, ow = (w + 2 - 4) / stride + 1;
      if (h + 2 < 4 || w + 2 < 4 || oh < 1 || ow < 1 || (!last && k > 0 && oh * ow < 2))
        throw std::invalid_argument("PatchDiscriminator: a " + std::to_string(o.height) + "x" +
                                    std::to_string(o.width) + " input is too small for " +
                                    std::to_string(o.layers) + " layers");
      conv_.emplace_back(cin, cout, 4, stride, 1, h, w, name + ".conv");
      init_conv(conv_.back(), rng);
      h = oh;
      w = ow;
      if (!last && k > 0) {
        norm_.emplace_back(cout, h, w, name + ".norm");
        init_norm(norm_.back(), rng);
        freeze_bias(conv_.back());
      } else {
        norm_.emplace_back();
      }
      cin = cout;
    }
    out_h_ = h;
    out_w_ = w;
  }

  const PatchOptions& options() const { return o_; }
  Eigen::Index in_features() const { return Eigen::Index{o_.in_channels} * o_.height * o_.width; }
  /// Patches scored per image.
  Eigen::Index out_features() const { return Eigen::Index{out_h_} * out_w_; }
  int out_height() const { return out_h_; }
  int out_width() const { return out_w_; }

  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y) const {
    Cache scratch;
    forward(x, y, scratch);
  }
  void forward(const nn::Tensor<S>& x, nn::Tensor<S>& y, Cache& c) const {
    nn::check_input_features("PatchDiscriminator", x, in_features(),
                             nn::chw(o_.in_channels, o_.height, o_.width));
    const std::size_t n = conv_.size();
    c.conv.resize(n);
    c.norm.resize(n);
    c.act.resize(n);
    nn::Tensor<S> h = x, t;
    for (std::size_t k = 0; k < n; ++k) {
      conv_[k].forward(h, t, c.conv[k]);
      if (k + 1 == n) {
        y = std::move(t);
        return;
      }
      if (norm_[k].channels() > 0) norm_[k].forward(t, t, c.norm[k]);
      act_.forward(t, h, c.act[k]);
    }
  }

  /// Accumulates every parameter's gradient (unless frozen) and writes dL/dx when dx is not
  /// null (the generator's gradient flows through here).
  void backward(const nn::Tensor<S>& dy, nn::Tensor<S>* dx, const Cache& c) {
    const std::size_t n = conv_.size();
    if (c.conv.size() != n)
      throw std::invalid_argument("PatchDiscriminator: backward without a training forward");
    nn::check_output_gradient("PatchDiscriminator", dy, c.conv[0].x.rows(), out_features());
    nn::Tensor<S> g = dy, gx;
    for (std::size_t k = n; k-- > 0;) {
      if (k + 1 < n) {
        act_.backward(g, &g, c.act[k]);
        if (norm_[k].channels() > 0) norm_[k].backward(g, &g, c.norm[k]);
      }
      conv_[k].backward(g, k == 0 ? dx : &gx, c.conv[k]);
      if (k > 0) std::swap(g, gx);
    }
  }

  nn::ParameterList<S> parameters() {
    nn::ParameterList<S> out;
    for (std::size_t k = 0; k < conv_.size(); ++k) {
      nn::append_parameters(out, conv_[k].parameters());
      if (norm_[k].channels() > 0) nn::append_parameters(out, norm_[k].parameters());
    }
    return out;
  }

 private:
  PatchOptions o_;
  std::vector<nn::Conv2d<S>> conv_;
  std::vector<nn::InstanceNorm2d<S>> norm_;  // 0 channels: none
  nn::LeakyReLU<S> act_;
  int out_h_ = 0, out_w_ = 0;
};

}  // namespace lookaround::refine
