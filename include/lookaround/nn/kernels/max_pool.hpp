// Max pooling of one plane and its gradient: AVX-512 for float at strides 1 and 2 (SENSE's
// pool1), a portable path that splits columns by phase elsewhere.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "lookaround/nn/kernels/pool_shape.hpp"
#include "lookaround/nn/kernels/scratch.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace lookaround::nn::kernels {

namespace max_pool_detail {

/// best[ox] = v[ox] where v[ox] > best[ox] or is NaN (PyTorch's rule: the first maximum wins,
/// NaN wins), recording the input position first + ox * stride.
template <bool Track, class S>
void take_max(const S* v, S* best, std::int32_t* best_at, int first, int n, int stride) {
  for (int ox = 0; ox < n; ++ox) {
    const S value = v[ox];
    const bool take = (value > best[ox]) | (value != value);
    best[ox] = take ? value : best[ox];
    if constexpr (Track) best_at[ox] = take ? first + ox * stride : best_at[ox];
  }
}

/// Portable: the plane's columns split by phase (column mod stride), so that the inputs a
/// window tap sees across a row of outputs are contiguous and the loop over outputs vectorises.
template <class S>
void plane_by_phases(const PoolShape& p, const S* in, S* out, std::int32_t* at) {
  const int stride = p.stride, phase_w = (p.in_w + stride - 1) / stride;
  S* phases = scratch<buffer::PoolPhases, S>(Eigen::Index{stride} * p.in_h * phase_w);
  for (int r = 0; r < stride; ++r)
    for (int i = 0; i < p.in_h; ++i) {
      S* dst = phases + (Eigen::Index{r} * p.in_h + i) * phase_w;
      const S* src = in + Eigen::Index{i} * p.in_w + r;
      for (int q = 0, n = (p.in_w - r + stride - 1) / stride; q < n; ++q) dst[q] = src[q * stride];
    }
  for (int oy = 0; oy < p.out_h; ++oy) {
    S* best = out + Eigen::Index{oy} * p.out_w;
    std::int32_t* best_at = at ? at + Eigen::Index{oy} * p.out_w : nullptr;
    std::fill(best, best + p.out_w, -std::numeric_limits<S>::infinity());
    if (best_at)
      for (int ox = 0; ox < p.out_w; ++ox) best_at[ox] = oy * stride * p.in_w + ox * stride;
    // Window taps in row-major order, so ties resolve as in PyTorch.
    for (int i = oy * stride; i < oy * stride + p.kernel; ++i)
      for (int j = 0; j < p.kernel; ++j) {
        const S* v = phases + (Eigen::Index{j % stride} * p.in_h + i) * phase_w + j / stride;
        if (best_at)
          take_max<true>(v, best, best_at, i * p.in_w + j, p.out_w, stride);
        else
          take_max<false>(v, best, nullptr, 0, p.out_w, stride);
      }
  }
}

#if defined(__AVX512F__)
/// AVX-512, float, stride 1 or 2: sixteen outputs of a row per register. A tap's inputs for
/// them are the even elements of 32 consecutive ones at stride 2, picked by one permute.
template <int Stride>
void plane_avx512(const PoolShape& p, const float* in, float* out, std::int32_t* at) {
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i offsets = _mm512_mullo_epi32(lane, _mm512_set1_epi32(Stride));
  for (int oy = 0; oy < p.out_h; ++oy)
    for (int ox0 = 0; ox0 < p.out_w; ox0 += 16) {
      const int m = std::min(16, p.out_w - ox0);
      const auto keep = static_cast<__mmask16>((1u << m) - 1u);
      const int span = Stride * (m - 1) + 1;  // inputs a tap reads for these outputs
      const auto lo_mask = static_cast<__mmask16>(span >= 16 ? 0xffffu : (1u << span) - 1u);
      const auto hi_mask = static_cast<__mmask16>(span > 16 ? (1u << (span - 16)) - 1u : 0u);
      __m512 best = _mm512_set1_ps(-std::numeric_limits<float>::infinity());
      __m512i best_at =
          _mm512_add_epi32(_mm512_set1_epi32(oy * Stride * p.in_w + Stride * ox0), offsets);
      for (int i = oy * Stride; i < oy * Stride + p.kernel; ++i)
        for (int j = 0; j < p.kernel; ++j) {
          const int first = i * p.in_w + Stride * ox0 + j;
          __m512 v;
          if constexpr (Stride == 1) {
            v = _mm512_maskz_loadu_ps(keep, in + first);
          } else {
            const __m512 lo = _mm512_maskz_loadu_ps(lo_mask, in + first);
            const __m512 hi = _mm512_maskz_loadu_ps(hi_mask, in + first + 16);
            v = _mm512_permutex2var_ps(lo, offsets, hi);
          }
          const __mmask16 take =
              _mm512_cmp_ps_mask(v, best, _CMP_GT_OQ) | _mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q);
          best = _mm512_mask_mov_ps(best, take, v);
          if (at)
            best_at = _mm512_mask_mov_epi32(best_at, take,
                                            _mm512_add_epi32(_mm512_set1_epi32(first), offsets));
        }
      const Eigen::Index o = Eigen::Index{oy} * p.out_w + ox0;
      _mm512_mask_storeu_ps(out + o, keep, best);
      if (at) _mm512_mask_storeu_epi32(at + o, keep, best_at);
    }
}
#endif

}  // namespace max_pool_detail

/// Max over each window of one plane (in_h x in_w) into out (out_h x out_w) and, when at is
/// not null, the position within the plane of each maximum. Ties go to the first maximum in
/// the window (row-major), NaN propagates: PyTorch's rule.
template <class S>
void max_pool_plane(const PoolShape& p, const S* in, S* out, std::int32_t* at) {
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<S, float>) {
    if (p.stride == 1) return max_pool_detail::plane_avx512<1>(p, in, out, at);
    if (p.stride == 2) return max_pool_detail::plane_avx512<2>(p, in, out, at);
  }
#endif
  max_pool_detail::plane_by_phases(p, in, out, at);
}

/// The gradient of one plane: WRITES d (in_h x in_w) = each output gradient routed to the
/// position of its maximum.
template <class S>
void max_pool_plane_grad(const PoolShape& p, const std::int32_t* at, const S* g, S* d) {
  std::fill(d, d + p.in_area(), S(0));
  for (Eigen::Index k = 0, n = p.out_area(); k < n; ++k) d[at[k]] += g[k];
}

}  // namespace lookaround::nn::kernels
