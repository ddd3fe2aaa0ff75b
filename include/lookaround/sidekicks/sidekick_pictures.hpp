// Pictures like the paper's Fig. S1: a viewgrid with its one-view score map before and after
// non-maximum suppression, the coverage "grid of grids", and the cumulative coverage of a
// demonstration. Plain Images (write them with io/png.hpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/io/image.hpp"
#include "lookaround/sidekicks/set_coverage.hpp"

namespace lookaround::sidekicks {

namespace detail {
inline std::uint8_t grey(float v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}
inline Image to_rgb(const Image& img) {
  if (img.channels == 3) return img;
  Image out(img.width, img.height, 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = img.at(x, y, img.channels >= 3 ? c : 0);
  return out;
}
template <ViewgridGeometry G>
void check_size(std::span<const float> values, std::size_t want, const char* what) {
  if (values.size() != want)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(values.size()) +
                                " values, the geometry needs " + std::to_string(want));
}
}  // namespace detail

/// An N x M map of values in [0, 1] (one per view, row-major) as grey cells of `cell` pixels
/// laid out like viewgrid_image: highest elevation at the top, `sep` pixels of white between.
template <ViewgridGeometry G>
Image score_map_image(std::span<const float> values, int cell, int sep = 1) {
  detail::check_size<G>(values, G::views, "score_map_image");
  Image img(G::azimuths * cell + (G::azimuths + 1) * sep,
            G::elevations * cell + (G::elevations + 1) * sep, 3, 255);
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      const int x = sep + a * (cell + sep), y = sep + (G::elevations - 1 - e) * (cell + sep);
      fill_rectangle(img, x, y, x + cell, y + cell,
                     {detail::grey(values[static_cast<std::size_t>(G::view_index(e, a))])});
    }
  return img;
}

/// Fig. S1 top: the viewgrid, its score map, and the map after suppression, one above the
/// other at the same scale (views `scale` times enlarged).
template <ViewgridGeometry G>
Image reward_figure(const ViewgridBatch<G, std::uint8_t>& viewgrids, std::size_t item,
                    std::span<const float> scores, std::span<const float> suppressed,
                    int scale = 2) {
  ViewgridPictureOptions po;
  po.scale = scale;
  const Image grid = detail::to_rgb(viewgrid_image(viewgrids, item, po));
  const Image a = score_map_image<G>(scores, G::width * scale);
  const Image b = score_map_image<G>(suppressed, G::width * scale);
  const int gap = 6;
  Image out(grid.width, grid.height + a.height + b.height + 2 * gap, 3, 255);
  blit(out, grid, 0, 0);
  blit(out, a, 0, grid.height + gap);
  blit(out, b, 0, grid.height + a.height + 2 * gap);
  return out;
}

/// Fig. S1 bottom left: the outer N x M grid is theta_i, each inner N x M grid the coverage of
/// every theta_j given theta_i (bright = high). coverage: V * V values laid out [i][j].
template <ViewgridGeometry G>
Image coverage_figure(std::span<const float> coverage, int cell = 6, int gap = 4) {
  detail::check_size<G>(coverage, static_cast<std::size_t>(G::views) * G::views, "coverage_figure");
  const Image probe = score_map_image<G>(coverage.subspan(0, G::views), cell, 0);
  Image out(G::azimuths * probe.width + (G::azimuths + 1) * gap,
            G::elevations * probe.height + (G::elevations + 1) * gap, 3, 255);
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      const int i = G::view_index(e, a);
      const Image inner = score_map_image<G>(
          coverage.subspan(static_cast<std::size_t>(i) * G::views, G::views), cell, 0);
      const int x = gap + a * (probe.width + gap);
      const int y = gap + (G::elevations - 1 - e) * (probe.height + gap);
      blit(out, inner, x, y);
      // Mark theta_i inside its own inner grid.
      const int cx = x + a * cell, cy = y + (G::elevations - 1 - e) * cell;
      draw_rectangle(out, cx, cy, cx + cell, cy + cell, {220, 30, 30});
    }
  return out;
}

/// Fig. S1 bottom right: the cumulative coverage min(1, sum over the views so far) after each
/// glimpse of a trajectory (absolute view indices), the views so far outlined in red.
template <ViewgridGeometry G>
Image coverage_strip(std::span<const float> coverage, std::span<const int> trajectory,
                     int cell = 16) {
  detail::check_size<G>(coverage, static_cast<std::size_t>(G::views) * G::views, "coverage_strip");
  if (trajectory.empty()) throw std::invalid_argument("coverage_strip: empty trajectory");
  const int sep = 1, gap = 8;
  std::vector<float> sum(G::views, 0.0f), map(G::views);
  const Image probe = score_map_image<G>(map, cell, sep);
  Image out(static_cast<int>(trajectory.size()) * (probe.width + gap) - gap, probe.height, 3, 255);
  for (std::size_t t = 0; t < trajectory.size(); ++t) {
    const int v = trajectory[t];
    if (v < 0 || v >= G::views)
      throw std::out_of_range("coverage_strip: view " + std::to_string(v) + " outside the grid");
    if (std::find(trajectory.begin(), trajectory.begin() + static_cast<std::ptrdiff_t>(t), v) ==
        trajectory.begin() + static_cast<std::ptrdiff_t>(t))
      for (int j = 0; j < G::views; ++j)
        sum[static_cast<std::size_t>(j)] +=
            coverage[static_cast<std::size_t>(v) * G::views + static_cast<std::size_t>(j)];
    for (int j = 0; j < G::views; ++j)
      map[static_cast<std::size_t>(j)] = std::min(1.0f, sum[static_cast<std::size_t>(j)]);
    Image panel = score_map_image<G>(map, cell, sep);
    for (std::size_t s = 0; s <= t; ++s) {
      const int e = trajectory[s] / G::azimuths, a = trajectory[s] % G::azimuths;
      const int x = sep + a * (cell + sep), y = sep + (G::elevations - 1 - e) * (cell + sep);
      draw_rectangle(panel, x, y, x + cell, y + cell, {220, 30, 30}, 2);
    }
    blit(out, panel, static_cast<int>(t) * (probe.width + gap), 0);
  }
  return out;
}

}  // namespace lookaround::sidekicks
