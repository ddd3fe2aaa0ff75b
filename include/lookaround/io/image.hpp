// Image: an 8-bit interleaved raster (gray, gray+alpha, RGB or RGBA) with small drawing helpers,
// and the picture of a viewgrid as a grid of views. No dependency; io/png.hpp reads and writes it.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

/// Row-major, interleaved pixels: pixel (x, y) channel c is pixels[(y * width + x) * channels + c],
/// row 0 at the top. Equirectangular panoramas are Images too (see scenes/equirectangular.hpp).
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;

  Image() = default;
  Image(int w, int h, int c, std::uint8_t fill = 0) : width(w), height(h), channels(c) {
    if (w < 0 || h < 0 || c < 1 || c > 4)
      throw std::invalid_argument("Image: bad size " + std::to_string(w) + " x " +
                                  std::to_string(h) + " x " + std::to_string(c) +
                                  " (channels must be 1 to 4)");
    pixels.assign(static_cast<std::size_t>(w) * h * c, fill);
  }

  bool empty() const { return width == 0 || height == 0; }
  std::size_t index(int x, int y, int c = 0) const {
    return (static_cast<std::size_t>(y) * width + x) * channels + c;
  }
  std::uint8_t& at(int x, int y, int c = 0) { return pixels[index(x, y, c)]; }
  std::uint8_t at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }

  /// Sets pixel (x, y) to `colour` (one value per channel; a single value for gray fills every
  /// channel). Pixels outside the image are ignored so that shapes may be clipped.
  void set(int x, int y, const std::vector<std::uint8_t>& colour) {
    if (!contains(x, y)) return;
    if (colour.size() != 1 && colour.size() < static_cast<std::size_t>(channels))
      throw std::invalid_argument("Image::set: a colour needs 1 or " + std::to_string(channels) +
                                  " values, got " + std::to_string(colour.size()));
    for (int c = 0; c < channels; ++c)
      at(x, y, c) = colour[colour.size() == 1 ? 0 : static_cast<std::size_t>(c)];
  }
  /// Throws unless the pixel buffer matches width x height x channels.
  void validate(const std::string& what = "Image") const {
    if (pixels.size() != static_cast<std::size_t>(width) * height * channels || channels < 1 ||
        channels > 4)
      throw std::invalid_argument(what + ": " + std::to_string(pixels.size()) +
                                  " bytes do not make " + std::to_string(width) + " x " +
                                  std::to_string(height) + " x " + std::to_string(channels));
  }
};

namespace detail {
inline void check_colour(const Image& img, const std::vector<std::uint8_t>& colour) {
  if (colour.size() != 1 && colour.size() != static_cast<std::size_t>(img.channels))
    throw std::invalid_argument("Image: a colour needs 1 or " + std::to_string(img.channels) +
                                " values, got " + std::to_string(colour.size()));
}
}  // namespace detail

/// Fills the rectangle [x0, x1) x [y0, y1), clipped to the image.
inline void fill_rectangle(Image& img, int x0, int y0, int x1, int y1,
                           const std::vector<std::uint8_t>& colour) {
  detail::check_colour(img, colour);
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) img.set(x, y, colour);
}

/// Draws the outline of [x0, x1) x [y0, y1), `thickness` pixels wide inside it, clipped.
inline void draw_rectangle(Image& img, int x0, int y0, int x1, int y1,
                           const std::vector<std::uint8_t>& colour, int thickness = 1) {
  const int t = std::max(1, std::min(thickness, std::max(1, std::min(x1 - x0, y1 - y0) / 2)));
  fill_rectangle(img, x0, y0, x1, y0 + t, colour);
  fill_rectangle(img, x0, y1 - t, x1, y1, colour);
  fill_rectangle(img, x0, y0, x0 + t, y1, colour);
  fill_rectangle(img, x1 - t, y0, x1, y1, colour);
}

/// Draws a 1-pixel line from (x0, y0) to (x1, y1) (Bresenham), clipped.
inline void draw_line(Image& img, int x0, int y0, int x1, int y1,
                      const std::vector<std::uint8_t>& colour) {
  detail::check_colour(img, colour);
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  for (int err = dx + dy;;) {
    img.set(x0, y0, colour);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

/// Copies `src` into `dst` with its top-left corner at (x, y), clipped. Channel counts must match.
inline void blit(Image& dst, const Image& src, int x, int y) {
  if (src.channels != dst.channels)
    throw std::invalid_argument("blit: " + std::to_string(src.channels) + " channels into " +
                                std::to_string(dst.channels));
  for (int sy = 0; sy < src.height; ++sy)
    for (int sx = 0; sx < src.width; ++sx)
      if (dst.contains(x + sx, y + sy))
        for (int c = 0; c < src.channels; ++c) dst.at(x + sx, y + sy, c) = src.at(sx, sy, c);
}

/// Each pixel repeated `factor` times in both directions (for enlarging small views).
inline Image upscale(const Image& src, int factor) {
  if (factor < 1) throw std::invalid_argument("upscale: factor must be >= 1");
  Image out(src.width * factor, src.height * factor, src.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < src.channels; ++c) out.at(x, y, c) = src.at(x / factor, y / factor, c);
  return out;
}

/// One luminance channel (ITU-R BT.601 weights) from an RGB or RGBA image; gray stays gray.
inline Image to_gray(const Image& src) {
  src.validate("to_gray");
  if (src.channels <= 2) return src;
  Image out(src.width, src.height, 1);
  for (std::size_t i = 0, n = static_cast<std::size_t>(src.width) * src.height; i < n; ++i) {
    const std::uint8_t* p = &src.pixels[i * src.channels];
    out.pixels[i] = static_cast<std::uint8_t>((299 * p[0] + 587 * p[1] + 114 * p[2] + 500) / 1000);
  }
  return out;
}

/// Options for viewgrid_image.
struct ViewgridPictureOptions {
  int scale = 1;                                    ///< pixels per view pixel
  int separator = 1;                                ///< pixels between views
  std::vector<std::uint8_t> separator_colour{255};  ///< 1 or C values
};

/// One view (C x H x W, row 0 at the top) as an Image of C channels (C must be 1 to 4).
template <ViewgridGeometry G>
Image view_image(const ViewgridBatch<G, std::uint8_t>& batch, std::size_t item, int elevation,
                 int azimuth) {
  static_assert(G::channels >= 1 && G::channels <= 4, "view_image: images hold 1 to 4 channels");
  const auto v = batch.view(item, elevation, azimuth);
  Image img(G::width, G::height, G::channels);
  for (int c = 0; c < G::channels; ++c)
    for (int y = 0; y < G::height; ++y)
      for (int x = 0; x < G::width; ++x) img.at(x, y, c) = v((c * G::height + y) * G::width + x);
  return img;
}

/// A viewgrid as N rows x M columns of views: the highest elevation at the top (so the sky is
/// up), azimuth index increasing to the right, views separated by thin lines.
template <ViewgridGeometry G>
Image viewgrid_image(const ViewgridBatch<G, std::uint8_t>& batch, std::size_t item,
                     const ViewgridPictureOptions& options = {}) {
  const int s = std::max(1, options.scale), sep = std::max(0, options.separator);
  const int vw = G::width * s, vh = G::height * s;
  Image img(G::azimuths * vw + (G::azimuths + 1) * sep,
            G::elevations * vh + (G::elevations + 1) * sep, G::channels);
  fill_rectangle(img, 0, 0, img.width, img.height, options.separator_colour);
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      const int row = G::elevations - 1 - e;
      Image v = view_image(batch, item, e, a);
      if (s > 1) v = upscale(v, s);
      blit(img, v, sep + a * (vw + sep), sep + row * (vh + sep));
    }
  return img;
}

}  // namespace lookaround
