// im2col and col2im: between an image and the column matrix of a convolution over it, both
// walking the same (row of the column matrix, grid row) segments.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "lookaround/nn/kernels/conv_geometry.hpp"

namespace lookaround::nn::kernels {

/// Calls segment(col_row, gy, image_offset, xlo, xhi) for every column-matrix row (c, ki, kj)
/// and grid row gy: grid columns gx in [xlo, xhi) read image[image_offset + gx * stride]; the
/// others (and whole grid rows outside the image, flagged by xlo == xhi == -1) fall in the
/// zero padding.
template <class Segment>
void for_each_segment(const ConvGeometry& g, Segment&& segment) {
  const int k = g.kernel, s = g.stride;
  for (int c = 0; c < g.channels; ++c)
    for (int ki = 0; ki < k; ++ki) {
      int ylo, yhi;
      g.valid_range(ki - g.padding, g.height, g.grid_h, ylo, yhi);
      for (int kj = 0; kj < k; ++kj) {
        const Eigen::Index row = (Eigen::Index{c} * k + ki) * k + kj;
        int xlo, xhi;
        g.valid_range(kj - g.padding, g.width, g.grid_w, xlo, xhi);
        for (int gy = 0; gy < g.grid_h; ++gy) {
          if (gy < ylo || gy >= yhi) {
            segment(row, gy, Eigen::Index{0}, -1, -1);
            continue;
          }
          const Eigen::Index at =
              (Eigen::Index{c} * g.height + gy * s - g.padding + ki) * g.width + kj - g.padding;
          segment(row, gy, at, xlo, xhi);
        }
      }
    }
}

/// Writes the column matrix of `image` into `col` (row-major, leading dimension `ld`):
/// col[(c, ki, kj), (gy, gx)] = image[c, gy*s - p + ki, gx*s - p + kj], zero outside the image.
template <class S>
void im2col(const S* image, const ConvGeometry& g, S* col, Eigen::Index ld) {
  const int s = g.stride, w = g.grid_w;
  for_each_segment(g, [&](Eigen::Index row, int gy, Eigen::Index at, int xlo, int xhi) {
    S* out = col + row * ld + Eigen::Index{gy} * w;
    if (xlo < 0) return std::fill(out, out + w, S(0));
    const S* in = image + at;
    std::fill(out, out + xlo, S(0));
    if (s == 1)
      std::copy(in + xlo, in + xhi, out + xlo);
    else
      for (int gx = xlo; gx < xhi; ++gx) out[gx] = in[gx * s];
    std::fill(out + xhi, out + w, S(0));
  });
}

/// The adjoint of im2col: adds every column entry back onto the image position it came from.
template <class S>
void col2im(const S* col, Eigen::Index ld, const ConvGeometry& g, S* image) {
  const int s = g.stride, w = g.grid_w;
  for_each_segment(g, [&](Eigen::Index row, int gy, Eigen::Index at, int xlo, int xhi) {
    const S* in = col + row * ld + Eigen::Index{gy} * w;
    S* out = image + at;
    if (s == 1)
      for (int gx = xlo; gx < xhi; ++gx) out[gx] += in[gx];
    else
      for (int gx = xlo; gx < xhi; ++gx) out[gx * s] += in[gx];
  });
}

}  // namespace lookaround::nn::kernels
