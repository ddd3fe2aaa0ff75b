// TapConv: register-blocked convolution kernels over a list of taps (offsets into a zero-bordered
// input), for any stride, and the matching weight gradient: the building blocks of the direct
// ConvTranspose2d (transposed_conv.hpp), which needs no column matrix.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <type_traits>
#include <utility>
#include <vector>

#include "lookaround/nn/kernels/scratch.hpp"
#include "lookaround/nn/kernels/simd.hpp"
#include "lookaround/nn/kernels/with_constant.hpp"

namespace lookaround::nn::kernels {

/// One pass of a convolution written as taps: for outputs (a, b) with a < rows, b < cols,
///   out[o, row0 + a * out_step, col0 + b * out_step] =
///     bias[o] + sum_{c, t} packed[(c * taps + t), o] * xp[c, a * step, b * step + offsets[t]]
/// where xp is an in_c x hp x wp zero-bordered input (offsets[t] already include the tap's row).
/// A stride-s convolution is one pass with step s over all k*k taps; a transposed convolution
/// is s*s passes of step 1 (its output phases), each over the taps that reach that phase.
struct TapPass {
  int rows = 0, cols = 0, step = 1;
  int row0 = 0, col0 = 0, out_step = 1;
  int seg = 1, wide = 0;        ///< outputs per register block along a row; cols rounded up to seg
  int tile_rows = 1;            ///< rows per register block: 2 when one row fills half or less
  std::vector<int> offsets;     ///< per tap: row * wp + column in the padded plane
  std::vector<int> weight_tap;  ///< per tap: ki * k + kj, the weight entry it multiplies

  static constexpr int max_seg = 8;
  /// Splits cols into equal segments of at most max_seg (the last segment reads past cols into
  /// the border, which the padded plane must cover: wide outputs per row). Rows of at most
  /// max_seg / 2 outputs go two to a register block: DECODE's first up-convolution (4 x 4 per
  /// phase) ran 4 outputs x 2 packets, too few multiply-adds per weight load and too few
  /// independent sums to cover the multiply-add latency.
  void set_segments() {
    const int segments = std::max(1, (cols + max_seg - 1) / max_seg);
    seg = std::max(1, (cols + segments - 1) / segments);
    wide = segments * seg;
    tile_rows = segments == 1 && 2 * seg <= max_seg && rows % 2 == 0 ? 2 : 1;
  }
  int taps() const { return static_cast<int>(offsets.size()); }
};

/// The shapes a TapPass runs over: the padded input and the output, channels padded to whole
/// register blocks on the output side.
template <class S>
struct TapShape {
  using V = Simd<S>;
  static constexpr int lanes = V::lanes;
  static constexpr int vectors = 2;  // output-channel packets per register block
  static constexpr int block = lanes * vectors;

  int in_c = 0, hp = 0, wp = 0;                        ///< padded input
  int out_c = 0, out_c_pad = 0, out_h = 0, out_w = 0;  ///< output planes

  Eigen::Index plane() const { return Eigen::Index{hp} * wp; }
  Eigen::Index padded_size() const { return Eigen::Index{in_c} * plane(); }
  static int pad_channels(int c) { return (c + block - 1) / block * block; }

  /// Copies an in_c x h x w image into xp at (top, left) of each zero-bordered plane.
  void pad_image(const S* image, int h, int w, int top, int left, S* xp) const {
    pad_rows(h, w, top, left, xp,
             [&](Eigen::Index at, S* dst) { std::copy(image + at, image + at + w, dst); });
  }

  /// As pad_image, of g = dy where y > 0 and slope * dy elsewhere: the input gradient of a
  /// LeakyReLU(slope > 0) from its output y, whose sign is its input's.
  void pad_masked(const S* dy, const S* y, S slope, int h, int w, int top, int left, S* xp) const {
    pad_rows(h, w, top, left, xp, [&](Eigen::Index at, S* dst) {
      for (int q = 0; q < w; ++q) dst[q] = y[at + q] > S(0) ? dy[at + q] : dy[at + q] * slope;
    });
  }

  /// Zeroes the border of each plane of xp and has row(at, dst) write the w values of image
  /// row `at` (an offset into the in_c x h x w image) at dst. Only the border is zeroed:
  /// filling every plane first wrote most of each padded input twice.
  template <class Row>
  void pad_rows(int h, int w, int top, int left, S* xp, Row&& row) const {
    for (int c = 0; c < in_c; ++c) {
      S* const first = xp + c * plane();
      S* zero_from = first;  // the border runs from here to the next row's image values
      for (int r = 0; r < h; ++r) {
        S* dst = first + Eigen::Index{r + top} * wp + left;
        std::fill(zero_from, dst, S(0));
        row((Eigen::Index{c} * h + r) * w, dst);
        zero_from = dst + w;
      }
      std::fill(zero_from, first + plane(), S(0));
    }
  }

  /// Packs the weights of a pass, (in_c * taps) x out_c_pad: weight(c, o, tap) gives the entry
  /// input channel c contributes to output channel o through weight tap `tap` (ki * k + kj).
  template <class Weight>
  void pack(const TapPass& p, Weight&& weight, S* packed) const {
    const int taps = p.taps();
    std::fill(packed, packed + Eigen::Index{in_c} * taps * out_c_pad, S(0));
    for (int c = 0; c < in_c; ++c)
      for (int t = 0; t < taps; ++t)
        for (int o = 0; o < out_c; ++o)
          packed[(Eigen::Index{c} * taps + t) * out_c_pad + o] = weight(c, o, p.weight_tap[t]);
  }

  /// Runs pass p on the padded input xp with its packed weights (bias: out_c_pad values, or
  /// null), each output v stored as v > 0 ? v : slope * v (a fused LeakyReLU; 1: none).
  /// only_block >= 0: that register block of output channels alone.
  void run(const TapPass& p, const S* xp, const S* packed, const S* bias, S* out, S slope = S(1),
           int only_block = -1) const {
    if (p.step == 1) return run_step<1>(p, xp, packed, bias, out, slope, only_block);
    if (p.step == 2) return run_step<2>(p, xp, packed, bias, out, slope, only_block);
    // Other strides: one output at a time.
    run_segments<1, 0>(p, xp, packed, bias, out, slope, only_block);
  }

  /// Stores a finished register tile, R outputs along a row times `channels` output channels
  /// (tile[r * block + o]), at at[o * out_plane + r * out_step], each v as v > 0 ? v : slope * v.
  /// Whole tiles at out steps 1 and 2 (every pass of DECODE) take a loop whose offsets are
  /// constants: with them at run time GCC 12 kept each one in a vector register and moved it
  /// back for every store, which cost more than the stores.
  template <int R>
  static void store_tile(const S* tile, int valid, int channels, int out_step,
                         Eigen::Index out_plane, S* at, S slope) {
    if (valid == R && out_step == 2) return store_whole<R, 2>(tile, channels, out_plane, at, slope);
    if (valid == R && out_step == 1) return store_whole<R, 1>(tile, channels, out_plane, at, slope);
    for (int o = 0; o < channels; ++o)
      for (int r = 0; r < valid; ++r) {
        const S v = tile[r * block + o];
        at[o * out_plane + r * out_step] = v > S(0) ? v : v * slope;
      }
  }

  /// store_tile for each of the Rows rows of a finished register block of pass p (R outputs
  /// each, from output row a and column x0 of the pass): `valid` outputs per row, `channels`
  /// output channels, block_out the output at the block's first channel.
  template <int R, int Rows>
  static void store_rows(const TapPass& p, const S* tile, int a, int x0, int valid, int channels,
                         int out_w, Eigen::Index out_plane, S* block_out, S slope) {
    for (int g = 0; g < Rows; ++g) {
      const Eigen::Index first =
          Eigen::Index{p.row0 + (a + g) * p.out_step} * out_w + p.col0 + x0 * p.out_step;
      store_tile<R>(tile + g * R * block, valid, channels, p.out_step, out_plane, block_out + first,
                    slope);
    }
  }

  /// dwt[(c * k*k + tap), o] += sum over the n samples and outputs (a, b) of
  ///   xp_j[c, a * step + ki, b * step + kj] * dyt_j[(a * cols + b), o]
  /// for the k x k taps (ki, kj), the input channels c in [c_lo, c_hi) and the output channels o
  /// of the register block starting at cb, where xp_j = xp + j * padded_size() are padded
  /// inputs and dyt_j = dyt + j * rows * cols * out_c_pad output gradients stored channels-last.
  /// Tiles (cb, c) are disjoint parts of dwt, so threads may run different tiles at once.
  /// `overwrite`: the tile's old contents are taken as zero (0 + sum is stored: the same bits
  /// as adding to a zeroed dwt, without zeroing it first).
  void accumulate_weight_grad(int k, int step, int rows, int cols, const S* xp, const S* dyt, int n,
                              int cb, int c_lo, int c_hi, S* dwt, bool overwrite) const {
    const GradArgs a{rows, cols, step, n, xp, dyt, dwt, overwrite};
    with_constant<1, max_kernel>(k, [&](auto kernel) {
      for (int c = c_lo; c < c_hi; ++c) weight_grad<decltype(kernel)::value>(a, cb, c);
    });
  }
  static constexpr int max_kernel = 7;

 private:
  using Packet = typename V::Reg;

  template <int Step>
  void run_step(const TapPass& p, const S* xp, const S* packed, const S* bias, S* out, S slope,
                int only_block) const {
    with_constant<1, TapPass::max_seg>(p.seg, [&](auto r) {
      constexpr int R = decltype(r)::value;
      if constexpr (2 * R <= TapPass::max_seg)
        if (p.tile_rows == 2)
          return run_segments<R, Step, 2>(p, xp, packed, bias, out, slope, only_block);
      run_segments<R, Step>(p, xp, packed, bias, out, slope, only_block);
    });
  }

  /// Step 0 means the pass's own (runtime) step, with R == 1. Rows: output rows per register
  /// block (2 only for passes whose row is one segment, wide == R, and whose rows are even), so
  /// a block holds Rows * R outputs; each output's sum runs in the same order either way.
  ///
  /// Why chunks of input channels: the packed weights of one register block of output channels
  /// (in_c * taps * block values, 300 KB for DECODE's largest) are streamed once per block of
  /// outputs; a chunk's weights stay in the L1 cache across all the pass's outputs instead. The
  /// sums of earlier chunks wait in a small channels-last buffer (rows * wide * block values).
  template <int R, int Step, int Rows = 1>
  void run_segments(const TapPass& p, const S* xp, const S* packed, const S* bias, S* out, S slope,
                    int only_block) const {
    constexpr int N = Rows * R;  // outputs per register block
    const int step = Step > 0 ? Step : p.step, taps = p.taps();
    const int* offsets = p.offsets.data();
    const Eigen::Index out_plane = Eigen::Index{out_h} * out_w, row_step = Eigen::Index{step} * wp;
    const int seg = Step > 0 ? R : 1, wide = Step > 0 ? p.wide : p.cols;
    const int chunk = std::max(1, chunk_bytes / std::max(1, taps * block * int(sizeof(S))));
    S* partial = chunk < in_c
                     ? scratch<buffer::TapPartialSums, S>(Eigen::Index{p.rows} * wide * block)
                     : nullptr;
    alignas(64) S tile[N * block];
    const int cb_lo = only_block < 0 ? 0 : only_block * block;
    const int cb_hi = only_block < 0 ? out_c_pad : cb_lo + block;
    for (int cb = cb_lo; cb < cb_hi; cb += block)
      for (int c0 = 0; c0 < in_c; c0 += chunk) {
        const int c1 = std::min(in_c, c0 + chunk);
        for (int a = 0; a < p.rows; a += Rows)
          for (int x0 = 0; x0 < wide; x0 += seg) {
            // With Rows == 2, wide == R: the next row's sums follow this row's.
            S* sums = partial ? partial + (Eigen::Index{a} * wide + x0) * block : nullptr;
            Packet acc[N][vectors];
            for (int v = 0; v < vectors; ++v) {
              const Packet b = bias ? V::load(bias + cb + v * lanes) : V::zero();
              for (int r = 0; r < N; ++r)
                acc[r][v] = c0 > 0 ? V::load(sums + r * block + v * lanes) : b;
            }
            const S* wr = packed + Eigen::Index{c0} * taps * out_c_pad + cb;
            const S* base = xp + c0 * plane() + Eigen::Index{a} * row_step + x0 * step;
            for (int c = c0; c < c1; ++c, base += plane())
              for (int t = 0; t < taps; ++t, wr += out_c_pad) {
                // The N broadcasts first, then one weight packet at a time: with both weight
                // packets live across the broadcasts, GCC 12 kept the second on the stack
                // and reloaded it for every multiply-add (forward 1.3x slower).
                const S* xr = base + offsets[t];
                Packet xb[N];
                for (int g = 0; g < Rows; ++g)
                  for (int r = 0; r < R; ++r)
                    xb[g * R + r] = V::broadcast(xr[g * row_step + r * step]);
                for (int v = 0; v < vectors; ++v) {
                  const Packet wv = V::load(wr + v * lanes);
                  for (int r = 0; r < N; ++r) acc[r][v] = V::fmadd(wv, xb[r], acc[r][v]);
                }
              }
            S* dst = c1 < in_c ? sums : tile;
            for (int r = 0; r < N; ++r)
              for (int v = 0; v < vectors; ++v) V::store(dst + r * block + v * lanes, acc[r][v]);
            if (c1 < in_c) continue;
            store_rows<R, Rows>(p, tile, a, x0, std::min(seg, p.cols - x0),
                                std::min(block, out_c - cb), out_w, out_plane, out + cb * out_plane,
                                slope);
          }
      }
  }
  template <int R, int OutStep>
  static void store_whole(const S* tile, int channels, Eigen::Index out_plane, S* at, S slope) {
    for (int o = 0; o < channels; ++o, at += out_plane)
      for (int r = 0; r < R; ++r) {
        const S v = tile[r * block + o];
        at[r * OutStep] = v > S(0) ? v : v * slope;
      }
  }
  // The packed weights of one chunk of input channels (one register block of outputs).
  static constexpr int chunk_bytes = 32 * 1024;

  struct GradArgs {
    int rows, cols, step, n;
    const S *xp, *dyt;
    S* dwt;
    bool overwrite;
  };

  template <int K>
  void weight_grad(const GradArgs& a, int cb, int c) const {
    // Two kernel rows at a time keep 2 * K * vectors accumulators in registers for K <= 5.
    constexpr int rows = K <= 5 ? 2 : 1;
    int ki = 0;
    for (; ki + rows <= K; ki += rows) weight_grad_rows<K, rows>(a, cb, c, ki);
    for (; ki < K; ++ki) weight_grad_rows<K, 1>(a, cb, c, ki);
  }

  template <int K, int G>
  void weight_grad_rows(const GradArgs& a, int cb, int c, int ki0) const {
    Packet acc[G][K][vectors];
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j)
        for (int v = 0; v < vectors; ++v) acc[g][j][v] = V::zero();
    const Eigen::Index grad_size = Eigen::Index{a.rows} * a.cols * out_c_pad;
    for (int s = 0; s < a.n; ++s)
      for (int y = 0; y < a.rows; ++y) {
        const S* xr =
            a.xp + s * padded_size() + c * plane() + (Eigen::Index{y} * a.step + ki0) * wp;
        const S* d = a.dyt + s * grad_size + Eigen::Index{y} * a.cols * out_c_pad + cb;
        for (int x = 0; x < a.cols; ++x, d += out_c_pad, xr += a.step) {
          Packet dv[vectors];
          for (int v = 0; v < vectors; ++v) dv[v] = V::load(d + v * lanes);
          for (int g = 0; g < G; ++g)
            for (int j = 0; j < K; ++j) {
              const Packet xb = V::broadcast(xr[g * wp + j]);
              for (int v = 0; v < vectors; ++v) acc[g][j][v] = V::fmadd(dv[v], xb, acc[g][j][v]);
            }
        }
      }
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j) {
        S* dst = a.dwt + ((Eigen::Index{c} * K + ki0 + g) * K + j) * out_c_pad + cb;
        for (int v = 0; v < vectors; ++v) {
          S* q = dst + v * lanes;
          V::store(q, V::add(a.overwrite ? V::zero() : V::load(q), acc[g][j][v]));
        }
      }
  }
};

}  // namespace lookaround::nn::kernels
