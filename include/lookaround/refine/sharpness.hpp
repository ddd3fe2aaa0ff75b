// Measures of a refined viewgrid against its truth: the mean squared error (on [0, 1] values, the
// library's unit; reported x1000) and sharpness, the mean image-gradient magnitude of the picture
// divided by the truth's (1: as sharp as the truth; a blurry reconstruction falls below 1).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround::refine {

/// Mean over views, channels and pixels of sqrt(dx^2 + dy^2), forward differences within each
/// view (view borders are not edges of the scene), values on [0, 1].
template <ViewgridGeometry G>
double mean_gradient(const ViewgridBatch<G, std::uint8_t>& batch, std::size_t item) {
  double sum = 0;
  std::size_t n = 0;
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a)
      for (int c = 0; c < G::channels; ++c)
        for (int y = 0; y + 1 < G::height; ++y)
          for (int x = 0; x + 1 < G::width; ++x) {
            const double v = batch(item, e, a, c, y, x);
            const double dx = (batch(item, e, a, c, y, x + 1) - v) / 255.0;
            const double dy = (batch(item, e, a, c, y + 1, x) - v) / 255.0;
            sum += std::sqrt(dx * dx + dy * dy);
            ++n;
          }
  return n ? sum / static_cast<double>(n) : 0.0;
}

/// Sharpness of `picture`'s item i against `truth`'s item i: their mean gradients' ratio. Throws
/// for a flat truth, where no ratio is defined.
template <ViewgridGeometry G>
double sharpness(const ViewgridBatch<G, std::uint8_t>& picture,
                 const ViewgridBatch<G, std::uint8_t>& truth, std::size_t item) {
  if (item >= picture.size() || item >= truth.size())
    throw std::out_of_range("sharpness: item " + std::to_string(item) + " of " +
                            std::to_string(std::min(picture.size(), truth.size())));
  const double t = mean_gradient(truth, item);
  if (t <= 0) throw std::invalid_argument("sharpness: the truth is flat (no gradient)");
  return mean_gradient(picture, item) / t;
}

/// Mean squared error between two viewgrids on [0, 1] values (x1000 is the library's unit).
template <ViewgridGeometry G>
double viewgrid_mse(const ViewgridBatch<G, std::uint8_t>& a,
                    const ViewgridBatch<G, std::uint8_t>& b, std::size_t item) {
  if (item >= a.size() || item >= b.size())
    throw std::out_of_range("viewgrid_mse: item " + std::to_string(item) + " of " +
                            std::to_string(std::min(a.size(), b.size())));
  const std::uint8_t* p = a.data() + item * G::grid_size;
  const std::uint8_t* q = b.data() + item * G::grid_size;
  double sum = 0;
  for (int k = 0; k < G::grid_size; ++k) {
    const double d = (static_cast<double>(p[k]) - static_cast<double>(q[k])) / 255.0;
    sum += d * d;
  }
  return sum / G::grid_size;
}

}  // namespace lookaround::refine
