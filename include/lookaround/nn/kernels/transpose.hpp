// transpose: a rows x cols row-major block copied transposed, in 16 x 16 register tiles where
// the CPU has AVX-512 (the act path repacks SENSE's weights on every glimpse).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <type_traits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace lookaround::nn::kernels {

namespace transpose_detail {
// Tiles of 16 keep every load and store a whole cache line; the scalar loop walks one tile.
template <class S>
void tile(const S* src, Eigen::Index lds, S* dst, Eigen::Index ldd, Eigen::Index rows,
          Eigen::Index cols) {
  for (Eigen::Index c = 0; c < cols; ++c)
    for (Eigen::Index r = 0; r < rows; ++r) dst[c * ldd + r] = src[r * lds + c];
}

#if defined(__AVX512F__)
// The masked forms with every lane set: GCC 12 warns that the plain ones' undefined pass-through
// register is used uninitialized (a false -Wuninitialized).
inline __m512 unpacklo(__m512 a, __m512 b) {
  return _mm512_mask_unpacklo_ps(a, 0xffff, a, b);
}
inline __m512 unpackhi(__m512 a, __m512 b) {
  return _mm512_mask_unpackhi_ps(a, 0xffff, a, b);
}
template <int imm>
__m512 shuffle(__m512 a, __m512 b) {
  return _mm512_mask_shuffle_ps(a, 0xffff, a, b, imm);
}
template <int imm>
__m512 shuffle_lanes(__m512 a, __m512 b) {
  return _mm512_mask_shuffle_f32x4(a, 0xffff, a, b, imm);
}

inline void tile16(const float* src, Eigen::Index lds, float* dst, Eigen::Index ldd) {
  __m512 r[16], t[16];
  for (int i = 0; i < 16; ++i) r[i] = _mm512_loadu_ps(src + i * lds);
  // Pairs of rows interleaved, then pairs of pairs, then 128-bit lanes twice.
  for (int i = 0; i < 16; i += 2) {
    t[i] = unpacklo(r[i], r[i + 1]);
    t[i + 1] = unpackhi(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    r[i] = shuffle<_MM_SHUFFLE(1, 0, 1, 0)>(t[i], t[i + 2]);
    r[i + 1] = shuffle<_MM_SHUFFLE(3, 2, 3, 2)>(t[i], t[i + 2]);
    r[i + 2] = shuffle<_MM_SHUFFLE(1, 0, 1, 0)>(t[i + 1], t[i + 3]);
    r[i + 3] = shuffle<_MM_SHUFFLE(3, 2, 3, 2)>(t[i + 1], t[i + 3]);
  }
  for (int i = 0; i < 4; ++i) {
    t[i] = shuffle_lanes<0x88>(r[i], r[i + 4]);
    t[i + 4] = shuffle_lanes<0xdd>(r[i], r[i + 4]);
    t[i + 8] = shuffle_lanes<0x88>(r[i + 8], r[i + 12]);
    t[i + 12] = shuffle_lanes<0xdd>(r[i + 8], r[i + 12]);
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = shuffle_lanes<0x88>(t[i], t[i + 8]);
    r[i + 8] = shuffle_lanes<0xdd>(t[i], t[i + 8]);
  }
  for (int i = 0; i < 16; ++i) _mm512_storeu_ps(dst + i * ldd, r[i]);
}
#endif
}  // namespace transpose_detail

/// dst (cols x rows, leading dimension ldd) = the transpose of src (rows x cols, leading
/// dimension lds); both row-major, not overlapping.
template <class S>
void transpose(const S* src, Eigen::Index rows, Eigen::Index cols, Eigen::Index lds, S* dst,
               Eigen::Index ldd) {
  constexpr Eigen::Index b = 16;
  for (Eigen::Index r0 = 0; r0 < rows; r0 += b)
    for (Eigen::Index c0 = 0; c0 < cols; c0 += b) {
      const S* s = src + r0 * lds + c0;
      S* d = dst + c0 * ldd + r0;
#if defined(__AVX512F__)
      if constexpr (std::is_same_v<S, float>) {
        if (r0 + b <= rows && c0 + b <= cols) {
          transpose_detail::tile16(s, lds, d, ldd);
          continue;
        }
      }
#endif
      transpose_detail::tile(s, lds, d, ldd, std::min(b, rows - r0), std::min(b, cols - c0));
    }
}

}  // namespace lookaround::nn::kernels
