// DirectConv's forward (stride 1, a register block of output channels times a row segment) with
// bf16 operands and fp32 sums: DirectConvBf16 on vdpbf16ps, RoundedDirectConv its emulation.
// The inference path of SENSE's convolutions at ModelOptions::act_precision bf16.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "lookaround/nn/kernels/bf16.hpp"
#include "lookaround/nn/kernels/direct_conv.hpp"
#include "lookaround/nn/kernels/scratch.hpp"

namespace lookaround::nn::kernels {

// Both kernels offer what DirectConvLayer's splits call: Storage (what the packed weights and
// the padded image hold), packed_size, pack_weights, pack_weight_block, padded_size, pad_image,
// pad_bias and run, with DirectConv's meanings.

/// bf16 emulated: the fp32 kernel on weights and inputs rounded to bf16 (the same products,
/// fp32 sums in DirectConv's order), for CPUs without AVX512_BF16 and as the tests' reference.
struct RoundedDirectConv {
  using Storage = float;
  const DirectConv<float>& s;

  Eigen::Index packed_size() const { return s.packed_size(); }
  Eigen::Index padded_size() const { return s.padded_size(); }
  void pack_weights(const float* weight, float* packed) const {
    pack_weight_block(weight, 0, s.out_c_pad, packed);
  }
  void pack_weight_block(const float* weight, int c_lo, int c_hi, float* packed) const {
    s.pack_weight_block(weight, c_lo, c_hi, packed);
    for (Eigen::Index t = 0; t < s.taps(); ++t)
      round_to_bf16(packed + t * s.out_c_pad + c_lo, c_hi - c_lo);
  }
  void pad_image(const float* image, float* xp) const {
    s.pad_image(image, xp);
    round_to_bf16(xp, s.padded_size());
  }
  const float* pad_bias(const float* bias) const { return s.pad_bias(bias); }
  void run(const float* xp, const float* packed, const float* bias, float* out, int y0, int y1,
           int c_lo = 0, int c_hi = -1) const {
    s.run(xp, packed, bias, out, y0, y1, c_lo, c_hi);
  }
};

#if LOOKAROUND_BF16_KERNELS

/// bf16 on vdpbf16ps: the image in channel pairs (bf16.hpp), the weights packed as pairs
/// ((q * k*k + tap) * out_c_pad + o) * 2 + h = weight(o, 2q + h, tap), 0 past in_c; a broadcast
/// pair of inputs then feeds two input channels per multiply-add.
struct DirectConvBf16 {
  using Storage = bf16;
  static constexpr int lanes = 16, vectors = DirectConv<float>::vectors;
  static constexpr int block = DirectConv<float>::block;
  static_assert(block == lanes * vectors);
  const DirectConv<float>& s;

  Eigen::Index pairs() const { return pair_planes(s.in_c); }
  Eigen::Index packed_size() const { return pairs() * s.k * s.k * s.out_c_pad * 2; }
  Eigen::Index padded_size() const { return pairs() * s.plane() * 2; }
  void pack_weights(const float* weight, bf16* packed) const {
    pack_weight_block(weight, 0, s.out_c_pad, packed);
  }
  /// The output channels [c_lo, c_hi) alone (whole register blocks; c_hi clipped to out_c):
  /// DirectConv's fp32 packing (its fast transpose), then each two input channels' rows of a
  /// tap interleaved.
  void pack_weight_block(const float* weight, int c_lo, int c_hi, bf16* packed) const {
    float* wide = scratch<buffer::PackedWeights, float>(s.packed_size());
    s.pack_weight_block(weight, c_lo, c_hi, wide);
    const int kk = s.k * s.k;
    const Eigen::Index row = s.out_c_pad;
    for (int q = 0; q < pairs(); ++q)
      for (int t = 0; t < kk; ++t) {
        const float* even = wide + (Eigen::Index{2 * q} * kk + t) * row + c_lo;
        const bool odd = 2 * q + 1 < s.in_c;
        interleave(even, odd ? even + Eigen::Index{kk} * row : nullptr, c_hi - c_lo,
                   odd ? c_hi - c_lo : 0, packed + ((Eigen::Index{q} * kk + t) * row + c_lo) * 2);
      }
  }
  /// The image zero-bordered as DirectConv::pad_image does, then in channel pairs.
  void pad_image(const float* image, bf16* xp) const {
    float* wide = scratch<buffer::PaddedImage, float>(s.padded_size());
    s.pad_image(image, wide);
    interleave_pairs(wide, s.in_c, s.plane(), xp);
  }
  const float* pad_bias(const float* bias) const { return s.pad_bias(bias); }

  /// As DirectConv::run (not along rows).
  void run(const bf16* xp, const bf16* packed, const float* bias, float* out, int y0, int y1,
           int c_lo = 0, int c_hi = -1) const {
    if (y1 < 0) y1 = s.out_h;
    if (c_hi < 0) c_hi = s.out_c_pad;
    with_constant<1, DirectConv<float>::max_seg>(s.seg, [&](auto r) {
      run_segments<decltype(r)::value>(xp, packed, bias, out, y0, y1, c_lo, c_hi);
    });
  }

 private:
  // DirectConv::run_segments over channel pairs: per tap two packets of 16 output channels x 2
  // input channels, each multiplied by R broadcast pairs of inputs.
  template <int R>
  void run_segments(const bf16* xp, const bf16* packed, const float* bias, float* out, int y0,
                    int y1, int c_lo, int c_hi) const {
    const Eigen::Index area = Eigen::Index{s.out_h} * s.out_w, plane = s.plane();
    const Eigen::Index row_step = Eigen::Index{s.wp} * 2, tap_step = Eigen::Index{s.out_c_pad} * 2;
    const int k = s.k;
    alignas(64) float tile[R * block];
    for (int cb = c_lo; cb < c_hi; cb += block)
      for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < s.wide_w; x0 += R) {
          __m512 acc[R][vectors];
          for (int v = 0; v < vectors; ++v) {
            const __m512 b = bias ? _mm512_loadu_ps(bias + cb + v * lanes) : _mm512_setzero_ps();
            for (int r = 0; r < R; ++r) acc[r][v] = b;
          }
          const bf16* wr = packed + Eigen::Index{cb} * 2;
          for (Eigen::Index q = 0; q < pairs(); ++q) {
            const bf16* xr = xp + (q * plane + Eigen::Index{y} * s.wp + x0) * 2;
            for (int ki = 0; ki < k; ++ki, xr += row_step)
              for (int kj = 0; kj < k; ++kj, wr += tap_step) {
                __m512bh wv[vectors];
                for (int v = 0; v < vectors; ++v)
                  wv[v] = reinterpret_cast<__m512bh>(_mm512_loadu_si512(wr + v * lanes * 2));
                for (int r = 0; r < R; ++r) {
                  std::int32_t pair;
                  std::memcpy(&pair, xr + 2 * (kj + r), sizeof pair);
                  const __m512bh xb = reinterpret_cast<__m512bh>(_mm512_set1_epi32(pair));
                  for (int v = 0; v < vectors; ++v)
                    acc[r][v] = _mm512_dpbf16_ps(acc[r][v], wv[v], xb);
                }
              }
          }
          for (int r = 0; r < R; ++r)
            for (int v = 0; v < vectors; ++v)
              _mm512_store_ps(tile + r * block + v * lanes, acc[r][v]);
          const int valid = std::min(R, s.out_w - x0);
          const int channels = std::min(block, s.out_c - cb);
          for (int o = 0; o < channels; ++o) {
            float* row = out + (cb + o) * area + Eigen::Index{y} * s.out_w + x0;
            for (int r = 0; r < valid; ++r) row[r] = tile[r * block + o];
          }
        }
  }
};

#endif

}  // namespace lookaround::nn::kernels
