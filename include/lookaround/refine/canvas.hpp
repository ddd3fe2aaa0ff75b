// The refiner's view of a viewgrid: all N x M views stitched into one C x (N H) x (M W) picture
// (the highest elevation on top, azimuths left to right, as viewgrid_image draws it), values
// mapped from 0..255 to [-1, 1] as pix2pix's Tanh output expects.
//
// Why one picture rather than one view at a time: pix2pix's strength is filling in structure from
// context, and neighbouring views (the horizon across azimuths, the floor below) are that context;
// for 32 x 32 views the stitched grid (128 x 256 for SUN360) still costs the same per pixel.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/nn/tensor.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround::refine {

/// Height and width of a stitched viewgrid.
template <ViewgridGeometry G>
constexpr int canvas_height() {
  return G::elevations * G::height;
}
template <ViewgridGeometry G>
constexpr int canvas_width() {
  return G::azimuths * G::width;
}

/// Each viewgrid as one row of C x (N H) x (M W) values in [-1, 1].
template <class S, ViewgridGeometry G>
nn::Tensor<S> to_canvas(const ViewgridBatch<G, std::uint8_t>& batch) {
  constexpr int H = canvas_height<G>(), W = canvas_width<G>();
  nn::Tensor<S> out(static_cast<Eigen::Index>(batch.size()), Eigen::Index{G::channels} * H * W);
  for (std::size_t b = 0; b < batch.size(); ++b)
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a)
        for (int c = 0; c < G::channels; ++c)
          for (int y = 0; y < G::height; ++y)
            for (int x = 0; x < G::width; ++x) {
              const int row = (G::elevations - 1 - e) * G::height + y, col = a * G::width + x;
              out(static_cast<Eigen::Index>(b), (Eigen::Index{c} * H + row) * W + col) =
                  static_cast<S>(batch(b, e, a, c, y, x) / 127.5 - 1.0);
            }
  return out;
}

/// The inverse of to_canvas, rounding and clamping to 0..255. Throws on a wrong width or a
/// non-finite value.
template <ViewgridGeometry G, class S>
ViewgridBatch<G, std::uint8_t> from_canvas(const nn::Tensor<S>& canvas) {
  constexpr int H = canvas_height<G>(), W = canvas_width<G>();
  if (canvas.cols() != Eigen::Index{G::channels} * H * W)
    throw std::invalid_argument("from_canvas: rows of " + std::to_string(canvas.cols()) +
                                " values, the geometry's canvas has " +
                                std::to_string(G::channels * H * W));
  if (!canvas.allFinite()) throw std::invalid_argument("from_canvas: a non-finite value");
  ViewgridBatch<G, std::uint8_t> out(static_cast<std::size_t>(canvas.rows()));
  for (std::size_t b = 0; b < out.size(); ++b)
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a)
        for (int c = 0; c < G::channels; ++c)
          for (int y = 0; y < G::height; ++y)
            for (int x = 0; x < G::width; ++x) {
              const int row = (G::elevations - 1 - e) * G::height + y, col = a * G::width + x;
              const double v = (static_cast<double>(canvas(static_cast<Eigen::Index>(b),
                                                           (Eigen::Index{c} * H + row) * W + col)) +
                                1.0) *
                               127.5;
              out(b, e, a, c, y, x) =
                  static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
            }
  return out;
}

/// The deepest U-Net (at most `max_depth` stride-2 levels) the canvas of G halves into.
template <ViewgridGeometry G>
constexpr int canvas_depth(int max_depth = 5) {
  int d = 0;
  while (d < max_depth && canvas_height<G>() % (2 << d) == 0 && canvas_width<G>() % (2 << d) == 0)
    ++d;
  return d;
}

}  // namespace lookaround::refine
