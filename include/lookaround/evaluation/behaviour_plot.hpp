// behaviour.png: where each method's glimpses land, as heat maps (one row of panels per method,
// one panel per glimpse t; a panel is elevation x azimuth relative to the start view), with the
// share of episodes in each cell and a colour scale.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/evaluation/behaviour.hpp"
#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/io/png.hpp"

namespace lookaround::evaluation {

struct BehaviourPictureOptions {
  int cell = 22;        ///< pixels per view cell
  int font_scale = 2;   ///< titles and method names (tick labels and cell numbers: 1)
  bool numbers = true;  ///< each cell's share in percent (from 1 %)
};

/// The colour of a share s on a scale 0..top: white at 0 to dark blue at top (matplotlib's
/// Blues), clipped.
inline std::array<std::uint8_t, 3> behaviour_colour(double s, double top) {
  static const double anchors[5][3] = {
      {247, 251, 255}, {198, 219, 239}, {107, 174, 214}, {33, 113, 181}, {8, 48, 107}};
  const double x = top > 0 ? std::clamp(s / top, 0.0, 1.0) * 4.0 : 0.0;
  const int k = std::min(3, static_cast<int>(x));
  const double f = x - k;
  std::array<std::uint8_t, 3> c{};
  for (int i = 0; i < 3; ++i)
    c[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(
        std::lround(anchors[k][i] + f * (anchors[k + 1][i] - anchors[k][i])));
  return c;
}

namespace detail {
/// The picture's title and caption lines (title at the font scale, the rest at 1).
inline std::vector<std::string> behaviour_caption(int azimuths) {
  return {"where each method's glimpses land",
          "share of episodes per view at glimpse t: elevation x azimuth relative to the start "
          "view",
          "(columns: azimuth steps of " + format_number(360.0 / azimuths, "%g") +
              " deg, 0 = the start azimuth; rows: elevation, highest on top)"};
}
}  // namespace detail

/// Where behaviour_picture puts things, so that tests can find a cell.
struct BehaviourPictureLayout {
  int elevations = 0, azimuths = 0, glimpses = 0, methods = 0;
  int cell = 22, gap = 16, left = 0, top = 0, row_height = 0, panel_width = 0, width = 0,
      height = 0, bar_x = 0;
  double scale_top = 0;  ///< the share drawn darkest: the largest of any cell

  BehaviourPictureLayout(const Behaviour& b, const BehaviourPictureOptions& o) {
    elevations = b.elevations;
    azimuths = b.azimuths;
    methods = static_cast<int>(b.methods.size());
    for (const auto& m : b.methods) {
      glimpses = std::max(glimpses, m.glimpses);
      for (const auto& map : m.landing)
        for (double x : map) scale_top = std::max(scale_top, x);
    }
    if (!(scale_top > 0)) scale_top = 1;  // no episodes: an empty scale
    cell = std::max(8, o.cell);
    const int fs = std::max(1, o.font_scale);
    // The method names stand above their rows; left of the panels only the elevation ticks.
    left = 8 + detail::text_width("+68", 1) + 12;
    int name_w = 0;
    for (const auto& m : b.methods) name_w = std::max(name_w, detail::text_width(m.name, fs));
    top = 8 + 3 * (8 * fs + 6) + 8 * fs + 8;  // title, two caption lines, the t = headers
    panel_width = azimuths * cell;
    row_height = elevations * cell + 8 * fs + 16;  // panel, method name above
    bar_x = left + glimpses * (panel_width + gap) + 12;
    width = std::max(bar_x + 20 + 12 + detail::text_width("100 %", 1) + 16, name_w + 16);
    const auto caption = detail::behaviour_caption(azimuths);
    for (std::size_t k = 0; k < caption.size(); ++k)
      width = std::max(width, detail::text_width(caption[k], k ? 1 : fs) + 16);
    height = top + methods * row_height + 8 * fs + 36;  // azimuth ticks and their caption below
  }
  /// Top-left pixel of cell (elevation e, relative azimuth column c) of method m's panel of
  /// glimpse t (0-based); higher elevations are drawn higher.
  std::array<int, 2> cell_origin(int m, int t, int e, int c) const {
    return {left + t * (panel_width + gap) + c * cell,
            top + m * row_height + row_height - elevations * cell + (elevations - 1 - e) * cell};
  }
};

/// The picture of `b` (RGB).
inline Image behaviour_picture(const Behaviour& b, const BehaviourPictureOptions& o = {}) {
  if (b.methods.empty()) throw std::invalid_argument("behaviour_picture: no method moves");
  const BehaviourPictureLayout L(b, o);
  const int fs = std::max(1, o.font_scale), N = b.elevations, M = b.azimuths;
  const std::vector<std::uint8_t> black{0, 0, 0}, white{255, 255, 255}, line{200, 200, 200};
  Image img(L.width, L.height, 3, 255);
  const auto text = [&](int x, int y, const std::string& s, const std::vector<std::uint8_t>& c,
                        int scale) { draw_text(img, x, y, s, c, scale); };
  const auto caption = detail::behaviour_caption(M);
  text(8, 8, caption[0], black, fs);
  text(8, 8 + 8 * fs + 6, caption[1], black, 1);
  text(8, 8 + 8 * fs + 6 + 14, caption[2], black, 1);
  for (int t = 0; t < L.glimpses; ++t) {
    char h[16];
    std::snprintf(h, sizeof h, "t=%d", t + 1);
    text(L.left + t * (L.panel_width + L.gap) + (L.panel_width - detail::text_width(h, fs)) / 2,
         L.top - 8 * fs - 6, h, black, fs);
  }
  const auto fill = [&](int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> c) {
    fill_rectangle(img, x0, y0, x1, y1, {c[0], c[1], c[2]});
  };
  for (int m = 0; m < L.methods; ++m) {
    const auto& mb = b.methods[static_cast<std::size_t>(m)];
    const int y_name = L.top + m * L.row_height + 2;
    text(8, y_name, mb.name, black, fs);
    for (int e = 0; e < N; ++e) {  // elevation ticks left of the first panel
      const auto [x, y] = L.cell_origin(m, 0, e, 0);
      const std::string s = format_number(-90.0 + 180.0 * (e + 0.5) / N, "%+.0f");
      text(x - 6 - detail::text_width(s, 1), y + (L.cell - 7) / 2, s, black, 1);
    }
    for (int t = 0; t < mb.glimpses; ++t) {
      const auto& map = mb.landing[static_cast<std::size_t>(t)];
      for (int e = 0; e < N; ++e)
        for (int c = 0; c < M; ++c) {
          const double s = map[static_cast<std::size_t>(e * M + c)];
          const auto [x, y] = L.cell_origin(m, t, e, c);
          fill(x, y, x + L.cell, y + L.cell, behaviour_colour(s, L.scale_top));
          if (o.numbers && s >= 0.01) {
            const std::string v = format_number(100.0 * s, "%.0f");
            text(x + (L.cell - detail::text_width(v, 1)) / 2 + 1, y + (L.cell - 7) / 2, v,
                 s > 0.5 * L.scale_top ? white : black, 1);
          }
        }
      const auto [x0, y0] = L.cell_origin(m, t, N - 1, 0);
      for (int c = 1; c < M; ++c)  // thin cell borders, then the panel's frame
        draw_line(img, x0 + c * L.cell, y0, x0 + c * L.cell, y0 + N * L.cell - 1, line);
      for (int e = 1; e < N; ++e)
        draw_line(img, x0, y0 + e * L.cell, x0 + L.panel_width - 1, y0 + e * L.cell, line);
      const int c0 = relative_azimuth_column(0, M);  // the start azimuth's column
      draw_rectangle(img, x0 + c0 * L.cell, y0 - 3, x0 + (c0 + 1) * L.cell, y0, black, 1);
      draw_rectangle(img, x0 - 1, y0 - 1, x0 + L.panel_width + 1, y0 + N * L.cell + 1, black, 1);
    }
  }
  // Azimuth ticks below the last row.
  const int y_ticks = L.top + L.methods * L.row_height + 6;
  for (int t = 0; t < L.glimpses; ++t)
    for (int c = 0; c < M; ++c) {
      const int d = c - (M - 1) / 2;
      const std::string s = detail::signed_step(d);
      const auto [x, y] = L.cell_origin(L.methods - 1, t, 0, c);
      text(x + (L.cell - detail::text_width(s, 1)) / 2 + 1, y_ticks, s, black, 1);
    }
  text(L.left, y_ticks + 14, "azimuth from the start (steps)", black, fs);
  // Colour scale.
  const int bar_top = L.top + 8, bar_h = std::max(60, L.height - L.top - 80);
  for (int y = 0; y < bar_h; ++y)
    fill(L.bar_x, bar_top + y, L.bar_x + 20, bar_top + y + 1,
         behaviour_colour(L.scale_top * (1.0 - static_cast<double>(y) / (bar_h - 1)), L.scale_top));
  draw_rectangle(img, L.bar_x - 1, bar_top - 1, L.bar_x + 21, bar_top + bar_h + 1, black, 1);
  const double step = detail::nice_step(0.0, 100.0 * L.scale_top, 4);
  for (double v = 0; v <= 100.0 * L.scale_top + 1e-9; v += step) {
    const int y =
        bar_top + static_cast<int>(std::lround((1.0 - v / (100.0 * L.scale_top)) * (bar_h - 1)));
    draw_line(img, L.bar_x + 21, y, L.bar_x + 25, y, black);
    text(L.bar_x + 28, y - 3, detail::tick_label(v, step) + " %", black, 1);
  }
  text(L.bar_x - 4, bar_top - 18, "share", black, 1);
  return img;
}

inline void write_behaviour_png(const std::filesystem::path& path, const Behaviour& b,
                                const BehaviourPictureOptions& options = {}) {
  write_png(path, behaviour_picture(b, options));
}

}  // namespace lookaround::evaluation
