// LoweredConv: a convolution as im2col + GEMM over groups of samples, batched over the worker
// threads. Conv2d and ConvTranspose2d are each other's adjoint, so both run on its two passes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>

#include "lookaround/core/parallel.hpp"
#include "lookaround/nn/kernels/conv_geometry.hpp"
#include "lookaround/nn/kernels/im2col.hpp"
#include "lookaround/nn/kernels/scratch.hpp"

namespace lookaround::nn::kernels {

template <class S>
using RowMajor = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class S>
using RowMap = Eigen::Map<RowMajor<S>, Eigen::Unaligned, Eigen::OuterStride<>>;
template <class S>
using ConstRowMap = Eigen::Map<const RowMajor<S>, Eigen::Unaligned, Eigen::OuterStride<>>;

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

/// sums[c] += the sum of channel c over n samples of (channels x cols) each.
template <class S>
void add_channel_sums(const S* src, Eigen::Index sample_stride, Eigen::Index n,
                      Eigen::Index channels, Eigen::Index cols, S* sums) {
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index c = 0; c < channels; ++c)
      sums[c] += Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(
                     src + j * sample_stride + c * cols, cols)
                     .sum();
}

/// The image side (channels x height x width of the geometry) and the grid side (grid_c x
/// grid_h x grid_w) of a convolution with weights W (grid_c x channels*k*k, row-major):
/// grid = W im2col(image) and its adjoint image = col2im(W^T grid).
template <class S>
class LoweredConv {
 public:
  LoweredConv() = default;
  LoweredConv(const ConvGeometry& g, int grid_channels)
      : g_(g), grid_c_(grid_channels), group_(group_size(g.rows(), g.cols())) {}

  Eigen::Index image_stride() const { return g_.image_size(); }
  Eigen::Index grid_stride() const { return Eigen::Index{grid_c_} * g_.cols(); }

  /// For each of `batch` images, from its columns: when grid_out is not null WRITES grid_out =
  /// W cols + grid_bias (one value per grid channel; null: none); when dw is not null ACCUMULATES
  /// W's gradient grad cols^T (grad: the grid-side gradient of the same samples) into dw, summed
  /// per chunk of samples and the chunks added in order, so the result depends on the thread count
  /// only.
  void image_side(const S* image, Eigen::Index batch, const S* w, S* grid_out, const S* grid_bias,
                  const S* grad, S* dw) const {
    const Eigen::Index kc = g_.rows(), n_pix = g_.cols(), gc = grid_c_, nw = gc * kc;
    const int parts = thread_count();
    S* partials = dw ? scratch<buffer::GradientPartials, S>(parts * nw) : nullptr;
    if (partials) std::fill(partials, partials + parts * nw, S(0));
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int part) {
      const Eigen::Map<const RowMajor<S>> weight(w, gc, kc);
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group_) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group_, hi - b0));
        const Eigen::Index ld = n * n_pix;
        S* col = scratch<buffer::Columns, S>(kc * ld);
        for (int j = 0; j < n; ++j)
          im2col(image + (b0 + j) * image_stride(), g_, col + j * n_pix, ld);
        const ConstRowMap<S> cols(col, kc, ld, Eigen::OuterStride<>(ld));
        if (partials) {
          const S* g = grad + b0 * grid_stride();
          if (n > 1) {
            S* side = scratch<buffer::GroupedGrid, S>(gc * ld);
            gather(g, grid_stride(), n, gc, n_pix, side);
            g = side;
          }
          Eigen::Map<RowMajor<S>>(partials + part * nw, gc, kc).noalias() +=
              ConstRowMap<S>(g, gc, ld, Eigen::OuterStride<>(ld)) * cols.transpose();
        }
        if (!grid_out) continue;
        S* out = grid_out + b0 * grid_stride();
        if (n == 1) {
          RowMap<S>(out, gc, n_pix, Eigen::OuterStride<>(n_pix)).noalias() = weight * cols;
        } else {
          S* product = scratch<buffer::GroupedProduct, S>(gc * ld);
          RowMap<S>(product, gc, ld, Eigen::OuterStride<>(ld)).noalias() = weight * cols;
          scatter(product, n, gc, n_pix, out, grid_stride());
        }
        if (grid_bias)
          for (int j = 0; j < n; ++j)
            for (Eigen::Index c = 0; c < gc; ++c) {
              S* plane = out + j * grid_stride() + c * n_pix;
              for (Eigen::Index p = 0; p < n_pix; ++p) plane[p] += grid_bias[c];
            }
      }
    });
    if (!partials) return;
    using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
    for (int part = 0; part < parts; ++part)
      Eigen::Map<Vec>(dw, nw) += Eigen::Map<const Vec>(partials + part * nw, nw);
  }

  /// For each of `batch` grids, WRITES its image = col2im(W^T grid) + image_bias (one value
  /// per image channel; null: none).
  void grid_side(const S* grid, Eigen::Index batch, const S* w, const S* image_bias,
                 S* image) const {
    const Eigen::Index area = Eigen::Index{g_.height} * g_.width;
    const Eigen::Index kc = g_.rows(), n_pix = g_.cols(), gc = grid_c_;
    parallel_for(0, batch, [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
      const Eigen::Map<const RowMajor<S>> weight(w, gc, kc);
      for (std::ptrdiff_t b0 = lo; b0 < hi; b0 += group_) {
        const int n = static_cast<int>(std::min<std::ptrdiff_t>(group_, hi - b0));
        const Eigen::Index ld = n * n_pix;
        const S* g = grid + b0 * grid_stride();
        if (n > 1) {
          S* side = scratch<buffer::GroupedGrid, S>(gc * ld);
          gather(g, grid_stride(), n, gc, n_pix, side);
          g = side;
        }
        S* col = scratch<buffer::Columns, S>(kc * ld);
        RowMap<S>(col, kc, ld, Eigen::OuterStride<>(ld)).noalias() =
            weight.transpose() * ConstRowMap<S>(g, gc, ld, Eigen::OuterStride<>(ld));
        for (int j = 0; j < n; ++j) {
          S* out = image + (b0 + j) * image_stride();
          for (int c = 0; c < g_.channels; ++c)
            std::fill(out + c * area, out + (c + 1) * area, image_bias ? image_bias[c] : S(0));
          col2im(col + j * n_pix, ld, g_, out);
        }
      }
    });
  }

 private:
  ConvGeometry g_;
  int grid_c_ = 0, group_ = 1;
};

}  // namespace lookaround::nn::kernels
