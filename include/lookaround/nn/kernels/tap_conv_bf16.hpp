// TapShapeBf16: the tap passes of tap_conv.hpp with bf16 operands and fp32 sums (vdpbf16ps),
// on inputs and weights in channel pairs (bf16.hpp): twice the multiply-adds per instruction.
#pragma once

#include "lookaround/nn/kernels/bf16.hpp"
#include "lookaround/nn/kernels/tap_conv.hpp"

#if LOOKAROUND_BF16_KERNELS

namespace lookaround::nn::kernels {

/// The same passes as TapShape<float>::run, over the same shape, with xp in channel pairs
/// (interleave_pairs of the padded fp32 input) and weights packed by pack() below.
class TapShapeBf16 {
 public:
  static constexpr int lanes = 16, vectors = TapShape<float>::vectors;
  static constexpr int block = lanes * vectors;
  static_assert(block == TapShape<float>::block);

  explicit TapShapeBf16(const TapShape<float>& shape) : s_(shape) {}

  Eigen::Index pairs() const { return pair_planes(s_.in_c); }
  Eigen::Index packed_size(const TapPass& p) const { return pairs() * p.taps() * s_.out_c_pad * 2; }
  Eigen::Index padded_size() const { return pairs() * s_.plane() * 2; }

  /// packed[((q * taps + t) * out_c_pad + o) * 2 + k] = weight(2q + k, o, tap t), rounded.
  template <class Weight>
  void pack(const TapPass& p, Weight&& weight, bf16* packed) const {
    const int taps = p.taps();
    std::fill(packed, packed + packed_size(p), bf16(0));
    for (int c = 0; c < s_.in_c; ++c)
      for (int t = 0; t < taps; ++t)
        for (int o = 0; o < s_.out_c; ++o)
          packed[((Eigen::Index{c / 2} * taps + t) * s_.out_c_pad + o) * 2 + c % 2] =
              to_bf16(weight(c, o, p.weight_tap[t]));
  }

  /// As TapShape<float>::accumulate_weight_grad, the sum over outputs taken two columns at a
  /// time: xs_j = xs + j * (in_c * plane() * 2) are padded inputs as interleave_steps(plane,
  /// step) made them, and dyt_j = dyt + j * rows * pair_columns(cols) * out_c_pad output
  /// gradients, channels-last, each channel's values of columns 2b and 2b + 1 side by side
  /// (rows of pair_columns(cols)).
  void accumulate_weight_grad(int k, int step, int rows, int cols, const bf16* xs, const bf16* dyt,
                              int n, int cb, int c_lo, int c_hi, float* dwt, bool overwrite) const {
    const GradArgs a{rows, cols, step, n, xs, dyt, dwt, overwrite};
    with_constant<1, TapShape<float>::max_kernel>(k, [&](auto kernel) {
      for (int c = c_lo; c < c_hi; ++c) weight_grad<decltype(kernel)::value>(a, cb, c);
    });
  }

  /// As TapShape<float>::run.
  void run(const TapPass& p, const bf16* xp, const bf16* packed, const float* bias, float* out,
           float slope = 1.0f, int only_block = -1) const {
    if (p.step == 1) return run_step<1>(p, xp, packed, bias, out, slope, only_block);
    if (p.step == 2) return run_step<2>(p, xp, packed, bias, out, slope, only_block);
    run_segments<1, 0>(p, xp, packed, bias, out, slope, only_block);
  }

 private:
  template <int Step>
  void run_step(const TapPass& p, const bf16* xp, const bf16* packed, const float* bias, float* out,
                float slope, int only_block) const {
    with_constant<1, TapPass::max_seg>(p.seg, [&](auto r) {
      constexpr int R = decltype(r)::value;
      if constexpr (2 * R <= TapPass::max_seg)
        if (p.tile_rows == 2)
          return run_segments<R, Step, 2>(p, xp, packed, bias, out, slope, only_block);
      run_segments<R, Step>(p, xp, packed, bias, out, slope, only_block);
    });
  }

  static __m512i load_pair(const bf16* p) {  // one channel pair, to every 32-bit lane
    std::int32_t v;
    std::memcpy(&v, p, sizeof v);
    return _mm512_set1_epi32(v);
  }

  /// The loop of TapShape<float>::run_segments, over channel pairs: chunks of pairs keep their
  /// packed weights in L1, earlier chunks' sums wait in fp32.
  template <int R, int Step, int Rows = 1>
  void run_segments(const TapPass& p, const bf16* xp, const bf16* packed, const float* bias,
                    float* out, float slope, int only_block) const {
    constexpr int N = Rows * R;  // outputs per register block
    const int step = Step > 0 ? Step : p.step, taps = p.taps();
    const int* offsets = p.offsets.data();
    const Eigen::Index plane = s_.plane(), out_plane = Eigen::Index{s_.out_h} * s_.out_w;
    const Eigen::Index row_step = Eigen::Index{step} * s_.wp * 2;  // bf16s between a block's rows
    const int n_pairs = static_cast<int>(pairs()), pad_c = s_.out_c_pad;
    const int seg = Step > 0 ? R : 1, wide = Step > 0 ? p.wide : p.cols;
    const int chunk = std::max(1, chunk_bytes / std::max(1, taps * block * 4));
    float* partial =
        chunk < n_pairs
            ? scratch<buffer::TapPartialSums, float>(Eigen::Index{p.rows} * wide * block)
            : nullptr;
    alignas(64) float tile[N * block];
    const int cb_lo = only_block < 0 ? 0 : only_block * block;
    const int cb_hi = only_block < 0 ? pad_c : cb_lo + block;
    for (int cb = cb_lo; cb < cb_hi; cb += block)
      for (int q0 = 0; q0 < n_pairs; q0 += chunk) {
        const int q1 = std::min(n_pairs, q0 + chunk);
        for (int a = 0; a < p.rows; a += Rows)
          for (int x0 = 0; x0 < wide; x0 += seg) {
            float* sums = partial ? partial + (Eigen::Index{a} * wide + x0) * block : nullptr;
            __m512 acc[N][vectors];
            for (int v = 0; v < vectors; ++v) {
              const __m512 b = bias ? _mm512_loadu_ps(bias + cb + v * lanes) : _mm512_setzero_ps();
              for (int r = 0; r < N; ++r)
                acc[r][v] = q0 > 0 ? _mm512_loadu_ps(sums + r * block + v * lanes) : b;
            }
            const bf16* wr = packed + (Eigen::Index{q0} * taps * pad_c + cb) * 2;
            const bf16* base = xp + (q0 * plane + Eigen::Index{a} * step * s_.wp + x0 * step) * 2;
            for (int q = q0; q < q1; ++q, base += plane * 2)
              for (int t = 0; t < taps; ++t, wr += pad_c * 2) {
                const bf16* xr = base + Eigen::Index{offsets[t]} * 2;
                __m512bh wv[vectors];
                for (int v = 0; v < vectors; ++v)
                  wv[v] = reinterpret_cast<__m512bh>(_mm512_loadu_si512(wr + v * lanes * 2));
                for (int g = 0; g < Rows; ++g)
                  for (int r = 0; r < R; ++r) {
                    const __m512bh xb =
                        reinterpret_cast<__m512bh>(load_pair(xr + g * row_step + r * step * 2));
                    for (int v = 0; v < vectors; ++v)
                      acc[g * R + r][v] = _mm512_dpbf16_ps(acc[g * R + r][v], wv[v], xb);
                  }
              }
            float* dst = q1 < n_pairs ? sums : tile;
            for (int r = 0; r < N; ++r)
              for (int v = 0; v < vectors; ++v)
                _mm512_storeu_ps(dst + r * block + v * lanes, acc[r][v]);
            if (q1 < n_pairs) continue;
            TapShape<float>::store_rows<R, Rows>(p, tile, a, x0, std::min(seg, p.cols - x0),
                                                 std::min(block, s_.out_c - cb), s_.out_w,
                                                 out_plane, out + cb * out_plane, slope);
          }
      }
  }
  static constexpr int chunk_bytes = 32 * 1024;

  struct GradArgs {
    int rows, cols, step, n;
    const bf16 *xs, *dyt;
    float* dwt;
    bool overwrite;
  };

  template <int K>
  void weight_grad(const GradArgs& a, int cb, int c) const {
    constexpr int rows = K <= 5 ? 2 : 1;  // as the fp32 kernel: 2 * K * vectors accumulators
    int ki = 0;
    for (; ki + rows <= K; ki += rows) weight_grad_rows<K, rows>(a, cb, c, ki);
    for (; ki < K; ++ki) weight_grad_rows<K, 1>(a, cb, c, ki);
  }

  template <int K, int G>
  void weight_grad_rows(const GradArgs& a, int cb, int c, int ki0) const {
    __m512 acc[G][K][vectors];
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j)
        for (int v = 0; v < vectors; ++v) acc[g][j][v] = _mm512_setzero_ps();
    const int pad_c = s_.out_c_pad, pairs = pair_columns(a.cols) / 2;
    const Eigen::Index input_size = s_.padded_size() * 2;
    const Eigen::Index grad_size = Eigen::Index{a.rows} * pairs * pad_c * 2;
    for (int sample = 0; sample < a.n; ++sample)
      for (int y = 0; y < a.rows; ++y) {
        const bf16* xr = a.xs + sample * input_size +
                         (c * s_.plane() + (Eigen::Index{y} * a.step + ki0) * s_.wp) * 2;
        const bf16* d = a.dyt + sample * grad_size + (Eigen::Index{y} * pairs * pad_c + cb) * 2;
        for (int x = 0; x < pairs; ++x, d += pad_c * 2, xr += 2 * a.step * 2) {
          __m512bh dv[vectors];
          for (int v = 0; v < vectors; ++v)
            dv[v] = reinterpret_cast<__m512bh>(_mm512_loadu_si512(d + v * lanes * 2));
          for (int g = 0; g < G; ++g)
            for (int j = 0; j < K; ++j) {
              const __m512bh xb = reinterpret_cast<__m512bh>(load_pair(xr + (g * s_.wp + j) * 2));
              for (int v = 0; v < vectors; ++v)
                acc[g][j][v] = _mm512_dpbf16_ps(acc[g][j][v], dv[v], xb);
            }
        }
      }
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < K; ++j) {
        float* dst = a.dwt + ((Eigen::Index{c} * K + ki0 + g) * K + j) * pad_c + cb;
        for (int v = 0; v < vectors; ++v) {
          float* q = dst + v * lanes;
          const __m512 old = a.overwrite ? _mm512_setzero_ps() : _mm512_loadu_ps(q);
          _mm512_storeu_ps(q, _mm512_add_ps(old, acc[g][j][v]));
        }
      }
  }

  const TapShape<float>& s_;
};

}  // namespace lookaround::nn::kernels

#endif
