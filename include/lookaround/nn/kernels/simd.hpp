// Simd<S>: the register type the hand-written kernels compute in, chosen at compile time —
// AVX-512 or AVX2+FMA through intrinsics where the compiler targets them, a portable four-lane
// fallback elsewhere.
#pragma once

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

namespace lookaround::nn::kernels {

/// Fused multiply-add on whole registers: lanes values of S, loaded from and stored to
/// unaligned memory. Kernels are written once against this and keep `lanes` of them live.
template <class S>
struct Simd {
  // Portable fallback: four lanes in plain C++, which compilers map onto whatever vector
  // registers the target has (SSE2 on any x86-64).
  static constexpr int lanes = 4;
  struct Reg {
    S v[lanes];
  };
  static Reg load(const S* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static void store(S* p, Reg r) {
    for (int i = 0; i < lanes; ++i) p[i] = r.v[i];
  }
  static Reg broadcast(S x) { return {{x, x, x, x}}; }
  static Reg zero() { return broadcast(S(0)); }
  static Reg add(Reg a, Reg b) {
    for (int i = 0; i < lanes; ++i) a.v[i] += b.v[i];
    return a;
  }
  static Reg fmadd(Reg a, Reg b, Reg c) {  ///< a * b + c
    for (int i = 0; i < lanes; ++i) c.v[i] += a.v[i] * b.v[i];
    return c;
  }
};

#if defined(__AVX512F__)
template <>
struct Simd<float> {
  using Reg = __m512;
  static constexpr int lanes = 16;
  static Reg load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, Reg v) { _mm512_storeu_ps(p, v); }
  static Reg broadcast(float v) { return _mm512_set1_ps(v); }
  static Reg zero() { return _mm512_setzero_ps(); }
  static Reg add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  static Reg fmadd(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }
};
template <>
struct Simd<double> {
  using Reg = __m512d;
  static constexpr int lanes = 8;
  static Reg load(const double* p) { return _mm512_loadu_pd(p); }
  static void store(double* p, Reg v) { _mm512_storeu_pd(p, v); }
  static Reg broadcast(double v) { return _mm512_set1_pd(v); }
  static Reg zero() { return _mm512_setzero_pd(); }
  static Reg add(Reg a, Reg b) { return _mm512_add_pd(a, b); }
  static Reg fmadd(Reg a, Reg b, Reg c) { return _mm512_fmadd_pd(a, b, c); }
};
#elif defined(__AVX2__) && defined(__FMA__)
template <>
struct Simd<float> {
  using Reg = __m256;
  static constexpr int lanes = 8;
  static Reg load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, Reg v) { _mm256_storeu_ps(p, v); }
  static Reg broadcast(float v) { return _mm256_set1_ps(v); }
  static Reg zero() { return _mm256_setzero_ps(); }
  static Reg add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  static Reg fmadd(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
};
template <>
struct Simd<double> {
  using Reg = __m256d;
  static constexpr int lanes = 4;
  static Reg load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, Reg v) { _mm256_storeu_pd(p, v); }
  static Reg broadcast(double v) { return _mm256_set1_pd(v); }
  static Reg zero() { return _mm256_setzero_pd(); }
  static Reg add(Reg a, Reg b) { return _mm256_add_pd(a, b); }
  static Reg fmadd(Reg a, Reg b, Reg c) { return _mm256_fmadd_pd(a, b, c); }
};
#endif

}  // namespace lookaround::nn::kernels
