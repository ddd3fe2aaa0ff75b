// The error-vs-glimpse plot of the paper's Fig. 3a: one line per method (errors x 1000 after
// each glimpse), axes with tick labels, and a legend in distinct colours. Drawn into an Image.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/io/png.hpp"

namespace lookaround::evaluation {

/// Size and labels of the error-vs-glimpse plot.
struct PlotOptions {
  int width = 720, height = 450;
  int font_scale = 2;  ///< image pixels per font pixel
  std::string title = "reconstruction error after each glimpse";
  std::string x_label = "glimpse t";
  std::string y_label = "MSE x 1000";
};

namespace detail {
using Colour = std::vector<std::uint8_t>;
/// Ten well-separated colours (matplotlib's tab10), cycled.
inline Colour method_colour(std::size_t k) {
  static const std::uint8_t palette[10][3] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  const auto* c = palette[k % 10];
  return {c[0], c[1], c[2]};
}
inline int text_width(const std::string& s, int scale) {
  std::string copy = s;
  return stb_easy_font_width(copy.data()) * scale;
}
/// A 1-2-5 step giving about `target` intervals over [lo, hi].
inline double nice_step(double lo, double hi, int target) {
  const double raw = std::max((hi - lo) / target, 1e-12);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}
inline std::string tick_label(double v, double step) {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
/// A line `width` pixels wide (square brush).
inline void thick_line(Image& img, int x0, int y0, int x1, int y1, const Colour& c, int width) {
  for (int dy = -(width / 2); dy <= (width - 1) / 2; ++dy)
    for (int dx = -(width / 2); dx <= (width - 1) / 2; ++dx)
      draw_line(img, x0 + dx, y0 + dy, x1 + dx, y1 + dy, c);
}
}  // namespace detail

/// The plot as an RGB image. Methods with a single glimpse (one-view) are drawn as a dashed
/// horizontal reference line at their error.
inline Image error_plot(const Results& results, const PlotOptions& o = {}) {
  if (o.width < 200 || o.height < 150)
    throw std::invalid_argument("error_plot: the image must be at least 200 x 150");
  const int fs = std::max(1, o.font_scale);
  const detail::Colour black{0, 0, 0}, grid{225, 225, 225}, white{255, 255, 255};
  Image img(o.width, o.height, 3, 255);
  const int glyph_h = 8 * fs;
  // Data range.
  const int T = std::max<int>(1, static_cast<int>(results.max_glimpses()));
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& name : results.names())
    for (double v : results.at(name).per_t)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  const double step = detail::nice_step(lo - pad, hi + pad, 5);
  const double y0v = std::floor((lo - pad) / step) * step,
               y1v = std::ceil((hi + pad) / step) * step;
  // Legend width from the longest name.
  int legend_w = 0;
  for (const auto& name : results.names())
    legend_w = std::max(legend_w, detail::text_width(name, fs));
  legend_w += 40 + 12 * fs / 2;
  int tick_w = 0;
  for (double v = y0v; v <= y1v + step / 2; v += step)
    tick_w = std::max(tick_w, detail::text_width(detail::tick_label(v, step), fs));
  const int left = tick_w + 16, right = o.width - legend_w - 20;
  const int top = 3 * glyph_h + 16, bottom = o.height - 2 * glyph_h - 20;
  if (right - left < 60 || bottom - top < 60)
    throw std::invalid_argument("error_plot: the image is too small for its labels");
  const double xlo = T == 1 ? 0.5 : 1.0, xhi = T == 1 ? 1.5 : T;
  auto px = [&](double t) {
    return left + static_cast<int>(std::lround((t - xlo) / (xhi - xlo) * (right - left)));
  };
  auto py = [&](double v) {
    return bottom - static_cast<int>(std::lround((v - y0v) / (y1v - y0v) * (bottom - top)));
  };
  // Grid, ticks and labels.
  for (double v = y0v; v <= y1v + step / 2; v += step) {
    const int y = py(v);
    draw_line(img, left, y, right, y, grid);
    draw_line(img, left - 5, y, left, y, black);
    const std::string s = detail::tick_label(v, step);
    draw_text(img, left - 8 - detail::text_width(s, fs), y - glyph_h / 2 + fs, s, black, fs);
  }
  const int every = std::max(1, (T + 11) / 12);  // at most about 12 x labels
  for (int t = 1; t <= T; ++t) {
    const int x = px(t);
    draw_line(img, x, top, x, bottom, grid);
    draw_line(img, x, bottom, x, bottom + 5, black);
    if ((t - 1) % every == 0 || t == T) {
      const std::string s = std::to_string(t);
      draw_text(img, x - detail::text_width(s, fs) / 2, bottom + 9, s, black, fs);
    }
  }
  draw_line(img, left, top, left, bottom, black);
  draw_line(img, left, bottom, right, bottom, black);
  draw_text(img, (left + right - detail::text_width(o.x_label, fs)) / 2, bottom + 12 + glyph_h,
            o.x_label, black, fs);
  draw_text(img, 8, top - 2 * glyph_h, o.y_label, black, fs);
  draw_text(img, (o.width - detail::text_width(o.title, fs)) / 2, 8, o.title, black, fs);
  // Lines, markers and legend.
  for (std::size_t k = 0; k < results.names().size(); ++k) {
    const auto& name = results.names()[k];
    const auto& per_t = results.at(name).per_t;
    const detail::Colour c = detail::method_colour(k);
    if (per_t.size() == 1 && std::isfinite(per_t[0])) {
      const int y = py(per_t[0]);
      for (int x = left; x < right; x += 12)
        detail::thick_line(img, x, y, std::min(x + 6, right), y, c, 2);
    }
    for (std::size_t t = 0; t + 1 < per_t.size(); ++t)
      if (std::isfinite(per_t[t]) && std::isfinite(per_t[t + 1]))
        detail::thick_line(img, px(static_cast<double>(t + 1)), py(per_t[t]),
                           px(static_cast<double>(t + 2)), py(per_t[t + 1]), c, 3);
    for (std::size_t t = 0; t < per_t.size(); ++t)
      if (std::isfinite(per_t[t])) {
        const int x = px(static_cast<double>(t + 1)), y = py(per_t[t]);
        fill_rectangle(img, x - 4, y - 4, x + 5, y + 5, c);
        draw_rectangle(img, x - 4, y - 4, x + 5, y + 5, white);
      }
    const int ly = top + static_cast<int>(k) * (glyph_h + 10) + 4;
    const int lx = right + 20;
    detail::thick_line(img, lx, ly + glyph_h / 2, lx + 28, ly + glyph_h / 2, c, 3);
    fill_rectangle(img, lx + 10, ly + glyph_h / 2 - 4, lx + 19, ly + glyph_h / 2 + 5, c);
    draw_text(img, lx + 36, ly + fs, name, black, fs);
  }
  return img;
}

/// Writes the error-vs-glimpse plot (Fig. 3a) as PNG.
inline void write_error_plot(const std::filesystem::path& path, const Results& results,
                             const PlotOptions& options = {}) {
  write_png(path, error_plot(results, options));
}

}  // namespace lookaround::evaluation
