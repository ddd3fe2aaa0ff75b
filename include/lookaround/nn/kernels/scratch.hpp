// Named scratch memory of the kernels: grow-only per-thread buffers, one per (tag, scalar), so
// that steady-state passes allocate nothing and no two uses share a buffer by accident.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace lookaround::nn::kernels {

/// The calling thread's buffer named by Tag, holding at least n values afterwards (contents
/// unspecified). A buffer stays valid until the next call with the same tag on the same
/// thread, so a kernel gives each value it keeps alive at once its own tag.
///
/// Buffers start on Eigen's largest packet alignment: Eigen's reductions over a Map peel to the
/// first aligned packet, so on malloc's 16-byte addresses a sum's rounding would depend on
/// where the buffer happened to land, and two processes (MPI ranks) would differ in the last bit.
template <class Tag, class S>
S* scratch(Eigen::Index n) {
  thread_local std::vector<S, Eigen::aligned_allocator<S>> buffer;
  if (buffer.size() < static_cast<std::size_t>(n)) buffer.resize(static_cast<std::size_t>(n));
  return buffer.data();
}

/// The tags: what each buffer holds.
namespace buffer {
struct Columns {};                 ///< a column matrix (im2col of a group of samples)
struct GroupedGrid {};             ///< grid-side blocks of a group of samples, side by side
struct GroupedProduct {};          ///< a GEMM's product before it is scattered to samples
struct GradientPartials {};        ///< per-chunk partial parameter gradients
struct PackedWeights {};           ///< weights packed in register blocks (shared by the workers)
struct PaddedBias {};              ///< a bias padded to whole register blocks
struct PaddedImage {};             ///< an image copied into a zero border
struct PaddedGradient {};          ///< an output gradient copied into a zero border
struct ChannelsLastGradient {};    ///< an output gradient transposed to channels-last
struct ChannelsLastInput {};       ///< a layer's input transposed to channels-last
struct WeightGradPartials {};      ///< per-item partial weight gradients of the direct kernels
struct ChannelsLastWeightGrad {};  ///< a weight gradient, channels-last, before it is put in place
struct WeightGradTile {};          ///< a few taps of ChannelsLastWeightGrad, back in place
struct BiasGradPartials {};        ///< per-item partial bias gradients of the direct kernels
struct TapPartialSums {};          ///< a tap pass's sums over earlier chunks of input channels
struct MaskedGradient {};          ///< an output gradient times an activation's derivative
struct PoolPhases {};              ///< a plane's columns split by phase (column mod stride)
struct PackedWeightsBf16 {};       ///< weights packed in channel pairs of bf16
struct PaddedImageBf16 {};         ///< a zero-bordered image in channel pairs of bf16
struct PaddedGradientBf16 {};      ///< a zero-bordered output gradient in channel pairs of bf16
struct PaddedGradientSteps {};     ///< a padded output gradient in bf16 pairs one stride apart
struct ChannelsLastInputBf16 {};   ///< a layer's input, channels-last, in bf16 pairs of columns
struct PoolRow {};                 ///< one row of window sums or spread gradients
}  // namespace buffer

}  // namespace lookaround::nn::kernels
