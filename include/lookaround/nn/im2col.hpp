// The lowering shared by Conv2d and ConvTranspose2d: im2col / col2im between an image and a
// column matrix, the GEMMs over groups of samples, and the per-thread scratch they run in.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/tensor.hpp"

namespace lookaround::nn {

/// A convolution seen from its column matrix. The "image" side is the tensor the kernel slides
/// over (Conv2d's input, ConvTranspose2d's output), the "grid" side the tensor with one column
/// per kernel position (Conv2d's output, ConvTranspose2d's input). The column matrix has
/// channels * kernel^2 rows, ordered (c, ki, kj) as PyTorch's weights, and grid_h * grid_w columns.
struct ConvGeometry {
  int channels = 0, height = 0, width = 0;
  int kernel = 1, stride = 1, padding = 0;
  int grid_h = 0, grid_w = 0;

  Eigen::Index rows() const { return Eigen::Index{channels} * kernel * kernel; }
  Eigen::Index cols() const { return Eigen::Index{grid_h} * grid_w; }
  Eigen::Index image_size() const { return Eigen::Index{channels} * height * width; }
  /// The grid positions g in [lo, hi) with 0 <= g * stride + offset < extent.
  void valid_range(int offset, int extent, int count, int& lo, int& hi) const {
    lo = offset >= 0 ? 0 : (-offset + stride - 1) / stride;
    hi = extent - 1 - offset < 0 ? 0 : std::min(count, (extent - 1 - offset) / stride + 1);
    lo = std::min(lo, hi);
  }
};

/// PyTorch's output size of a convolution, floor((in + 2 pad - kernel) / stride) + 1; throws
/// when the kernel does not fit.
inline int conv_output_size(int in, int kernel, int stride, int padding, const std::string& who) {
  if (in < 1 || kernel < 1 || stride < 1 || padding < 0)
    throw std::invalid_argument(who + ": sizes must be positive (input " + std::to_string(in) +
                                ", kernel " + std::to_string(kernel) + ", stride " +
                                std::to_string(stride) + ", padding " + std::to_string(padding) +
                                ")");
  if (in + 2 * padding < kernel)
    throw std::invalid_argument(who + ": kernel " + std::to_string(kernel) +
                                " is larger than the padded input " +
                                std::to_string(in + 2 * padding));
  return (in + 2 * padding - kernel) / stride + 1;
}

/// Writes the column matrix of `image` into `col` (row-major, leading dimension `ld`):
/// col[(c, ki, kj), (gy, gx)] = image[c, gy*s - p + ki, gx*s - p + kj], zero outside the image.
template <class S>
void im2col(const S* image, const ConvGeometry& g, S* col, Eigen::Index ld) {
  const int k = g.kernel, s = g.stride;
  for (int c = 0; c < g.channels; ++c)
    for (int ki = 0; ki < k; ++ki) {
      int ylo, yhi;
      g.valid_range(ki - g.padding, g.height, g.grid_h, ylo, yhi);
      for (int kj = 0; kj < k; ++kj) {
        S* row = col + ((Eigen::Index{c} * k + ki) * k + kj) * ld;
        int xlo, xhi;
        g.valid_range(kj - g.padding, g.width, g.grid_w, xlo, xhi);
        for (int gy = 0; gy < g.grid_h; ++gy) {
          S* out = row + Eigen::Index{gy} * g.grid_w;
          if (gy < ylo || gy >= yhi) {
            std::fill(out, out + g.grid_w, S(0));
            continue;
          }
          const S* in = image + (Eigen::Index{c} * g.height + gy * s - g.padding + ki) * g.width +
                        kj - g.padding;
          std::fill(out, out + xlo, S(0));
          if (s == 1)
            std::copy(in + xlo, in + xhi, out + xlo);
          else
            for (int gx = xlo; gx < xhi; ++gx) out[gx] = in[gx * s];
          std::fill(out + xhi, out + g.grid_w, S(0));
        }
      }
    }
}

/// The adjoint of im2col: adds every column entry back onto the image position it came from.
template <class S>
void col2im(const S* col, Eigen::Index ld, const ConvGeometry& g, S* image) {
  const int k = g.kernel, s = g.stride;
  for (int c = 0; c < g.channels; ++c)
    for (int ki = 0; ki < k; ++ki) {
      int ylo, yhi;
      g.valid_range(ki - g.padding, g.height, g.grid_h, ylo, yhi);
      for (int kj = 0; kj < k; ++kj) {
        const S* row = col + ((Eigen::Index{c} * k + ki) * k + kj) * ld;
        int xlo, xhi;
        g.valid_range(kj - g.padding, g.width, g.grid_w, xlo, xhi);
        for (int gy = ylo; gy < yhi; ++gy) {
          const S* in = row + Eigen::Index{gy} * g.grid_w;
          S* out = image + (Eigen::Index{c} * g.height + gy * s - g.padding + ki) * g.width + kj -
                   g.padding;
          if (s == 1)
            for (int gx = xlo; gx < xhi; ++gx) out[gx] += in[gx];
          else
            for (int gx = xlo; gx < xhi; ++gx) out[gx * s] += in[gx];
        }
      }
    }
}

namespace detail {

template <class S>
using RowMap = Eigen::Map<Tensor<S>, Eigen::Unaligned, Eigen::OuterStride<>>;
template <class S>
using ConstRowMap = Eigen::Map<const Tensor<S>, Eigen::Unaligned, Eigen::OuterStride<>>;

/// Grow-only scratch of the calling thread: slot `slot` holds at least n values afterwards.
/// Buffers persist, so steady-state passes allocate nothing.
template <class S>
S* scratch(int slot, Eigen::Index n) {
  thread_local std::vector<S> buffers[4];
  auto& b = buffers[slot];
  if (b.size() < static_cast<std::size_t>(n)) b.resize(static_cast<std::size_t>(n));
  return b.data();
}

/// Zeroed per-chunk partial gradients of one backward pass (`parts` blocks of n values), owned
/// by the calling thread: chunk k accumulates into block k, then the caller adds the blocks in
/// chunk order, so results are bit-identical for a given thread count.
template <class S>
S* zeroed_partials(int parts, Eigen::Index n) {
  thread_local std::vector<S> buffer;
  const auto size = static_cast<std::size_t>(parts) * static_cast<std::size_t>(n);
  if (buffer.size() < size) buffer.resize(size);
  std::fill(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(size), S(0));
  return buffer.data();
}

/// How many samples one GEMM covers: enough columns for an efficient GEMM while the column
/// buffer of the group stays cache-sized.
inline int group_size(Eigen::Index col_rows, Eigen::Index cols_per_sample) {
  constexpr Eigen::Index budget = 160 * 1024;  // values in the column buffer
  const Eigen::Index by_cache = budget / std::max<Eigen::Index>(1, col_rows * cols_per_sample);
  const Eigen::Index by_width = (512 + cols_per_sample - 1) / cols_per_sample;
  return static_cast<int>(std::max<Eigen::Index>(1, std::min(by_cache, by_width)));
}

/// Copies n samples' (channels x cols) blocks side by side into `dst` (channels x n*cols).
template <class S>
void gather(const S* src, Eigen::Index sample_stride, int n, Eigen::Index channels,
            Eigen::Index cols, S* dst) {
  for (int j = 0; j < n; ++j)
    for (Eigen::Index c = 0; c < channels; ++c)
      std::copy(src + j * sample_stride + c * cols, src + j * sample_stride + (c + 1) * cols,
                dst + c * n * cols + j * cols);
}
/// The inverse of gather.
template <class S>
void scatter(const S* src, int n, Eigen::Index channels, Eigen::Index cols, S* dst,
             Eigen::Index sample_stride) {
  for (int j = 0; j < n; ++j)
    for (Eigen::Index c = 0; c < channels; ++c)
      std::copy(src + c * n * cols + j * cols, src + c * n * cols + (j + 1) * cols,
                dst + j * sample_stride + c * cols);
}

/// Adds the chunks' partial gradients (weight then bias, contiguous) in chunk order.
template <class S>
void reduce_partials(const S* partials, int parts, Parameter<S>& weight, Parameter<S>& bias) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index nw = weight.size(), nb = bias.size();
  for (int k = 0; k < parts; ++k) {
    const S* p = partials + k * (nw + nb);
    if (!weight.frozen) Eigen::Map<Vec>(weight.grad.data(), nw) += Eigen::Map<const Vec>(p, nw);
    if (!bias.frozen) Eigen::Map<Vec>(bias.grad.data(), nb) += Eigen::Map<const Vec>(p + nw, nb);
  }
}

/// Sums each channel of n samples' grid-side blocks (channels x cols each) into `sums`.
template <class S>
void channel_sums(const S* src, Eigen::Index sample_stride, int n, Eigen::Index channels,
                  Eigen::Index cols, S* sums) {
  for (int j = 0; j < n; ++j)
    for (Eigen::Index c = 0; c < channels; ++c)
      sums[c] += Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(
                     src + j * sample_stride + c * cols, cols)
                     .sum();
}

}  // namespace detail
}  // namespace lookaround::nn
