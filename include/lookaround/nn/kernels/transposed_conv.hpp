// DirectTransposedConv: ConvTranspose2d on the tap kernels (tap_conv.hpp) — its forward as one
// stride-1 pass per output phase, its input gradient as a strided convolution, its weight
// gradient accumulated in registers — with no column matrix and no col2im scatter.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "lookaround/nn/kernels/bf16.hpp"
#include "lookaround/nn/kernels/conv_geometry.hpp"
#include "lookaround/nn/kernels/direct_conv.hpp"
#include "lookaround/nn/kernels/scratch.hpp"
#include "lookaround/nn/kernels/tap_conv.hpp"
#include "lookaround/nn/kernels/tap_conv_bf16.hpp"
#include "lookaround/nn/kernels/transpose.hpp"
#include "lookaround/nn/precision.hpp"

namespace lookaround::nn::kernels {

/// The sum of n values in an order fixed by n alone: 16 running sums (sum k takes every 16th
/// value from the k-th), then added in turn. A reduction that peels to an aligned address (as
/// Eigen's do) would round by where the buffer landed, and processes (MPI ranks) that must
/// agree bit for bit could differ.
template <class S>
S ordered_sum(const S* v, Eigen::Index n) {
  constexpr int lanes = 16;
  S acc[lanes] = {};
  Eigen::Index i = 0;
  for (; i + lanes <= n; i += lanes)
    for (int k = 0; k < lanes; ++k) acc[k] += v[i + k];
  for (int k = 0; i < n; ++i, ++k) acc[k] += v[i];
  S total = 0;
  for (int k = 0; k < lanes; ++k) total += acc[k];
  return total;
}

/// Why phases: output row Y = s * a + py of a stride-s transposed convolution is reached only by
/// kernel rows ki = (py + p) mod s + s * t, from input rows a + (py + p) / s - t. Each of the s*s
/// output phases is therefore an ordinary stride-1 convolution of the input with the taps of
/// that phase, about k*k / s^2 of them: the multiply-adds of the GEMM, without the column
/// matrix it writes and col2im then scatters (as large as the output times k*k / s^2).
///
/// The geometry is that of the convolution the layer is the adjoint of (conv_geometry.hpp):
/// the image side is the layer's output, the grid side (grid_c channels) its input. Weights as
/// ConvTranspose2d stores them, (grid_c, channels * k*k) row-major.
template <class S>
class DirectTransposedConv {
 public:
  /// Strides 1 and 2 and kernels up to 7 with channel counts that fill most of a register block;
  /// otherwise the caller lowers to GEMMs.
  static bool suitable(const ConvGeometry& g, int grid_c) {
    constexpr int block = TapShape<S>::block;
    return g.stride <= 2 && g.kernel <= TapShape<S>::max_kernel && grid_c * 2 >= block &&
           g.channels * 2 >= block;
  }

  DirectTransposedConv() = default;
  DirectTransposedConv(const ConvGeometry& g, int grid_c) : g_(g), grid_c_(grid_c) {
    plan_forward();
    plan_backward();
  }

  /// bf16: the forward, the input gradient and the weight gradient multiply bf16-rounded
  /// operands (weights, inputs, output gradients) with fp32 sums; the bias gradient sums the
  /// fp32 output gradient. With AVX512_BF16 in vdpbf16ps; `emulate` (the default elsewhere)
  /// rounds the operands and runs the fp32 kernels, the same numerics up to the order of
  /// additions. float only.
  void set_precision(Precision p, bool emulate = !bf16_hardware()) {
    if (p == Precision::bf16 && !std::is_same_v<S, float>)
      throw std::invalid_argument("bf16 precision needs float layers");
    precision_ = p;
    emulate_ = emulate || !bf16_hardware();
  }
  Precision precision() const { return precision_; }

  /// WRITES image_b = the transposed convolution of grid_b plus bias, for `batch` samples, each
  /// value v stored as v > 0 ? v : slope * v (a fused LeakyReLU; slope 1: none). Each register
  /// block of output channels runs all phases before the next block: the phases fill alternate
  /// values of the same cache lines, which then stay in the core's cache between them.
  void run_forward(const S* w, const S* bias, const S* grid, Eigen::Index batch, S* image,
                   S slope = S(1)) const {
    const int kk = g_.kernel * g_.kernel, cols = g_.channels * kk;
    const auto weight = [&](int c, int o, int tap) {
      return w[Eigen::Index{c} * cols + o * kk + tap];
    };
    S* padded_bias = scratch<buffer::PaddedBias, S>(up_.out_c_pad);
    std::fill(padded_bias, padded_bias + up_.out_c_pad, S(0));
    std::copy(bias, bias + g_.channels, padded_bias);
#if LOOKAROUND_BF16_KERNELS
    if constexpr (std::is_same_v<S, float>)
      if (bf16_kernels()) return forward_bf16(weight, padded_bias, grid, batch, image, slope);
#endif
    S* packed = scratch<buffer::PackedWeights, S>(packed_total_);
    for (std::size_t p = 0; p < phases_.size(); ++p)
      up_.pack(phases_[p], weight, packed + packed_at_[p]);
    if (rounds()) round_operands(packed, packed_total_);
    for_each_item(static_cast<int>(batch), [&](int b) {
      S* xp = scratch<buffer::PaddedImage, S>(up_.padded_size());
      up_.pad_image(grid + b * grid_stride(), g_.grid_h, g_.grid_w, top_, left_, xp);
      if (rounds()) round_operands(xp, up_.padded_size());
      for (int block = 0; block < up_.out_c_pad / TapShape<S>::block; ++block)
        for (std::size_t p = 0; p < phases_.size(); ++p)
          up_.run(phases_[p], xp, packed + packed_at_[p], padded_bias, image + b * image_stride(),
                  slope, block);
    });
  }

  /// From the output gradient dy of `batch` samples and their inputs x: ACCUMULATES the weight
  /// gradient into dw (when not null) and WRITES the input gradient dx (when not null). Threads
  /// split the weight gradient into disjoint tiles, each summed over the samples in a fixed
  /// order, so results do not depend on the thread count and no partial copies are added up.
  /// With a fused LeakyReLU(slope) (y: the forward's output, else null) dy is first multiplied
  /// by its derivative; db (when not null) ACCUMULATES the bias gradient.
  void run_backward(const S* w, const S* x, const S* dy, Eigen::Index batch, S* dw, S* dx,
                    const S* y = nullptr, S slope = S(1), S* db = nullptr) const {
    const int kk = g_.kernel * g_.kernel, cols = g_.channels * kk, pad_c = down_.out_c_pad;
    const Eigen::Index n_pix = Eigen::Index{g_.grid_h} * g_.grid_w;
    const Eigen::Index padded = down_.padded_size(), grad = n_pix * pad_c;
    const auto weight = [&](int c, int o, int tap) {
      return w[Eigen::Index{o} * cols + c * kk + tap];
    };
    S* packed = nullptr;
    const Eigen::Index packed_size = Eigen::Index{down_.in_c} * kk * pad_c;
    if (dx && !bf16_kernels()) {
      packed = scratch<buffer::PackedWeights, S>(packed_size);
      down_.pack(conv_, weight, packed);
      if (rounds()) round_operands(packed, packed_size);
    }
    const bf16* packed_bf16 = dx && bf16_kernels() ? pack_bf16(down_, conv_, weight) : nullptr;
    // Samples go in chunks whose padded gradients and channels-last inputs stay in the core's
    // cache: a chunk's are made, then every tile of the weight gradient (one register block of
    // input channels times a group of output channels) adds the chunk. Each tile sums the chunks
    // in sample order, so the result does not depend on the batch's size in memory either.
    constexpr int group = 8, chunk = 8;
    const Eigen::Index per = std::min<Eigen::Index>(batch, chunk);
    const bool bf16_grad = dw && bf16_kernels();
    S* dyp = scratch<buffer::PaddedGradient, S>(per * padded);
    S* xt = dw && !bf16_grad ? scratch<buffer::ChannelsLastInput, S>(per * grad) : nullptr;
    // bf16: the weight gradient's operands in pairs of neighbouring outputs (tap_conv_bf16.hpp).
    const Eigen::Index pair_grad = Eigen::Index{g_.grid_h} * pair_columns(g_.grid_w) * pad_c;
    bf16* xt2 = bf16_grad ? scratch<buffer::ChannelsLastInputBf16, bf16>(per * pair_grad) : nullptr;
    bf16* steps =
        bf16_grad ? scratch<buffer::PaddedGradientSteps, bf16>(per * padded * 2) : nullptr;
    S* sums = db ? scratch<buffer::BiasGradPartials, S>(batch * g_.channels) : nullptr;
    // The first chunk's tiles overwrite dwt: zeroing its MBs first ran on one thread.
    S* dwt = dw ? scratch<buffer::ChannelsLastWeightGrad, S>(Eigen::Index{cols} * pad_c) : nullptr;
    const int blocks = pad_c / TapShape<S>::block, groups = (g_.channels + group - 1) / group;
    for (Eigen::Index b0 = 0; b0 < batch; b0 += chunk) {
      const int n = static_cast<int>(std::min<Eigen::Index>(chunk, batch - b0));
      for_each_item(n, [&](int j) {
        const Eigen::Index b = b0 + j;
        S* gp = dyp + j * padded;
        if (y)
          down_.pad_masked(dy + b * image_stride(), y + b * image_stride(), slope, g_.height,
                           g_.width, g_.padding, g_.padding, gp);
        else
          down_.pad_image(dy + b * image_stride(), g_.height, g_.width, g_.padding, g_.padding, gp);
        if (sums)  // the border is zero: a plane's sum is its channel's
          for (int c = 0; c < g_.channels; ++c)
            sums[b * g_.channels + c] = ordered_sum(gp + c * down_.plane(), down_.plane());
        if (rounds()) round_operands(gp, padded);  // the bias gradient stays fp32's
        if (dx) input_gradient(gp, packed, packed_bf16, dx + b * grid_stride());
        const S* in = x + b * grid_stride();
        if (bf16_grad)
          return weight_grad_operands_bf16(gp, in, steps + j * padded * 2, xt2 + j * pair_grad);
        if (!xt) return;
        S* t = xt + j * grad;
        if (pad_c != grid_c_) std::fill(t, t + grad, S(0));
        transpose(in, grid_c_, n_pix, n_pix, t, pad_c);
        if (rounds()) round_operands(t, grad);
      });
      if (!dwt) continue;
      for_each_item(blocks * groups, [&](int item) {
        const int cb = item / groups * TapShape<S>::block, c_lo = item % groups * group;
        const int c_hi = std::min(c_lo + group, g_.channels);
        if (bf16_grad)
          weight_grad_bf16(steps, xt2, n, cb, c_lo, c_hi, dwt, b0 == 0);
        else
          down_.accumulate_weight_grad(g_.kernel, g_.stride, g_.grid_h, g_.grid_w, dyp, xt, n, cb,
                                       c_lo, c_hi, dwt, b0 == 0);
      });
    }
    if (sums)
      for (Eigen::Index b = 0; b < batch; ++b)
        for (int c = 0; c < g_.channels; ++c) db[c] += sums[b * g_.channels + c];
    if (dw && batch > 0) add_weight_grad(dwt, dw);
  }

 private:
  bool rounds() const {
    return precision_ == Precision::bf16 && emulate_;
  }
  bool bf16_kernels() const {
    return precision_ == Precision::bf16 && !emulate_;
  }
  static void round_operands(S* v, Eigen::Index n) {
    if constexpr (std::is_same_v<S, float>) round_to_bf16(v, n);
  }

  /// The weights of pass p in channel pairs (tap_conv_bf16.hpp), in the calling thread's buffer.
  template <class Weight>
  const bf16* pack_bf16(const TapShape<S>& shape, const TapPass& p, Weight&& weight) const {
#if LOOKAROUND_BF16_KERNELS
    if constexpr (std::is_same_v<S, float>) {
      const TapShapeBf16 bf(shape);
      bf16* packed = scratch<buffer::PackedWeightsBf16, bf16>(bf.packed_size(p));
      bf.pack(p, weight, packed);
      return packed;
    }
#endif
    (void)shape, (void)p, (void)weight;
    return nullptr;
  }

  /// The bf16 weight gradient's operands of one sample: its padded output gradient gp in
  /// step pairs and its input in (channels-last) pairs of columns.
  void weight_grad_operands_bf16(const S* gp, const S* in, bf16* steps, bf16* pairs) const {
#if LOOKAROUND_BF16_KERNELS
    if constexpr (std::is_same_v<S, float>) {
      interleave_steps(gp, down_.padded_size(), g_.stride, steps);
      const int pad_c = down_.out_c_pad, w = g_.grid_w;
      const int half = pair_columns(w) / 2;
      const Eigen::Index n_pix = Eigen::Index{g_.grid_h} * w;
      const Eigen::Index size = Eigen::Index{g_.grid_h} * half * pad_c * 2;
      if (pad_c != grid_c_ || w % 2) std::fill(pairs, pairs + size, bf16(0));
      for (int c = 0; c < grid_c_; ++c)
        for (int r = 0; r < g_.grid_h; ++r)
          for (int q = 0; q < w; ++q)
            pairs[((Eigen::Index{r} * half + q / 2) * pad_c + c) * 2 + q % 2] =
                to_bf16(in[c * n_pix + Eigen::Index{r} * w + q]);
      return;
    }
#endif
    (void)gp, (void)in, (void)steps, (void)pairs;
  }
  void weight_grad_bf16(const bf16* steps, const bf16* pairs, int n, int cb, int c_lo, int c_hi,
                        S* dwt, bool overwrite) const {
#if LOOKAROUND_BF16_KERNELS
    if constexpr (std::is_same_v<S, float>) {
      return TapShapeBf16(down_).accumulate_weight_grad(g_.kernel, g_.stride, g_.grid_h, g_.grid_w,
                                                        steps, pairs, n, cb, c_lo, c_hi, dwt,
                                                        overwrite);
    }
#endif
    (void)steps, (void)pairs, (void)n, (void)cb, (void)c_lo, (void)c_hi, (void)dwt, (void)overwrite;
  }

  /// dw[o, t] += dwt[t, o] (dwt: cols x pad_c, channels-last): 16 taps of every output channel
  /// per item, transposed by registers. One thread walking dwt across its rows took a tenth
  /// of the weight gradient's time while the other waited.
  void add_weight_grad(const S* dwt, S* dw) const {
    const int cols = g_.channels * g_.kernel * g_.kernel, pad_c = down_.out_c_pad;
    constexpr int taps = 16;
    for_each_item((cols + taps - 1) / taps, [&](int item) {
      const int t0 = item * taps, n = std::min(taps, cols - t0);
      S* block = scratch<buffer::WeightGradTile, S>(Eigen::Index{grid_c_} * taps);
      transpose(dwt + Eigen::Index{t0} * pad_c, n, grid_c_, pad_c, block, taps);
      for (int o = 0; o < grid_c_; ++o) {
        S* row = dw + Eigen::Index{o} * cols + t0;
        const S* from = block + Eigen::Index{o} * taps;
        for (int j = 0; j < n; ++j) row[j] += from[j];
      }
    });
  }

  /// dx of one sample from its padded output gradient gp, by the kernels precision_ picks.
  void input_gradient(const S* gp, const S* packed, const bf16* packed_bf16, S* dx) const {
#if LOOKAROUND_BF16_KERNELS
    if constexpr (std::is_same_v<S, float>)
      if (packed_bf16) {
        const TapShapeBf16 bf(down_);
        bf16* pairs = scratch<buffer::PaddedGradientBf16, bf16>(bf.padded_size());
        interleave_pairs(gp, down_.in_c, down_.plane(), pairs);
        return bf.run(conv_, pairs, packed_bf16, nullptr, dx);
      }
#else
    (void)packed_bf16;
#endif
    down_.run(conv_, gp, packed, nullptr, dx);  // emulated bf16: gp is rounded already
  }

#if LOOKAROUND_BF16_KERNELS
  template <class Weight>
  void forward_bf16(Weight&& weight, const S* padded_bias, const S* grid, Eigen::Index batch,
                    S* image, S slope) const {
    if constexpr (std::is_same_v<S, float>) {
      const TapShapeBf16 bf(up_);
      Eigen::Index total = 0;
      for (const TapPass& p : phases_) total += bf.packed_size(p);
      bf16* packed = scratch<buffer::PackedWeightsBf16, bf16>(total);
      bf16* at = packed;  // the phases' packed weights, one after another
      for (const TapPass& p : phases_) {
        bf.pack(p, weight, at);
        at += bf.packed_size(p);
      }
      for_each_item(static_cast<int>(batch), [&](int b) {
        S* xp = scratch<buffer::PaddedImage, S>(up_.padded_size());
        up_.pad_image(grid + b * grid_stride(), g_.grid_h, g_.grid_w, top_, left_, xp);
        bf16* pairs = scratch<buffer::PaddedImageBf16, bf16>(bf.padded_size());
        interleave_pairs(xp, up_.in_c, up_.plane(), pairs);
        for (int block = 0; block < up_.out_c_pad / TapShapeBf16::block; ++block) {
          const bf16* weights = packed;
          for (const TapPass& p : phases_) {
            bf.run(p, pairs, weights, padded_bias, image + b * image_stride(), slope, block);
            weights += bf.packed_size(p);
          }
        }
      });
    }
  }
#endif

  Eigen::Index image_stride() const {
    return g_.image_size();
  }
  Eigen::Index grid_stride() const {
    return Eigen::Index{grid_c_} * g_.cols();
  }

  /// One output phase along an axis: its outputs, the first kernel tap reaching it, the input
  /// offset of that tap and the number of taps.
  struct Phase {
    int outputs, first_tap, shift, taps;
  };
  Phase phase(int ph, int extent) const {
    const int s = g_.stride, k = g_.kernel;
    const int first = (ph + g_.padding) % s;
    return {ph < extent ? (extent - ph + s - 1) / s : 0, first, (ph + g_.padding) / s,
            first < k ? (k - 1 - first) / s + 1 : 0};
  }

  void plan_forward() {
    const int s = g_.stride, k = g_.kernel;
    top_ = left_ = 0;
    for (int ph = 0; ph < s; ++ph) {
      top_ = std::max(top_, phase(ph, g_.height).taps - 1 - phase(ph, g_.height).shift);
      left_ = std::max(left_, phase(ph, g_.width).taps - 1 - phase(ph, g_.width).shift);
    }
    int hp = top_ + g_.grid_h, wp = left_ + g_.grid_w;
    for (int py = 0; py < s; ++py)
      for (int px = 0; px < s; ++px) {
        const Phase y = phase(py, g_.height), x = phase(px, g_.width);
        if (y.outputs == 0 || x.outputs == 0) continue;
        TapPass p;
        p.rows = y.outputs;
        p.cols = x.outputs;
        p.row0 = py;
        p.col0 = px;
        p.out_step = s;
        p.set_segments();
        hp = std::max(hp, top_ + y.outputs + y.shift);
        wp = std::max(wp, left_ + p.wide + x.shift);
        phases_.push_back(p);
      }
    up_ = {grid_c_,   hp,      wp, g_.channels, TapShape<S>::pad_channels(g_.channels),
           g_.height, g_.width};
    packed_total_ = 0;
    for (TapPass& p : phases_) {
      const Phase y = phase(p.row0, g_.height), x = phase(p.col0, g_.width);
      for (int t = 0; t < y.taps; ++t)
        for (int u = 0; u < x.taps; ++u) {
          p.offsets.push_back((y.shift - t + top_) * wp + x.shift - u + left_);
          p.weight_tap.push_back((y.first_tap + s * t) * k + x.first_tap + s * u);
        }
      packed_at_.push_back(packed_total_);
      packed_total_ += Eigen::Index{grid_c_} * p.taps() * up_.out_c_pad;
    }
  }

  void plan_backward() {
    const int s = g_.stride, k = g_.kernel;
    conv_.rows = g_.grid_h;
    conv_.cols = g_.grid_w;
    conv_.step = s;
    conv_.set_segments();
    const int hp = std::max(g_.padding + g_.height, (g_.grid_h - 1) * s + k);
    const int wp = std::max(g_.padding + g_.width, (conv_.wide - 1) * s + k);
    for (int ki = 0; ki < k; ++ki)
      for (int kj = 0; kj < k; ++kj) {
        conv_.offsets.push_back(ki * wp + kj);
        conv_.weight_tap.push_back(ki * k + kj);
      }
    down_ = {g_.channels, hp,       wp, grid_c_, TapShape<S>::pad_channels(grid_c_),
             g_.grid_h,   g_.grid_w};
  }

  ConvGeometry g_;
  int grid_c_ = 0, top_ = 0, left_ = 0;
  TapShape<S> up_, down_;        // forward (grid -> image) and input gradient (image -> grid)
  std::vector<TapPass> phases_;  // forward: one pass per output phase
  std::vector<Eigen::Index> packed_at_;  // where each phase's packed weights start
  Eigen::Index packed_total_ = 0;
  TapPass conv_;  // input gradient: the strided convolution over all k*k taps
  Precision precision_ = Precision::fp32;
  bool emulate_ = true;
};

}  // namespace lookaround::nn::kernels
