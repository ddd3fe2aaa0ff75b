// bf16 storage for the kernels: rounding fp32 to bf16 (to nearest even), and the channel-pair
// layout the bf16 tap kernels (tap_conv_bf16.hpp) read their inputs in.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "lookaround/nn/precision.hpp"

#if defined(__AVX512BF16__) && defined(__AVX512BW__)
#include <immintrin.h>
/// 1 where the bf16 kernels (vdpbf16ps) are compiled, 0 where bf16 is emulated in fp32.
#define LOOKAROUND_BF16_KERNELS 1
#else
#define LOOKAROUND_BF16_KERNELS 0
#endif

namespace lookaround::nn::kernels {

/// A bf16 value: the top 16 bits of an fp32.
using bf16 = std::uint16_t;

/// x rounded to the nearest bf16, ties to even; NaN stays NaN (quiet), infinities stay.
inline bf16 to_bf16(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<bf16>((u >> 16) | 0x40u);
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<bf16>(u >> 16);
}
inline float from_bf16(bf16 b) {
  const std::uint32_t u = std::uint32_t{b} << 16;
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}
/// x rounded to bf16 and back: what a bf16 operand contributes to an fp32 product.
inline float round_to_bf16(float x) {
  return from_bf16(to_bf16(x));
}
inline void round_to_bf16(float* v, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) v[i] = round_to_bf16(v[i]);
}

/// Channel pairs: planes (channels x plane values) stored as (channels + 1) / 2 planes of
/// 32-bit pairs, the even channel's value in the low half and the odd one's (0 past the last
/// channel) in the high half. vdpbf16ps multiplies such a pair by a pair of weights and adds
/// both products to one fp32 lane, so a broadcast pair feeds two input channels at once.
inline Eigen::Index pair_planes(int channels) {
  return (channels + 1) / 2;
}

/// WRITES out[2i] = a[i] and out[2i + 1] = i < nb ? b[i] : 0 (b may be null: nb = 0), as bf16,
/// for i < n.
inline void interleave(const float* a, const float* b, Eigen::Index n, Eigen::Index nb, bf16* out) {
  if (!b) nb = 0;
  Eigen::Index i = 0;
#if LOOKAROUND_BF16_KERNELS
  // [a0..a15, b0..b15] as bf16, then interleaved to [a0, b0, a1, b1, ...].
  const __m512i order = _mm512_set_epi16(31, 15, 30, 14, 29, 13, 28, 12, 27, 11, 26, 10, 25, 9, 24,
                                         8, 23, 7, 22, 6, 21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
  const auto mask = [](Eigen::Index left) {
    return left >= 16 ? __mmask16(0xffff) : left <= 0 ? __mmask16(0) : __mmask16((1u << left) - 1);
  };
  for (; i < n; i += 16) {
    const Eigen::Index left = n - i;
    const __m512 e = _mm512_maskz_loadu_ps(mask(left), a + i);
    const __m512 o =
        nb > i ? _mm512_maskz_loadu_ps(mask(std::min(left, nb - i)), b + i) : _mm512_setzero_ps();
    const __m512i both = reinterpret_cast<__m512i>(_mm512_cvtne2ps_pbh(o, e));
    const __mmask32 m2 =
        left >= 16 ? __mmask32(0xffffffffu) : __mmask32((std::uint64_t{1} << (2 * left)) - 1);
    _mm512_mask_storeu_epi16(out + 2 * i, m2, _mm512_permutexvar_epi16(order, both));
  }
#endif
  for (; i < n; ++i) {
    out[2 * i] = to_bf16(a[i]);
    out[2 * i + 1] = i < nb ? to_bf16(b[i]) : bf16(0);
  }
}

/// WRITES dst (pair_planes(channels) * plane * 2 values) from fp32 planes src.
inline void interleave_pairs(const float* src, int channels, Eigen::Index plane, bf16* dst) {
  for (int q = 0; q < pair_planes(channels); ++q) {
    const float* even = src + Eigen::Index{2 * q} * plane;
    interleave(even, even + plane, plane, 2 * q + 1 < channels ? plane : 0,
               dst + Eigen::Index{q} * plane * 2);
  }
}

/// Rows of `columns` outputs padded to whole pairs of columns (the last pair half zero when
/// columns is odd), as the bf16 weight gradient takes them.
inline int pair_columns(int columns) {
  return (columns + 1) / 2 * 2;
}

/// Step pairs: WRITES dst[2i] = src[i] and dst[2i + 1] = src[i + step] (0 past n), as bf16, for
/// i < n: the two values a stride-`step` window reads at neighbouring outputs, so that a
/// reduction over outputs (a weight gradient) takes them two at a time.
inline void interleave_steps(const float* src, Eigen::Index n, int step, bf16* dst) {
  interleave(src, n > step ? src + step : nullptr, n, n - step, dst);
}

}  // namespace lookaround::nn::kernels
