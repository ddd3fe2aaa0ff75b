// The GAN refinement picture (the paper's Fig. 5 / Fig. S6) for one test viewgrid: the truth with
// a few views no agent saw outlined, each method's raw reconstruction above its refined one, and
// those unseen views enlarged: the truth's beside each method's refined guess.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/episode_picture.hpp"
#include "lookaround/io/png.hpp"

namespace lookaround::evaluation {

/// One method's part of a GAN picture.
template <ViewgridGeometry G>
struct GanPanel {
  std::string method;
  ViewgridBatch<G, std::uint8_t> raw;       ///< one viewgrid: the agent's decoded reconstruction
  ViewgridBatch<G, std::uint8_t> refined;   ///< one viewgrid: pix2pix's refinement of it
  double raw_error = 0, refined_error = 0;  ///< MSE x1000 against the truth
  std::vector<GridPosition> seen;           ///< the views its episode glimpsed
};

/// Up to k views no panel's episode saw: of the unseen ones in view order, the middle one of each
/// of k equal parts (a rule, not a hand's pick).
template <ViewgridGeometry G>
std::vector<GridPosition> unseen_views(const std::vector<GanPanel<G>>& panels, std::size_t k) {
  std::vector<GridPosition> unseen;
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      const GridPosition p{e, a};
      bool seen = false;
      for (const auto& panel : panels)
        seen = seen || std::find(panel.seen.begin(), panel.seen.end(), p) != panel.seen.end();
      if (!seen) unseen.push_back(p);
    }
  if (unseen.size() <= k) return unseen;
  std::vector<GridPosition> out;
  for (std::size_t i = 0; i < k; ++i) out.push_back(unseen[(2 * i + 1) * unseen.size() / (2 * k)]);
  return out;
}

/// The picture: columns truth | each method (raw above, GAN-refined below) | unseen views.
template <ViewgridGeometry G>
Image gan_picture(const ViewgridBatch<G, std::uint8_t>& truth,
                  const std::vector<GanPanel<G>>& panels, const std::string& caption,
                  std::size_t unseen_count = 3, int scale = 2) {
  if (truth.size() != 1) throw std::invalid_argument("gan_picture: one truth viewgrid");
  for (const auto& p : panels)
    if (p.raw.size() != 1 || p.refined.size() != 1)
      throw std::invalid_argument("gan_picture: " + p.method + " needs one viewgrid each");
  const int s = std::max(1, scale), sep = 2, fs = 2, line = 8 * fs + 6;
  ViewgridPictureOptions vo;
  vo.scale = s;
  vo.separator = sep;
  vo.separator_colour = {40};
  const auto rgb = [](const Image& img) {
    if (img.channels == 3) return img;
    Image out(img.width, img.height, 3);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        for (int c = 0; c < 3; ++c) out.at(x, y, c) = img.at(x, y, std::min(c, img.channels - 1));
    return out;
  };
  static const std::vector<std::vector<std::uint8_t>> colours{
      {255, 0, 0}, {0, 200, 0}, {0, 120, 255}, {255, 0, 255}, {255, 160, 0}};
  const auto unseen = unseen_views(panels, unseen_count);
  const int vw = G::width * s, vh = G::height * s;
  Image truth_img = rgb(viewgrid_image(truth, 0, vo));
  for (std::size_t k = 0; k < unseen.size(); ++k) {
    const int x = unseen[k].azimuth * (vw + sep),
              y = (G::elevations - 1 - unseen[k].elevation) * (vh + sep);
    draw_rectangle(truth_img, x, y, x + vw + 2 * sep, y + vh + 2 * sep, colours[k % colours.size()],
                   sep + 1);
  }
  // A column of labelled images, top to bottom.
  const auto column = [&](const std::vector<std::pair<std::string, Image>>& items) {
    int w = 0, h = 0;
    for (const auto& [label, img] : items) {
      w = std::max({w, img.width, detail::text_width(label, fs)});
      h += line + img.height + 8;
    }
    Image out(w, h, 3, 255);
    int y = 0;
    for (const auto& [label, img] : items) {
      draw_text(out, 0, y, label, {0, 0, 0}, fs);
      blit(out, img, 0, y + line);
      y += line + img.height + 8;
    }
    return out;
  };
  std::vector<std::pair<std::string, Image>> columns{{"truth", column({{"", truth_img}})}};
  for (const auto& p : panels)
    columns.emplace_back(
        p.method,
        column({{"raw, err " + format_number(p.raw_error), rgb(viewgrid_image(p.raw, 0, vo))},
                {"GAN, err " + format_number(p.refined_error),
                 rgb(viewgrid_image(p.refined, 0, vo))}}));
  if (!unseen.empty()) {
    // Each unseen view enlarged: the truth's, then each method's refined guess.
    const int big = 2 * s;
    std::vector<std::pair<std::string, Image>> rows;
    for (std::size_t k = 0; k < unseen.size(); ++k) {
      const GridPosition u = unseen[k];
      std::vector<Image> views{upscale(view_image(truth, 0, u.elevation, u.azimuth), big)};
      for (const auto& p : panels)
        views.push_back(upscale(view_image(p.refined, 0, u.elevation, u.azimuth), big));
      Image row(static_cast<int>(views.size()) * (G::width * big + 6), G::height * big + 6, 3, 255);
      fill_rectangle(row, 0, 0, G::width * big + 6, G::height * big + 6,
                     colours[k % colours.size()]);
      for (std::size_t i = 0; i < views.size(); ++i)
        blit(row, rgb(views[i]), static_cast<int>(i) * (G::width * big + 6) + 3, 3);
      char label[96];
      std::snprintf(label, sizeof label, "elev %.0f, azim %.0f", G::elevation_deg(u.elevation),
                    G::azimuth_deg(u.azimuth));
      rows.emplace_back(label, std::move(row));
    }
    std::string head = "unseen: truth";
    for (const auto& p : panels) head += ", " + p.method;
    columns.emplace_back(head, column(rows));
  }
  return side_by_side(columns, caption);
}

}  // namespace lookaround::evaluation
