// Procedural 360-degree scenes: a seeded description (sky, ground, shapes around the horizon) per
// category, rendered as an equirectangular panorama. Stands in for SUN360 with no download.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/io/image.hpp"

namespace lookaround {

// Why the scenes look the way they do (what the paper's findings rely on):
// - sky and ground are smooth gradients with little detail, so views at the poles tell little;
// - content (shapes) sits around the horizon at random azimuths, several per scene, so no single
//   60-degree view shows the whole scene, and neighbouring views share shapes and colours;
// - each category has its own layout (which shapes, how many, what colours, and where relative to
//   each other: the street's two facing rows of buildings, the beach's half of sea, the room's
//   four walls), so seeing part of a scene lets a model guess the rest;
// - "field" and "meadow" share one layout and differ only in their palette, so recognition has
//   one hard pair; skies (weather), grounds and exposure vary within categories, so colour
//   alone is a hint rather than the answer.

using Rgb = std::array<std::uint8_t, 3>;

/// One shape on the panorama, in angles (degrees). Boxes span [azimuth +- half_width] x
/// [bottom, top]; triangles have their apex at (azimuth, top) and their base [azimuth +-
/// half_width] at bottom; ellipses are centred at (azimuth, (bottom + top) / 2).
struct SceneShape {
  enum Kind { box, triangle, ellipse } kind = box;
  double azimuth = 0, half_width = 5, bottom = 0, top = 10;
  Rgb colour{128, 128, 128};
  double shade = 0.15;  ///< darkening towards the bottom, 0 = flat colour
};

/// A ground region of another colour (sea, lake): azimuths [start, start + span), below the
/// horizon.
struct GroundBand {
  double start = 0, span = 0;
  Rgb near{0, 0, 0}, far{0, 0, 0};
};

/// Everything needed to render one scene.
struct SceneDescription {
  int category = 0;
  Rgb zenith{90, 140, 220}, sky_horizon{190, 210, 235};
  Rgb ground_horizon{120, 120, 100}, nadir{80, 80, 60};
  double horizon = 0;                         ///< elevation of the flat horizon, degrees
  double hill_amplitude = 0, hill_phase = 0;  ///< horizon += amplitude sin(3 az + phase)
  std::vector<GroundBand> bands;
  std::vector<SceneShape> shapes;  ///< drawn in order
  /// The sun's glow (0: none, as indoors): the sky whitens towards the sun, by up to `sun_glow`
  /// of the way at the sun itself, and sky and ground darken away from it, so that views at one
  /// elevation differ by their azimuth even where no shape stands.
  double sun_glow = 0, sun_azimuth = 0, sun_elevation = 30;
};

/// Names of the procedural scene categories, index = category label.
inline const std::vector<std::string>& scene_category_names() {
  static const std::vector<std::string> names{"beach", "forest", "mountains", "street", "desert",
                                              "field", "meadow", "snowfield", "harbor", "room"};
  return names;
}
inline constexpr int scene_category_count = 10;

namespace detail {
inline Rgb jitter(Rng& rng, Rgb c, int amount) {
  for (auto& v : c)
    v = static_cast<std::uint8_t>(
        std::clamp<int>(v + uniform_int(rng, 2 * amount + 1) - amount, 0, 255));
  return c;
}
inline Rgb mix(Rgb a, Rgb b, double t) {
  Rgb out;
  for (int k = 0; k < 3; ++k)
    out[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(
        a[static_cast<std::size_t>(k)] +
        (b[static_cast<std::size_t>(k)] - a[static_cast<std::size_t>(k)]) * t + 0.5);
  return out;
}
inline SceneShape shape(SceneShape::Kind kind, double az, double hw, double bottom, double top,
                        Rgb colour, double shade = 0.15) {
  return SceneShape{kind, az, hw, bottom, top, colour, shade};
}
// Boxes with a grid of small windows: facades for streets and harbours.
inline void add_building(SceneDescription& s, Rng& rng, double az, double hw, double height,
                         Rgb wall, Rgb window) {
  s.shapes.push_back(shape(SceneShape::box, az, hw, s.horizon - 2, s.horizon + height, wall));
  const int rows = std::max(1, static_cast<int>(height / 8)),
            cols = std::max(1, static_cast<int>(hw / 3));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (uniform01(rng) < 0.25) continue;
      const double x = az - hw + (2 * hw) * (c + 0.5) / cols;
      const double y = s.horizon + height * (r + 0.5) / (rows + 0.5);
      s.shapes.push_back(
          shape(SceneShape::box, x, std::min(1.2, hw / cols * 0.4), y, y + 3, window, 0));
    }
}
}  // namespace detail

/// A random scene of `category` (0 .. scene_category_count - 1) drawn from `rng`.
inline SceneDescription describe_scene(int category, Rng& rng) {
  using detail::jitter;
  using detail::shape;
  using K = SceneShape;
  if (category < 0 || category >= scene_category_count)
    throw std::out_of_range("describe_scene: category " + std::to_string(category) +
                            " is not in [0, " + std::to_string(scene_category_count) + ")");
  SceneDescription s;
  s.category = category;
  s.horizon = uniform(rng, -4, 2);
  const double base = uniform(rng, 0, 360);  // where the layout starts: unknown to the agent
  auto around = [&](int n, double spread) {  // n azimuths spread around the circle, jittered
    std::vector<double> az;
    for (int k = 0; k < n; ++k) az.push_back(base + 360.0 * k / n + uniform(rng, -spread, spread));
    return az;
  };
  const double h = s.horizon;
  switch (category) {
    case 0: {  // beach: sand and, over about half the circle, sea; a few parasols on the sand
      s.zenith = jitter(rng, {70, 130, 215}, 12), s.sky_horizon = jitter(rng, {185, 215, 240}, 10);
      s.ground_horizon = jitter(rng, {225, 205, 160}, 10),
      s.nadir = jitter(rng, {200, 175, 125}, 10);
      const double span = uniform(rng, 150, 210);
      s.bands.push_back(
          {base, span, jitter(rng, {40, 110, 170}, 10), jitter(rng, {70, 150, 200}, 10)});
      for (int k = 0, n = 2 + uniform_int(rng, 3); k < n; ++k) {
        const double az = base + span + uniform(rng, 10, 350 - span);
        s.shapes.push_back(shape(K::box, az, 1.0, h - 14, h + 8, {235, 235, 235}, 0));
        s.shapes.push_back(shape(K::triangle, az, 11, h + 5, h + 14,
                                 jitter(rng, k % 2 ? Rgb{230, 60, 50} : Rgb{250, 200, 40}, 20),
                                 0.1));
      }
      break;
    }
    case 1: {  // forest: many tall dark trees all around
      s.zenith = jitter(rng, {130, 170, 210}, 12), s.sky_horizon = jitter(rng, {200, 215, 220}, 10);
      s.ground_horizon = jitter(rng, {70, 90, 50}, 10), s.nadir = jitter(rng, {60, 50, 35}, 10);
      for (double az : around(10 + uniform_int(rng, 6), 10)) {
        const double top = h + uniform(rng, 20, 40), hw = uniform(rng, 5, 9);
        s.shapes.push_back(shape(K::box, az, 1.2, h - 6, h + 4, {80, 55, 35}));
        s.shapes.push_back(shape(K::triangle, az, hw, h, top, jitter(rng, {30, 90, 40}, 15)));
      }
      break;
    }
    case 2: {  // mountains: a few wide grey peaks with snow caps over a rolling horizon
      s.zenith = jitter(rng, {50, 100, 200}, 12), s.sky_horizon = jitter(rng, {170, 200, 235}, 10);
      s.ground_horizon = jitter(rng, {110, 115, 70}, 10), s.nadir = jitter(rng, {85, 80, 50}, 10);
      s.hill_amplitude = 2, s.hill_phase = uniform(rng, 0, 6.283);
      for (double az : around(3 + uniform_int(rng, 3), 25)) {
        const double hw = uniform(rng, 25, 40), top = h + uniform(rng, 15, 30);
        const Rgb rock = jitter(rng, {120, 115, 125}, 15);
        s.shapes.push_back(shape(K::triangle, az, hw, h - 1, top, rock));
        const double cap = (top - h) * 0.3;
        s.shapes.push_back(shape(K::triangle, az, hw * 0.3, top - cap, top, {240, 240, 245}, 0));
      }
      break;
    }
    case 3: {  // street: two facing rows of buildings, 180 degrees apart, open ends between
      s.zenith = jitter(rng, {110, 140, 190}, 12), s.sky_horizon = jitter(rng, {190, 200, 210}, 10);
      s.ground_horizon = jitter(rng, {100, 100, 105}, 8), s.nadir = jitter(rng, {70, 70, 75}, 8);
      for (double side : {0.0, 180.0})
        for (int k = 0; k < 3; ++k) {
          const Rgb wall = jitter(rng, k % 2 ? Rgb{170, 90, 70} : Rgb{190, 180, 160}, 20);
          detail::add_building(s, rng, base + side + (k - 1) * 28 + uniform(rng, -3, 3),
                               uniform(rng, 9, 13), uniform(rng, 22, 45), wall, {60, 70, 90});
        }
      break;
    }
    case 4: {  // desert: hot hazy sky, orange sand, a sun, a cactus or two and rocks
      s.zenith = jitter(rng, {120, 160, 210}, 12), s.sky_horizon = jitter(rng, {235, 220, 190}, 10);
      s.ground_horizon = jitter(rng, {225, 170, 100}, 10),
      s.nadir = jitter(rng, {200, 140, 80}, 10);
      s.hill_amplitude = 1.5, s.hill_phase = uniform(rng, 0, 6.283);
      const double sun = base + uniform(rng, 0, 360), sun_el = uniform(rng, 25, 45);
      s.shapes.push_back(shape(K::ellipse, sun, 6, sun_el - 6, sun_el + 6, {255, 245, 200}, 0));
      for (int k = 0, n = 1 + uniform_int(rng, 2); k < n; ++k) {
        const double az = base + uniform(rng, 0, 360);
        s.shapes.push_back(shape(K::box, az, 2.5, h - 6, h + uniform(rng, 16, 26), {60, 130, 60}));
        s.shapes.push_back(shape(K::box, az + 5, 1.8, h + 6, h + 15, {60, 130, 60}));
      }
      for (int k = 0, n = 1 + uniform_int(rng, 3); k < n; ++k)
        s.shapes.push_back(shape(K::ellipse, base + uniform(rng, 0, 360), uniform(rng, 6, 11),
                                 h - 12, h + 3, jitter(rng, {150, 95, 60}, 15)));
      break;
    }
    case 5:    // field: golden crops, white clouds, round hay bales
    case 6: {  // meadow: the same layout, greener, bluer and with green bushes
      const bool meadow = category == 6;
      s.zenith = jitter(rng, meadow ? Rgb{40, 90, 210} : Rgb{70, 120, 200}, 12);
      s.sky_horizon = jitter(rng, {200, 220, 240}, 10);
      s.ground_horizon = jitter(rng, meadow ? Rgb{110, 170, 70} : Rgb{200, 180, 90}, 10);
      s.nadir = jitter(rng, meadow ? Rgb{80, 140, 50} : Rgb{170, 150, 60}, 10);
      for (double az : around(2 + uniform_int(rng, 3), 30)) {
        const double el = uniform(rng, 18, 40);
        s.shapes.push_back(
            shape(K::ellipse, az, uniform(rng, 8, 14), el - 4, el + 4, {245, 245, 250}, 0.05));
      }
      for (double az : around(3 + uniform_int(rng, 3), 25))
        s.shapes.push_back(shape(K::ellipse, az, uniform(rng, 5, 9), h - 10, h + 4,
                                 jitter(rng, meadow ? Rgb{50, 110, 40} : Rgb{215, 170, 70}, 12)));
      break;
    }
    case 7: {  // snowfield: grey sky, white ground, a few dark pines
      s.zenith = jitter(rng, {170, 175, 185}, 8), s.sky_horizon = jitter(rng, {215, 215, 220}, 8);
      s.ground_horizon = jitter(rng, {235, 238, 242}, 6), s.nadir = jitter(rng, {215, 220, 230}, 6);
      for (int k = 0, n = 3 + uniform_int(rng, 4); k < n; ++k) {
        const double az = base + uniform(rng, 0, 360);
        s.shapes.push_back(shape(K::triangle, az, uniform(rng, 6, 9), h - 3,
                                 h + uniform(rng, 18, 32), jitter(rng, {30, 55, 45}, 10)));
      }
      break;
    }
    case 8: {  // harbor: water over about a third of the circle with boats, warehouses on land
      s.zenith = jitter(rng, {80, 120, 190}, 12), s.sky_horizon = jitter(rng, {180, 200, 220}, 10);
      s.ground_horizon = jitter(rng, {130, 125, 120}, 8), s.nadir = jitter(rng, {100, 95, 90}, 8);
      const double span = uniform(rng, 100, 140);
      s.bands.push_back(
          {base, span, jitter(rng, {30, 70, 90}, 10), jitter(rng, {60, 100, 120}, 10)});
      for (int k = 0, n = 1 + uniform_int(rng, 3); k < n; ++k) {
        const double az = base + uniform(rng, 15, span - 15);
        s.shapes.push_back(
            shape(K::box, az, uniform(rng, 7, 11), h - 7, h + 2, {235, 235, 230}, 0.1));
        s.shapes.push_back(shape(K::triangle, az + 2, 5, h + 2, h + 16, {245, 240, 225}, 0));
      }
      for (int k = 0; k < 2; ++k)
        detail::add_building(s, rng, base + span + 60 + k * 90 + uniform(rng, -15, 15),
                             uniform(rng, 15, 22), uniform(rng, 10, 16),
                             jitter(rng, {150, 80, 60}, 20), {90, 60, 50});
      break;
    }
    default: {  // room: ceiling and floor, four walls with corners, door, windows and a picture
      s.zenith = jitter(rng, {235, 232, 225}, 6), s.sky_horizon = jitter(rng, {225, 220, 210}, 6);
      s.ground_horizon = jitter(rng, {150, 105, 65}, 10), s.nadir = jitter(rng, {130, 90, 55}, 10);
      s.horizon = -35;  // the walls come down to the floor below the camera
      const Rgb wall = jitter(rng, {200, 190, 160}, 25);
      s.shapes.push_back(shape(K::box, 0, 180, -35, 40, wall, 0.1));
      for (int k = 0; k < 4; ++k) {
        s.shapes.push_back(
            shape(K::box, base + 45 + 90 * k, 0.8, -35, 40, detail::mix(wall, {0, 0, 0}, 0.3), 0));
        const double az = base + 90 * k + uniform(rng, -15, 15);
        if (k == 0)
          s.shapes.push_back(shape(K::box, az, 8, -35, 15, jitter(rng, {110, 70, 40}, 15)));
        else if (k == 2)
          s.shapes.push_back(shape(K::box, az, 10, 0, 20, jitter(rng, {60, 80, 140}, 20), 0));
        else
          s.shapes.push_back(shape(K::box, az, 14, -5, 25, jitter(rng, {170, 215, 240}, 10), 0.05));
      }
      break;
    }
  }
  // Weather and exposure vary within every category, so that the colour of one glimpse of sky
  // or ground is a hint, not the answer: half the outdoor scenes get a sky from a shared pool.
  if (category != scene_category_count - 1 && uniform01(rng) < 0.5) {
    static constexpr Rgb skies[4][2] = {{{60, 110, 210}, {180, 205, 235}},   // clear
                                        {{160, 165, 175}, {210, 210, 215}},  // overcast
                                        {{150, 175, 205}, {225, 225, 215}},  // hazy
                                        {{70, 80, 150}, {240, 170, 110}}};   // evening
    const auto& sky = skies[uniform_int(rng, 4)];
    s.zenith = jitter(rng, sky[0], 10), s.sky_horizon = jitter(rng, sky[1], 10);
  }
  // Likewise a third of the outdoor grounds come from a shared pool, so that looking down (the
  // least informative glimpse for completion) tells less about the category too.
  if (category != scene_category_count - 1 && uniform01(rng) < 0.3) {
    static constexpr Rgb grounds[5][2] = {{{110, 150, 60}, {85, 120, 45}},      // grass
                                          {{140, 110, 75}, {110, 85, 55}},      // dirt
                                          {{215, 190, 140}, {190, 165, 115}},   // sand
                                          {{120, 120, 120}, {90, 90, 95}},      // pavement
                                          {{230, 232, 238}, {210, 215, 225}}};  // snow
    const auto& g = grounds[uniform_int(rng, 5)];
    s.ground_horizon = jitter(rng, g[0], 10), s.nadir = jitter(rng, g[1], 10);
  }
  const double exposure = uniform(rng, 0.8, 1.1);
  auto expose = [&](Rgb& c) {
    for (auto& v : c) v = static_cast<std::uint8_t>(std::min(255.0, v * exposure + 0.5));
  };
  for (Rgb* c : {&s.zenith, &s.sky_horizon, &s.ground_horizon, &s.nadir}) expose(*c);
  for (auto& b : s.bands) expose(b.near), expose(b.far);
  for (auto& sh : s.shapes) expose(sh.colour);
  return s;
}

/// Lights `scene` with a sun glow of `strength` (SceneDescription::sun_glow) from a random
/// azimuth and elevation drawn from `rng`, or the desert's own sun; rooms have none. It draws
/// after describe_scene, so the scene is otherwise the one describe_scene drew.
inline void add_sun_glow(SceneDescription& scene, Rng& rng, double strength) {
  if (!(strength >= 0 && strength <= 1))
    throw std::invalid_argument("add_sun_glow: strength " + std::to_string(strength) +
                                " is not in [0, 1]");
  if (strength == 0 || scene.category == scene_category_count - 1) return;
  scene.sun_glow = strength;
  scene.sun_azimuth = uniform(rng, 0, 360), scene.sun_elevation = uniform(rng, 10, 50);
  if (scene.category == 4 && !scene.shapes.empty()) {  // the desert's sun is its first shape
    const SceneShape& sun = scene.shapes.front();
    scene.sun_azimuth = sun.azimuth, scene.sun_elevation = (sun.bottom + sun.top) / 2;
  }
}

/// Renders `scene` as a width x height RGB equirectangular panorama (conventions in
/// scenes/equirectangular.hpp: column 0 starts at azimuth 0, row 0 at the zenith).
inline Image render_panorama(const SceneDescription& scene, int width, int height) {
  if (width < 8 || height < 4)
    throw std::invalid_argument("render_panorama: panorama of " + std::to_string(width) + " x " +
                                std::to_string(height) + " is too small");
  if (!(scene.sun_glow >= 0 && scene.sun_glow <= 1))
    throw std::invalid_argument("render_panorama: sun_glow " + std::to_string(scene.sun_glow) +
                                " is not in [0, 1]");
  Image img(width, height, 3);
  const double px_az = 360.0 / width, px_el = 180.0 / height;
  auto elevation = [&](int y) { return 90.0 - (y + 0.5) * px_el; };
  auto put = [&](int x, int y, Rgb c) {
    std::uint8_t* p = &img.pixels[(static_cast<std::size_t>(y) * width + x) * 3];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  };
  // Background, one column at a time so that the horizon may undulate; a column equal to the
  // previous one (same horizon, same ground band) is copied rather than recomputed.
  std::vector<Rgb> column(static_cast<std::size_t>(height));
  constexpr double rad = 3.14159265358979 / 180;
  const double sun_sin = std::sin(scene.sun_elevation * rad),
               sun_cos = std::cos(scene.sun_elevation * rad);
  // The glow at elevation el of a column whose azimuth is cos_az from the sun's: whitening by
  // the angle to the sun, darkening by the azimuth away.
  const auto lit = [&](Rgb c, double cos_az, double el, bool sky) {
    if (sky) {
      const double near =
          (1 + std::sin(el * rad) * sun_sin + std::cos(el * rad) * sun_cos * cos_az) / 2;
      c = detail::mix(c, {255, 248, 230}, scene.sun_glow * near * near * near);
    }
    return detail::mix(c, {0, 0, 0}, scene.sun_glow * (sky ? 0.15 : 0.3) * (1 - cos_az) / 2);
  };
  double last_hz = 1e9;
  const GroundBand* last_band = nullptr;
  for (int x = 0; x < width; ++x) {
    const double az = (x + 0.5) * px_az;
    const double hz =
        scene.horizon +
        scene.hill_amplitude * std::sin(3 * az * 3.14159265358979 / 180 + scene.hill_phase);
    const GroundBand* band = nullptr;
    for (const auto& b : scene.bands)
      if (std::fmod(std::fmod(az - b.start, 360.0) + 360.0, 360.0) < b.span) band = &b;
    if (scene.sun_glow > 0 || hz != last_hz || band != last_band) {
      const double cos_az = std::cos((az - scene.sun_azimuth) * rad);
      for (int y = 0; y < height; ++y) {
        const double el = elevation(y);
        Rgb& c = column[static_cast<std::size_t>(y)];
        if (el >= hz) {
          c = detail::mix(scene.sky_horizon, scene.zenith, std::pow((el - hz) / (90 - hz), 0.6));
        } else {
          const double t = (hz - el) / (hz + 90);
          c = band ? detail::mix(band->far, band->near, t)
                   : detail::mix(scene.ground_horizon, scene.nadir, t);
        }
        if (scene.sun_glow > 0) c = lit(c, cos_az, el, el >= hz);
      }
      last_hz = hz, last_band = band;
    }
    for (int y = 0; y < height; ++y) put(x, y, column[static_cast<std::size_t>(y)]);
  }
  // Shapes, each over its bounding box (azimuth wraps).
  for (const SceneShape& s : scene.shapes) {
    const double lo = std::min(s.bottom, s.top), hi = std::max(s.bottom, s.top);
    const int y0 = std::clamp(static_cast<int>((90 - hi) / px_el), 0, height - 1);
    const int y1 = std::clamp(static_cast<int>(std::ceil((90 - lo) / px_el)), 0, height);
    const double hw = std::min(180.0, s.half_width);
    const int x0 = static_cast<int>(std::floor((s.azimuth - hw) / px_az)) - 1;
    const int x1 =
        std::min(x0 + width + 1, static_cast<int>(std::ceil((s.azimuth + hw) / px_az)) + 1);
    const double mid = (lo + hi) / 2, half_h = std::max(1e-9, (hi - lo) / 2);
    for (int y = y0; y < y1; ++y) {
      const double el = elevation(y);
      if (el < lo || el > hi) continue;
      const double t = (hi - el) / std::max(1e-9, hi - lo);  // 0 at the top, 1 at the bottom
      double reach = hw;                                     // half width at this elevation
      if (s.kind == SceneShape::triangle) reach = hw * t;
      if (s.kind == SceneShape::ellipse) {
        const double d = (el - mid) / half_h;
        reach = hw * std::sqrt(std::max(0.0, 1 - d * d));
      }
      const Rgb c = detail::mix(s.colour, {0, 0, 0}, s.shade * t);
      for (int xx = x0; xx <= x1; ++xx) {
        const int x = ((xx % width) + width) % width;
        const double daz = std::remainder((x + 0.5) * px_az - s.azimuth, 360.0);
        if (std::abs(daz) <= reach) put(x, y, c);
      }
    }
  }
  return img;
}

/// A random panorama of `category` (describe_scene then render_panorama).
inline Image generate_scene_panorama(int category, Rng& rng, int width = 384, int height = 192) {
  return render_panorama(describe_scene(category, rng), width, height);
}

}  // namespace lookaround
