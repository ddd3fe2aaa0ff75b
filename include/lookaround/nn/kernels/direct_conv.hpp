// DirectConv: stride-1 convolution kernels that keep a block of output channels times a row
// segment of outputs in SIMD registers, for Conv2d's forward, input gradient and weight gradient.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstddef>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/scratch.hpp"
#include "lookaround/nn/kernels/simd.hpp"
#include "lookaround/nn/kernels/transpose.hpp"
#include "lookaround/nn/kernels/with_constant.hpp"

namespace lookaround::nn::kernels {

/// Runs body(item) for item = 0 .. items-1 on the worker threads, each taking the next item
/// when it is free: on a shared machine one descheduled thread then delays the pass by one item,
/// not by half the batch. Results must not depend on which thread ran an item.
template <class Body>
void for_each_item(int items, Body&& body) {
  std::atomic<int> next{0};
  parallel_for(0, thread_count(), [&](std::ptrdiff_t, std::ptrdiff_t, int) {
    for (int item = next++; item < items; item = next++) body(item);
  });
}

/// A stride-1 convolution of an in_c x h x w image with zero padding `pad` and a k x k kernel
/// into out_c channels. The image is first copied into a zero-bordered buffer (in_c planes of
/// hp x wp) wide enough that every row segment of `seg` outputs reads inside it, so the inner
/// loops have no bounds tests. Output channels are padded to whole register blocks.
///
/// Why not im2col + GEMM: at SENSE's shapes (15x15 and 7x7 images) the column matrix is 25x the
/// image, the GEMMs are thin, and copying plus packing cost as much as the multiply-adds.
template <class S>
struct DirectConv {
  using Storage = S;  ///< what the packed weights and the padded image hold
  using V = Simd<S>;
  using Packet = typename V::Reg;
  static constexpr int lanes = V::lanes;
  static constexpr int vectors = 2;  // output-channel packets per register block
  static constexpr int block = lanes * vectors;
  static constexpr int max_seg = 8;  // outputs of a row per register block
  static constexpr int max_kernel = 7;
  // The forward along rows (run_rows): row_vectors packets of one channel's row times
  // row_channels channels in registers.
  static constexpr int row_vectors = 2;
  static constexpr int row_channels = 8;
  static constexpr int row_span = row_vectors * lanes;

  int in_c = 0, out_c = 0, k = 1, pad = 0, h = 0, w = 0;
  int out_h = 0, out_w = 0, seg = 1, wide_w = 0, hp = 0, wp = 0, out_c_pad = 0;
  /// Whether the forward keeps outputs along a row in the registers (few input channels and
  /// rows of at least row_span outputs) rather than a block of output channels.
  bool along_rows = false;

  /// Whether these kernels handle the convolution (stride 1, padding below the kernel, channel
  /// counts that fill most of a register block); otherwise the caller lowers to GEMMs.
  static bool suitable(int in_c, int out_c, int k, int stride, int pad) {
    return suitable_forward(out_c, k, stride, pad) && in_c * 2 >= block;
  }
  /// Whether the forward and the weight gradient suit them: the output channels fill the
  /// register blocks, however few input channels (SENSE's first layer sees 1 or 3); the input
  /// gradient, whose outputs are those input channels, then goes elsewhere.
  static bool suitable_forward(int out_c, int k, int stride, int pad) {
    return stride == 1 && pad < k && k <= max_kernel && out_c * 2 >= block;
  }

  DirectConv() = default;
  DirectConv(int in_channels, int out_channels, int kernel, int padding, int height, int width)
      : in_c(in_channels), out_c(out_channels), k(kernel), pad(padding), h(height), w(width) {
    out_h = h + 2 * pad - k + 1;
    out_w = w + 2 * pad - k + 1;
    const int segments = (out_w + max_seg - 1) / max_seg;
    seg = (out_w + segments - 1) / segments;
    wide_w = segments * seg;
    along_rows = in_c * 2 < block && out_w >= row_span;
    if (along_rows) wide_w = (out_w + row_span - 1) / row_span * row_span;
    hp = out_h + k - 1;
    wp = wide_w + k - 1;
    out_c_pad = (out_c + block - 1) / block * block;
  }

  Eigen::Index plane() const { return Eigen::Index{hp} * wp; }
  Eigen::Index padded_size() const { return Eigen::Index{in_c} * plane(); }
  Eigen::Index taps() const { return Eigen::Index{in_c} * k * k; }
  /// Size of the packed weights and of the weight gradient, (in_c * k * k) x out_c_pad.
  Eigen::Index packed_size() const { return taps() * out_c_pad; }

  /// Copies an in_c x h x w image into the zero-bordered buffer `xp` (padded_size() values).
  void pad_image(const S* image, S* xp) const {
    std::fill(xp, xp + padded_size(), S(0));
    for (int c = 0; c < in_c; ++c)
      for (int y = 0; y < h; ++y)
        std::copy(image + (Eigen::Index{c} * h + y) * w, image + (Eigen::Index{c} * h + y + 1) * w,
                  xp + c * plane() + Eigen::Index{y + pad} * wp + pad);
  }

  /// Packs a weight (out_c, in_c*k*k), as Conv2d stores it, to (in_c*k*k, out_c_pad).
  void pack_weights(const S* weight, S* packed) const {
    pack_weight_block(weight, 0, out_c_pad, packed);
  }
  /// The same for the output channels [c_lo, c_hi) alone (a whole number of register blocks,
  /// c_hi clipped to out_c), into their columns of a full-size `packed`.
  void pack_weight_block(const S* weight, int c_lo, int c_hi, S* packed) const {
    const int real_hi = std::min(c_hi, out_c);
    if (real_hi > c_lo)
      transpose(weight + Eigen::Index{c_lo} * taps(), real_hi - c_lo, taps(), taps(), packed + c_lo,
                out_c_pad);
    if (c_hi > real_hi)
      for (Eigen::Index t = 0; t < taps(); ++t)
        std::fill(packed + t * out_c_pad + std::max(real_hi, c_lo), packed + t * out_c_pad + c_hi,
                  S(0));
  }
  /// The bias padded with zeros to out_c_pad values, in the calling thread's buffer.
  const S* pad_bias(const S* bias) const {
    S* padded = scratch<buffer::PaddedBias, S>(out_c_pad);
    std::fill(padded + out_c, padded + out_c_pad, S(0));
    std::copy(bias, bias + out_c, padded);
    return padded;
  }
  /// Packs a Conv2d weight (in_c, out_c*k*k) seen from its input gradient: this convolution
  /// (in = the layer's output channels) uses it transposed and flipped in both directions.
  void pack_flipped(const S* weight, S* packed) const {
    std::fill(packed, packed + packed_size(), S(0));
    const int kk = k * k;
    for (int i = 0; i < in_c; ++i)
      for (int o = 0; o < out_c; ++o)
        for (int t = 0; t < kk; ++t)
          packed[(Eigen::Index{i} * kk + t) * out_c_pad + o] =
              weight[(Eigen::Index{i} * out_c + o) * kk + (kk - 1 - t)];
  }

  /// out (out_c x out_h x out_w, planar) = convolution of the padded image `xp` with the packed
  /// weights, plus `bias` (out_c_pad values) when not null; only output rows [y0, y1) when given,
  /// and (not along rows) only the register blocks of output channels [c_lo, c_hi).
  void run(const S* xp, const S* packed, const S* bias, S* out, int y0 = 0, int y1 = -1,
           int c_lo = 0, int c_hi = -1) const {
    if (y1 < 0) y1 = out_h;
    if (c_hi < 0) c_hi = out_c_pad;
    if (along_rows) return run_rows(xp, packed, bias, out, y0, y1);
    with_constant<1, max_seg>(seg, [&](auto r) {
      run_segments<decltype(r)::value>(xp, packed, bias, out, y0, y1, c_lo, c_hi);
    });
  }
  /// Register blocks of output channels (the forward's unit of work along channels).
  int channel_blocks() const { return out_c_pad / block; }

  /// dwt (in_c*k*k x out_c_pad) += correlation of the padded image `xp` with the output
  /// gradient `dyt`, stored channels-last (out_h*out_w rows of out_c_pad values).
  void accumulate_weight_grad(const S* xp, const S* dyt, S* dwt) const {
    with_constant<1, max_kernel>(
        k, [&](auto kernel) { weight_grad<decltype(kernel)::value>(xp, dyt, dwt); });
  }

  /// Transposes a planar out_c x (out_h*out_w) gradient to channels-last rows of out_c_pad.
  void to_channels_last(const S* dy, S* dyt) const {
    const Eigen::Index n = Eigen::Index{out_h} * out_w;
    if (out_c_pad != out_c) std::fill(dyt, dyt + n * out_c_pad, S(0));
    for (int o = 0; o < out_c; ++o)
      for (Eigen::Index p = 0; p < n; ++p) dyt[p * out_c_pad + o] = dy[o * n + p];
  }

 private:
  // SENSE's first layer (1 or 3 input channels: 25 or 75 multiply-adds per output) spent a
  // third of its time in run_segments' epilogue, which scatters a channels-by-outputs tile
  // one value at a time; here every store is a whole packet of one channel's row.
  void run_rows(const S* xp, const S* packed, const S* bias, S* out, int y0, int y1) const {
    const Eigen::Index area = Eigen::Index{out_h} * out_w;
    for (int cb = 0; cb < out_c; cb += row_channels)
      for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < wide_w; x0 += row_span) {
          Packet acc[row_channels][row_vectors];
          for (int o = 0; o < row_channels; ++o) {
            const Packet b = bias ? V::broadcast(bias[cb + o]) : V::zero();
            for (int j = 0; j < row_vectors; ++j) acc[o][j] = b;
          }
          const S* wr = packed + cb;
          for (int c = 0; c < in_c; ++c) {
            const S* xr = xp + c * plane() + Eigen::Index{y} * wp + x0;
            for (int ki = 0; ki < k; ++ki, xr += wp)
              for (int kj = 0; kj < k; ++kj, wr += out_c_pad) {
                Packet xv[row_vectors];
                for (int j = 0; j < row_vectors; ++j) xv[j] = V::load(xr + kj + j * lanes);
                for (int o = 0; o < row_channels; ++o) {
                  const Packet wb = V::broadcast(wr[o]);
                  for (int j = 0; j < row_vectors; ++j) acc[o][j] = V::fmadd(wb, xv[j], acc[o][j]);
                }
              }
          }
          const int channels = std::min(row_channels, out_c - cb);
          for (int o = 0; o < channels; ++o) {
            S* row = out + (cb + o) * area + Eigen::Index{y} * out_w + x0;
            for (int j = 0; j < row_vectors; ++j) {
              const int valid = std::min(lanes, out_w - x0 - j * lanes);
              if (valid == lanes) {
                V::store(row + j * lanes, acc[o][j]);
              } else if (valid > 0) {
                alignas(64) S part[lanes];
                V::store(part, acc[o][j]);
                std::copy(part, part + valid, row + j * lanes);
              }
            }
          }
        }
  }

  template <int R>
  void run_segments(const S* xp, const S* packed, const S* bias, S* out, int y0, int y1, int c_lo,
                    int c_hi) const {
    const Eigen::Index area = Eigen::Index{out_h} * out_w;
    alignas(64) S tile[R * block];
    for (int cb = c_lo; cb < c_hi; cb += block)
      for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < wide_w; x0 += R) {
          Packet acc[R][vectors];
          for (int v = 0; v < vectors; ++v) {
            const Packet b = bias ? V::load(bias + cb + v * lanes) : V::zero();
            for (int r = 0; r < R; ++r) acc[r][v] = b;
          }
          const S* wr = packed + cb;
          for (int c = 0; c < in_c; ++c) {
            const S* xr = xp + c * plane() + Eigen::Index{y} * wp + x0;
            for (int ki = 0; ki < k; ++ki, xr += wp)
              for (int kj = 0; kj < k; ++kj, wr += out_c_pad) {
                Packet wv[vectors];
                for (int v = 0; v < vectors; ++v) wv[v] = V::load(wr + v * lanes);
                for (int r = 0; r < R; ++r) {
                  const Packet xb = V::broadcast(xr[kj + r]);
                  for (int v = 0; v < vectors; ++v) acc[r][v] = V::fmadd(wv[v], xb, acc[r][v]);
                }
              }
          }
          for (int r = 0; r < R; ++r)
            for (int v = 0; v < vectors; ++v) V::store(tile + r * block + v * lanes, acc[r][v]);
          const int valid = std::min(R, out_w - x0);
          const int channels = std::min(block, out_c - cb);
          for (int o = 0; o < channels; ++o) {
            S* row = out + (cb + o) * area + Eigen::Index{y} * out_w + x0;
            for (int r = 0; r < valid; ++r) row[r] = tile[r * block + o];
          }
        }
  }

  template <int K>
  void weight_grad(const S* xp, const S* dyt, S* dwt) const {
    // Two kernel rows at a time keep 2 * K * vectors accumulators in registers for K <= 5.
    constexpr int rows = K <= 5 ? 2 : 1;
    for (int cb = 0; cb < out_c_pad; cb += block)
      for (int c = 0; c < in_c; ++c) {
        int ki = 0;
        for (; ki + rows <= K; ki += rows) weight_grad_rows<K, rows>(xp, dyt, dwt, cb, c, ki);
        for (; ki < K; ++ki) weight_grad_rows<K, 1>(xp, dyt, dwt, cb, c, ki);
      }
  }

  template <int K, int G>
  void weight_grad_rows(const S* xp, const S* dyt, S* dwt, int cb, int c, int ki0) const {
    Packet acc[G][K][vectors];
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j)
        for (int v = 0; v < vectors; ++v) acc[g][j][v] = V::zero();
    for (int y = 0; y < out_h; ++y) {
      const S* xr = xp + c * plane() + Eigen::Index{y + ki0} * wp;
      const S* d = dyt + Eigen::Index{y} * out_w * out_c_pad + cb;
      for (int x = 0; x < out_w; ++x, d += out_c_pad) {
        Packet dv[vectors];
        for (int v = 0; v < vectors; ++v) dv[v] = V::load(d + v * lanes);
        for (int g = 0; g < G; ++g)
          for (int j = 0; j < K; ++j) {
            const Packet xb = V::broadcast(xr[g * wp + x + j]);
            for (int v = 0; v < vectors; ++v) acc[g][j][v] = V::fmadd(dv[v], xb, acc[g][j][v]);
          }
      }
    }
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j) {
        S* dst = dwt + ((Eigen::Index{c} * K + ki0 + g) * K + j) * out_c_pad + cb;
        for (int v = 0; v < vectors; ++v) {
          S* p = dst + v * lanes;
          V::store(p, V::add(V::load(p), acc[g][j][v]));
        }
      }
  }
};

}  // namespace lookaround::nn::kernels
