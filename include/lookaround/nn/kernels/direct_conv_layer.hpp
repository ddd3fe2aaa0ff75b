// DirectConvLayer: Conv2d's forward and input gradient on the direct kernels (direct_conv.hpp),
// split over the worker threads by sample, or at small batches by rows or output-channel blocks;
// the forward also in bf16 (direct_conv_bf16.hpp).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <type_traits>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/direct_conv.hpp"
#include "lookaround/nn/kernels/direct_conv_bf16.hpp"
#include "lookaround/nn/kernels/scratch.hpp"

namespace lookaround::nn::kernels {

/// Conv2d on the direct kernels: `forward` the layer's convolution, `backward` its input
/// gradient (the output gradient convolved with the flipped, transposed weights at padding
/// kernel - 1 - padding). Weights as Conv2d stores them, (out_c, in_c*k*k) row-major.
template <class S>
struct DirectConvLayer {
  DirectConv<S> forward, backward;

  DirectConvLayer() = default;
  DirectConvLayer(int in_c, int out_c, int k, int pad, int h, int w)
      : forward(in_c, out_c, k, pad, h, w),
        backward(out_c, in_c, k, k - 1 - pad, forward.out_h, forward.out_w) {}

  /// WRITES y_b = weight * x_b + bias for each of `batch` samples, in fp32 or (float layers
  /// not along rows; emulated where the CPU has no AVX512_BF16) bf16 operands with fp32 sums.
  void run_forward(const S* weight, const S* bias, const S* x, Eigen::Index batch, S* y,
                   Precision precision = Precision::fp32, bool emulate = !bf16_hardware()) const {
    if constexpr (std::is_same_v<S, float>) {
      if (precision == Precision::bf16 && !forward.along_rows) {
#if LOOKAROUND_BF16_KERNELS
        if (!emulate) return run_forward_on(DirectConvBf16{forward}, weight, bias, x, batch, y);
#endif
        return run_forward_on(RoundedDirectConv{forward}, weight, bias, x, batch, y);
      }
    }
    (void)emulate;
    run_forward_on(forward, weight, bias, x, batch, y);
  }

  /// From the output gradient dy of `batch` samples and their inputs x: ACCUMULATES the weight
  /// and bias gradients into dw and db and WRITES the input gradient dx, each skipped when null.
  /// Gradients are summed per item of consecutive samples, whichever thread runs it, and the
  /// items added in order: results do not depend on the thread count at all.
  void run_backward(const S* weight, const S* x, const S* dy, Eigen::Index batch, S* dw, S* db,
                    S* dx) const {
    const Eigen::Index n_pix = Eigen::Index{forward.out_h} * forward.out_w;
    const Eigen::Index taps = forward.taps(), co = forward.out_c, pad_c = forward.out_c_pad;
    const Eigen::Index in_stride = Eigen::Index{forward.in_c} * forward.h * forward.w;
    const Eigen::Index out_stride = co * n_pix, packed = forward.packed_size();
    using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
    S* flipped = nullptr;
    if (dx) {
      flipped = scratch<buffer::PackedWeights, S>(backward.packed_size());
      backward.pack_flipped(weight, flipped);
    }
    const int items = static_cast<int>(std::min<Eigen::Index>(batch, max_items));
    S* dwt = dw ? scratch<buffer::WeightGradPartials, S>(items * packed) : nullptr;
    S* dbt = db ? scratch<buffer::BiasGradPartials, S>(items * co) : nullptr;
    if (dwt) std::fill(dwt, dwt + items * packed, S(0));
    if (dbt) std::fill(dbt, dbt + items * co, S(0));
    for_each_item(items, [&](int item) {
      const Eigen::Index lo = batch * item / items, hi = batch * (item + 1) / items;
      for (Eigen::Index b = lo; b < hi; ++b) {
        const S* g = dy + b * out_stride;
        if (dwt) {
          S* xp = scratch<buffer::PaddedImage, S>(forward.padded_size());
          S* dyt = scratch<buffer::ChannelsLastGradient, S>(n_pix * pad_c);
          forward.pad_image(x + b * in_stride, xp);
          forward.to_channels_last(g, dyt);
          forward.accumulate_weight_grad(xp, dyt, dwt + item * packed);
        }
        if (dx) {
          S* gp = scratch<buffer::PaddedGradient, S>(backward.padded_size());
          backward.pad_image(g, gp);
          backward.run(gp, flipped, nullptr, dx + b * in_stride);
        }
        if (dbt)
          for (Eigen::Index o = 0; o < co; ++o)
            dbt[item * co + o] += Eigen::Map<const Vec>(g + o * n_pix, n_pix).sum();
      }
    });
    for (int item = 1; item < items; ++item) {
      if (dwt) Eigen::Map<Vec>(dwt, packed) += Eigen::Map<const Vec>(dwt + item * packed, packed);
      if (dbt) Eigen::Map<Vec>(dbt, co) += Eigen::Map<const Vec>(dbt + item * co, co);
    }
    if (dwt)
      for (Eigen::Index o = 0; o < co; ++o)
        for (Eigen::Index t = 0; t < taps; ++t) dw[o * taps + t] += dwt[t * pad_c + o];
    if (dbt)
      for (Eigen::Index o = 0; o < co; ++o) db[o] += dbt[o];
  }

 private:
  Eigen::Index sample_in() const {
    return Eigen::Index{forward.in_c} * forward.h * forward.w;
  }
  Eigen::Index sample_out() const {
    return Eigen::Index{forward.out_c} * forward.out_h * forward.out_w;
  }

  // The splits over the threads, on the kernel K (DirectConv, or a bf16 one of
  // direct_conv_bf16.hpp), whose packing, padding and run replace DirectConv's.
  template <class K>
  void run_forward_on(const K& kernel, const S* weight, const S* bias, const S* x,
                      Eigen::Index batch, S* y) const {
    using T = typename K::Storage;
    const Eigen::Index in_stride = sample_in(), out_stride = sample_out();
    const int threads = thread_count(), out_h = forward.out_h;
    if (batch < 2 * threads && threads > 1 && !forward.along_rows &&
        forward.channel_blocks() >= threads)
      return run_by_channel_blocks(kernel, weight, bias, x, batch, y);
    // Too few samples to share (the act path's batch of 1): their rows are split instead.
    const int parts = batch >= 2 * threads
                          ? 1
                          : std::min(out_h, static_cast<int>((8 * threads + batch - 1) / batch));
    const int items = static_cast<int>(batch) * parts;
    // Samples: taken one at a time from a shared counter, so that a descheduled thread delays
    // the pass by one sample. Rows of a small batch: contiguous runs per thread, since at the
    // act path's 16 row items every take of the counter was a cache-line trip between the
    // cores (0.3-0.6 us here), which cost more than a stalled thread's share (5 % of the
    // glimpse in the host's slow phase).
    const bool contiguous = parts > 1;
    std::atomic<int> next{0};
    parallel_for(0, threads, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      // Each thread packs its own copy: a buffer one core writes and the other reads moves
      // between their caches on every call, which costs more than packing twice.
      T* packed = scratch<buffer::PackedWeights, T>(kernel.packed_size());
      kernel.pack_weights(weight, packed);
      const S* padded_bias = kernel.pad_bias(bias);
      T* xp = scratch<buffer::PaddedImage, T>(kernel.padded_size());
      Eigen::Index padded = -1;  // the sample xp holds
      const auto run_item = [&](int item) {
        const int b = item / parts, part = item % parts;
        if (b != padded) kernel.pad_image(x + b * in_stride, xp);
        padded = b;
        kernel.run(xp, packed, padded_bias, y + b * out_stride, out_h * part / parts,
                   out_h * (part + 1) / parts);
      };
      if (contiguous)  // [lo, hi) of the threads: all of them when called serially (nested)
        for (auto item = items * lo / threads; item < items * hi / threads; ++item)
          run_item(static_cast<int>(item));
      else
        for (int item = next++; item < items; item = next++) run_item(item);
    });
  }

  // Too few samples to share, and enough output channels (SENSE's last convolution, 64 of
  // them, at the act path's batch of 1): each thread takes a contiguous run of (channel block,
  // sample) items and packs only its blocks' weights. Split by rows instead, 7 rows went 4 / 3
  // and each thread packed every weight.
  template <class K>
  void run_by_channel_blocks(const K& kernel, const S* weight, const S* bias, const S* x,
                             Eigen::Index batch, S* y) const {
    using T = typename K::Storage;
    const Eigen::Index in_stride = sample_in(), out_stride = sample_out();
    constexpr int block = DirectConv<S>::block;
    const Eigen::Index items = batch * forward.channel_blocks();
    parallel_for(0, items, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      T* packed = scratch<buffer::PackedWeights, T>(kernel.packed_size());
      const S* padded_bias = kernel.pad_bias(bias);
      T* xp = scratch<buffer::PaddedImage, T>(kernel.padded_size());
      Eigen::Index packed_block = -1, padded = -1;  // what packed and xp hold
      for (std::ptrdiff_t item = lo; item < hi; ++item) {
        const Eigen::Index cb = item / batch, b = item % batch;  // block-major: few packs
        const int c_lo = static_cast<int>(cb) * block;
        if (cb != packed_block) kernel.pack_weight_block(weight, c_lo, c_lo + block, packed);
        packed_block = cb;
        if (b != padded) kernel.pad_image(x + b * in_stride, xp);
        padded = b;
        kernel.run(xp, packed, padded_bias, y + b * out_stride, 0, forward.out_h, c_lo,
                   c_lo + block);
      }
    });
  }

  // Items of the backward pass: enough for one stalled thread to cost little, few enough that
  // their partial gradients stay cache-sized.
  static constexpr Eigen::Index max_items = 8;
};

}  // namespace lookaround::nn::kernels
