// Equirectangular panorama -> viewgrid: a rectilinear (gnomonic) camera of a given field of view
// pointed at every elevation and azimuth of a geometry, sampling the panorama bilinearly.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/io/image.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

// Conventions (shared by the projection, the scene generator and the converters):
// - Angles are in degrees. Elevation +90 is straight up (sky), -90 straight down (ground).
//   Azimuth increases to the right (east) as the viewgrid's azimuth index increases.
// - Directions: x = cos(el) cos(az), y = cos(el) sin(az), z = sin(el) (z up).
// - A panorama is an Image of width Wp and height Hp. Column j covers azimuths
//   [360 j / Wp, 360 (j + 1) / Wp), so column 0 starts at azimuth 0 and azimuth wraps; row i
//   covers elevations [90 - 180 (i + 1) / Hp, 90 - 180 i / Hp], so row 0 is at the zenith.
//   Pixel centres are half a pixel in. Any Wp x Hp works (2:1 is the usual shape).
// - A view is C x H x W, row 0 at the top, column 0 at the left; its camera looks at the
//   geometry's (elevation, azimuth), keeps the horizon level, and its field of view spans the
//   full width (and height: views are square), edge to edge.

/// Unit direction of (azimuth, elevation) in degrees.
inline Eigen::Vector3d direction(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180, e = elevation_deg * std::numbers::pi / 180;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

/// (azimuth in [0, 360), elevation in [-90, 90]) of a non-zero direction, in degrees.
inline std::array<double, 2> direction_angles(const Eigen::Vector3d& d) {
  double az = std::atan2(d.y(), d.x()) * 180 / std::numbers::pi;
  if (az < 0) az += 360;
  if (az >= 360) az -= 360;
  const double el = std::asin(std::clamp(d.z() / d.norm(), -1.0, 1.0)) * 180 / std::numbers::pi;
  return {az, el};
}

/// Angle between two directions, in degrees.
inline double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / std::numbers::pi;
}

/// The ray (not normalised) through point (px, py) of a size x size view whose camera looks at
/// (azimuth, elevation) with the given field of view. px, py are continuous pixel coordinates:
/// (0, 0) is the top-left corner, pixel (x, y) has its centre at (x + 0.5, y + 0.5).
inline Eigen::Vector3d view_ray(double azimuth_deg, double elevation_deg, double fov_deg, int size,
                                double px, double py) {
  const double a = azimuth_deg * std::numbers::pi / 180, e = elevation_deg * std::numbers::pi / 180;
  const Eigen::Vector3d forward = direction(azimuth_deg, elevation_deg);
  const Eigen::Vector3d right(-std::sin(a), std::cos(a), 0);  // towards increasing azimuth
  const Eigen::Vector3d up(-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e));
  const double t = std::tan(fov_deg * std::numbers::pi / 360);
  const double u = (2 * px / size - 1) * t, v = (1 - 2 * py / size) * t;
  return forward + u * right + v * up;
}

/// A panorama width that gives about two panorama pixels per view pixel (for sun360: 384).
template <ViewgridGeometry G>
constexpr int recommended_panorama_width(double fov_deg = 60.0) {
  const int w = static_cast<int>(2.0 * 360.0 * G::width / fov_deg + 0.999);
  return w + (w % 2);
}

/// `img` shrunk to width x height by averaging the source pixels whose centres fall in each
/// target pixel (an area filter, so large panoramas do not alias); never enlarges.
inline Image shrink_area(const Image& img, int width, int height) {
  img.validate("shrink_area");
  if (width <= 0 || height <= 0 || width > img.width || height > img.height)
    throw std::invalid_argument("shrink_area: cannot shrink " + std::to_string(img.width) + " x " +
                                std::to_string(img.height) + " to " + std::to_string(width) +
                                " x " + std::to_string(height));
  Image out(width, height, img.channels);
  std::vector<std::uint32_t> sum(static_cast<std::size_t>(width) * img.channels);
  std::vector<std::uint32_t> cols(static_cast<std::size_t>(width));
  for (int x = 0; x < img.width; ++x)
    ++cols[static_cast<std::size_t>(x * std::int64_t{width} / img.width)];
  for (int y = 0, sy = 0; y < height; ++y) {
    std::fill(sum.begin(), sum.end(), 0u);
    int rows = 0;
    for (; sy < img.height && sy * std::int64_t{height} / img.height == y; ++sy, ++rows)
      for (int x = 0; x < img.width; ++x) {
        const std::size_t tx = static_cast<std::size_t>(x * std::int64_t{width} / img.width);
        for (int c = 0; c < img.channels; ++c) sum[tx * img.channels + c] += img.at(x, sy, c);
      }
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < img.channels; ++c) {
        const std::uint32_t n =
            cols[static_cast<std::size_t>(x)] * static_cast<std::uint32_t>(rows);
        out.at(x, y, c) = static_cast<std::uint8_t>(
            (sum[static_cast<std::size_t>(x) * img.channels + c] + n / 2) / n);
      }
  }
  return out;
}

/// Projects panoramas of one size into viewgrids of geometry G. The sampling positions and
/// weights of every view pixel are computed once, so projecting many panoramas is cheap.
template <ViewgridGeometry G>
class EquirectangularProjector {
 public:
  /// A camera of `fov_deg` (0 < fov < 180; sun360 uses 60) for panoramas of the given size.
  EquirectangularProjector(int panorama_width, int panorama_height, double fov_deg = 60.0)
      : width_(panorama_width), height_(panorama_height), fov_(fov_deg) {
    if (panorama_width < 1 || panorama_height < 1)
      throw std::invalid_argument("EquirectangularProjector: panorama size " +
                                  std::to_string(panorama_width) + " x " +
                                  std::to_string(panorama_height) + " is empty");
    if (!(fov_deg > 0 && fov_deg < 180))
      throw std::invalid_argument("EquirectangularProjector: field of view " +
                                  std::to_string(fov_deg) + " is not in (0, 180) degrees");
    taps_.reserve(static_cast<std::size_t>(G::views) * G::pixels);
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a)
        for (int y = 0; y < G::height; ++y)
          for (int x = 0; x < G::width; ++x) {
            const auto [az, el] = direction_angles(view_ray(G::azimuth_deg(a), G::elevation_deg(e),
                                                            fov_deg, G::width, x + 0.5, y + 0.5));
            taps_.push_back(tap(az, el));
          }
  }

  int panorama_width() const { return width_; }
  int panorama_height() const { return height_; }
  double fov_deg() const { return fov_; }

  /// Writes the viewgrid of `panorama` into item `item` of `out`. The panorama must have this
  /// projector's size and G::channels channels.
  void project(const Image& panorama, ViewgridBatch<G, std::uint8_t>& out, std::size_t item) const {
    check(panorama);
    if (item >= out.size())
      throw std::out_of_range("EquirectangularProjector: item " + std::to_string(item) + " of " +
                              std::to_string(out.size()));
    const std::uint8_t* src = panorama.pixels.data();
    std::uint8_t* dst = out.data() + item * static_cast<std::size_t>(G::grid_size);
    for (int v = 0; v < G::views; ++v) {
      const Tap* t = taps_.data() + static_cast<std::size_t>(v) * G::pixels;
      std::uint8_t* view = dst + static_cast<std::size_t>(v) * G::view_size;
      for (int p = 0; p < G::pixels; ++p, ++t)
        for (int c = 0; c < G::channels; ++c) {
          const float s = t->w[0] * src[t->i[0] + c] + t->w[1] * src[t->i[1] + c] +
                          t->w[2] * src[t->i[2] + c] + t->w[3] * src[t->i[3] + c];
          view[c * G::pixels + p] = static_cast<std::uint8_t>(s + 0.5f);
        }
    }
  }
  /// The viewgrid of one panorama, as a batch of one.
  ViewgridBatch<G, std::uint8_t> project(const Image& panorama) const {
    ViewgridBatch<G, std::uint8_t> out(1);
    project(panorama, out, 0);
    return out;
  }

 private:
  struct Tap {
    std::uint32_t i[4];  // byte offsets of the four neighbours (channel 0)
    float w[4];          // their bilinear weights, summing to 1
  };
  Tap tap(double az, double el) const {
    // Continuous pixel coordinates with pixel centres at integers.
    const double cx = az / 360.0 * width_ - 0.5, cy = (90.0 - el) / 180.0 * height_ - 0.5;
    const double fx0 = std::floor(cx), fy0 = std::floor(cy);
    const float fx = static_cast<float>(cx - fx0), fy = static_cast<float>(cy - fy0);
    auto wrap = [&](long x) {
      return static_cast<std::uint32_t>(((x % width_) + width_) % width_);
    };
    auto clamp = [&](long y) {
      return static_cast<std::uint32_t>(std::clamp<long>(y, 0, height_ - 1));
    };
    const std::uint32_t x0 = wrap(static_cast<long>(fx0)), x1 = wrap(static_cast<long>(fx0) + 1);
    const std::uint32_t y0 = clamp(static_cast<long>(fy0)), y1 = clamp(static_cast<long>(fy0) + 1);
    const std::uint32_t row = static_cast<std::uint32_t>(width_), c = G::channels;
    return Tap{{(y0 * row + x0) * c, (y0 * row + x1) * c, (y1 * row + x0) * c, (y1 * row + x1) * c},
               {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy}};
  }
  void check(const Image& p) const {
    p.validate("EquirectangularProjector: panorama");
    if (p.width != width_ || p.height != height_ || p.channels != G::channels)
      throw std::invalid_argument("EquirectangularProjector: expected a " + std::to_string(width_) +
                                  " x " + std::to_string(height_) + " panorama of " +
                                  std::to_string(G::channels) + " channels, got " +
                                  std::to_string(p.width) + " x " + std::to_string(p.height) +
                                  " x " + std::to_string(p.channels));
  }
  int width_, height_;
  double fov_;
  std::vector<Tap> taps_;
};

/// Projects one panorama of any size (one-off use; keep a projector to project many).
template <ViewgridGeometry G>
ViewgridBatch<G, std::uint8_t> project_panorama(const Image& panorama, double fov_deg = 60.0) {
  return EquirectangularProjector<G>(panorama.width, panorama.height, fov_deg).project(panorama);
}

}  // namespace lookaround
