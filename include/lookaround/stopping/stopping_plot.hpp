// stopping.png: error (x1000) against mean glimpses used, the fixed-T methods' per-glimpse
// errors as lines and each stopping threshold as a labelled marker, drawn as error_plot draws.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/stopping/stopping_table.hpp"

namespace lookaround::stopping {

/// The Pareto plot of a StoppingReport as an RGB image.
inline Image stopping_plot(const StoppingReport& r, int width = 760, int height = 460,
                           int font_scale = 2) {
  namespace d = evaluation::detail;
  if (width < 300 || height < 200)
    throw std::invalid_argument("stopping_plot: the image must be at least 300 x 200");
  if (r.budget < 1) throw std::invalid_argument("stopping_plot: no budget");
  const int fs = std::max(1, font_scale);
  const d::Colour black{0, 0, 0}, grid{225, 225, 225};
  const d::Colour marker{214, 39, 40};
  Image img(width, height, 3, 255);
  const int glyph_h = 8 * fs;
  double lo = INFINITY, hi = -INFINITY;
  const auto extend = [&](double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (const auto& f : r.fixed)
    for (std::size_t t = 0; t < f.second.per_t.size() && t < static_cast<std::size_t>(r.budget);
         ++t)
      extend(f.second.per_t[t]);
  for (const auto& p : r.points) extend(p.error);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  const double step = d::nice_step(lo - pad, hi + pad, 5);
  const double y0v = std::floor((lo - pad) / step) * step,
               y1v = std::ceil((hi + pad) / step) * step;
  int legend_w = d::text_width("stopping", fs);
  for (const auto& f : r.fixed) legend_w = std::max(legend_w, d::text_width(f.first, fs));
  legend_w += 40 + 12 * fs / 2;
  int tick_w = 0;
  for (double v = y0v; v <= y1v + step / 2; v += step)
    tick_w = std::max(tick_w, d::text_width(d::tick_label(v, step), fs));
  const int left = tick_w + 16, right = width - legend_w - 20;
  const int top = 3 * glyph_h + 16, bottom = height - 2 * glyph_h - 20;
  if (right - left < 60 || bottom - top < 60)
    throw std::invalid_argument("stopping_plot: the image is too small for its labels");
  const double xlo = r.budget == 1 ? 0.5 : 1.0, xhi = r.budget == 1 ? 1.5 : r.budget;
  const auto px = [&](double t) {
    return left + static_cast<int>(std::lround((t - xlo) / (xhi - xlo) * (right - left)));
  };
  const auto py = [&](double v) {
    return bottom - static_cast<int>(std::lround((v - y0v) / (y1v - y0v) * (bottom - top)));
  };
  for (double v = y0v; v <= y1v + step / 2; v += step) {
    const int y = py(v);
    draw_line(img, left, y, right, y, grid);
    draw_line(img, left - 5, y, left, y, black);
    const std::string s = d::tick_label(v, step);
    draw_text(img, left - 8 - d::text_width(s, fs), y - glyph_h / 2 + fs, s, black, fs);
  }
  for (int t = 1; t <= r.budget; ++t) {
    const int x = px(t);
    draw_line(img, x, top, x, bottom, grid);
    draw_line(img, x, bottom, x, bottom + 5, black);
    const std::string s = std::to_string(t);
    draw_text(img, x - d::text_width(s, fs) / 2, bottom + 9, s, black, fs);
  }
  draw_line(img, left, top, left, bottom, black);
  draw_line(img, left, bottom, right, bottom, black);
  const std::string xl = "glimpses used (mean)", yl = "MSE x 1000",
                    title = "stopping at an error threshold vs fixed T";
  draw_text(img, (left + right - d::text_width(xl, fs)) / 2, bottom + 12 + glyph_h, xl, black, fs);
  draw_text(img, 8, top - 2 * glyph_h, yl, black, fs);
  draw_text(img, (width - d::text_width(title, fs)) / 2, 8, title, black, fs);
  std::size_t row = 0;
  for (std::size_t k = 0; k < r.fixed.size(); ++k, ++row) {
    const auto& p = r.fixed[k].second.per_t;
    const d::Colour c = d::method_colour(k);
    const std::size_t n = std::min(p.size(), static_cast<std::size_t>(r.budget));
    for (std::size_t t = 0; t + 1 < n; ++t)
      if (std::isfinite(p[t]) && std::isfinite(p[t + 1]))
        d::thick_line(img, px(static_cast<double>(t + 1)), py(p[t]), px(static_cast<double>(t + 2)),
                      py(p[t + 1]), c, 3);
    for (std::size_t t = 0; t < n; ++t)
      if (std::isfinite(p[t])) {
        const int x = px(static_cast<double>(t + 1)), y = py(p[t]);
        fill_rectangle(img, x - 3, y - 3, x + 4, y + 4, c);
      }
    const int ly = top + static_cast<int>(row) * (glyph_h + 10) + 4;
    d::thick_line(img, right + 20, ly + glyph_h / 2, right + 48, ly + glyph_h / 2, c, 3);
    draw_text(img, right + 56, ly + fs, r.fixed[k].first, black, fs);
  }
  // The stopping points: hollow-edged diamonds labelled with their threshold.
  for (const auto& p : r.points) {
    if (!std::isfinite(p.error) || !std::isfinite(p.glimpses)) continue;
    const int x = px(std::clamp(p.glimpses, xlo, xhi)), y = py(p.error);
    for (int dy = -7; dy <= 7; ++dy) {
      const int w = 7 - std::abs(dy);
      draw_line(img, x - w, y + dy, x + w, y + dy, marker);
    }
    draw_line(img, x - 8, y, x, y - 8, black);
    draw_line(img, x, y - 8, x + 8, y, black);
    draw_line(img, x + 8, y, x, y + 8, black);
    draw_line(img, x, y + 8, x - 8, y, black);
    const std::string label = evaluation::format_number(p.threshold, "%g");
    draw_text(img, x + 10, y - glyph_h - 2, label, black, std::max(1, fs - 1));
  }
  const int ly = top + static_cast<int>(row) * (glyph_h + 10) + 4;
  const int mx = right + 34, my = ly + glyph_h / 2;
  for (int dy = -6; dy <= 6; ++dy)
    draw_line(img, mx - (6 - std::abs(dy)), my + dy, mx + (6 - std::abs(dy)), my + dy, marker);
  draw_text(img, right + 56, ly + fs, "stopping", black, fs);
  return img;
}

/// Writes stopping.png.
inline void write_stopping_plot(const std::filesystem::path& path, const StoppingReport& r) {
  write_png(path, stopping_plot(r));
}

}  // namespace lookaround::stopping
