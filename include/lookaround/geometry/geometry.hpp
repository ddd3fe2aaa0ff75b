// Geometry: the compile-time shape of a viewgrid (N elevations x M azimuths of C x H x W views)
// and its angle tables, plus the paper's two presets.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>

namespace lookaround {

namespace detail {
// True when n = 4 * 2^k with k >= 1: the decoder starts from 4x4 and doubles, the encoder
// pools (kernel 3, stride 2) down to 3x3, so both depths follow from the view size.
constexpr bool is_network_view_size(int n) {
  if (n < 8) return false;
  while (n > 4) {
    if (n % 2 != 0) return false;
    n /= 2;
  }
  return n == 4;
}
constexpr int log2_exact(int n) {
  int k = 0;
  while (n > 1) {
    n /= 2;
    ++k;
  }
  return k;
}
}  // namespace detail

/// First azimuth of a Geometry: half an azimuth step, 180 / M degrees (the default).
/// A type rather than a `double` template argument, which clang before 18 does not support.
struct HalfAzimuthStep {
  template <int Azimuths>
  static constexpr double degrees() {
    return 180.0 / Azimuths;
  }
};

/// First azimuth of a Geometry: Numerator / Denominator degrees (FirstAzimuthDeg<45> is 45).
template <int Numerator, int Denominator = 1>
struct FirstAzimuthDeg {
  static_assert(Denominator > 0, "FirstAzimuthDeg: the denominator must be positive");
  template <int Azimuths>
  static constexpr double degrees() {
    return static_cast<double>(Numerator) / Denominator;
  }
};

/// Compile-time viewgrid geometry.
///
/// Elevations are evenly spaced band centres over [-90, 90] degrees: -90 + 180 (i + 1/2) / N.
/// Azimuths are evenly spaced: first + 360 j / M. The default first azimuth is half a step,
/// 180 / M; the presets give theirs in degrees: ModelNet FirstAzimuthDeg<20> (20, 56, ..., 344),
/// SUN360 FirstAzimuthDeg<45>, a full step (45, ..., 360).
template <int Elevations, int Azimuths, int Height, int Width, int Channels,
          class FirstAzimuth = HalfAzimuthStep>
struct Geometry {
  static_assert(Elevations > 0, "Geometry: the number of elevations must be positive");
  static_assert(Azimuths > 0, "Geometry: the number of azimuths must be positive");
  static_assert(Channels > 0, "Geometry: the number of channels must be positive");
  static_assert(Height > 0 && Width > 0, "Geometry: the view size must be positive");
  static_assert(Height == Width,
                "Geometry: views must be square (the network pools and "
                "up-samples both axes together)");
  static_assert(detail::is_network_view_size(Height),
                "Geometry: the view size must be 4 * 2^k with k >= 1 (8, 16, 32, 64, ...) so that "
                "the encoder can pool it to 3x3 and the decoder can up-sample 4x4 to it");

  static constexpr int elevations = Elevations;                ///< N
  static constexpr int azimuths = Azimuths;                    ///< M
  static constexpr int height = Height;                        ///< H
  static constexpr int width = Width;                          ///< W
  static constexpr int channels = Channels;                    ///< C
  static constexpr int views = Elevations * Azimuths;          ///< N * M
  static constexpr int pixels = Height * Width;                ///< H * W
  static constexpr int view_size = Channels * Height * Width;  ///< C * H * W
  static constexpr int grid_size = views * view_size;          ///< N * M * C * H * W
  /// Number of (kernel 3, stride 2) poolings that take the view to 3x3, and of stride-2
  /// up-convolutions that take 4x4 back to the view size.
  static constexpr int scale_steps = detail::log2_exact(Height / 4);

  static constexpr double elevation_deg(int i) { return -90.0 + 180.0 * (i + 0.5) / Elevations; }
  static constexpr double azimuth_deg(int j) {
    return FirstAzimuth::template degrees<Azimuths>() + 360.0 * j / Azimuths;
  }

  static constexpr std::array<double, Elevations> elevation_table() {
    std::array<double, Elevations> t{};
    for (int i = 0; i < Elevations; ++i) t[static_cast<std::size_t>(i)] = elevation_deg(i);
    return t;
  }
  static constexpr std::array<double, Azimuths> azimuth_table() {
    std::array<double, Azimuths> t{};
    for (int j = 0; j < Azimuths; ++j) t[static_cast<std::size_t>(j)] = azimuth_deg(j);
    return t;
  }
  /// Flat view index of (elevation, azimuth), row-major as in the published files.
  static constexpr int view_index(int elevation, int azimuth) {
    return elevation * Azimuths + azimuth;
  }
};

/// SUN360 scenes: 4 x 8 views of 3 x 32 x 32, 60 degree camera, azimuths 45, 90, ..., 360.
using sun360 = Geometry<4, 8, 32, 32, 3, FirstAzimuthDeg<45>>;
/// ModelNet objects: 6 x 10 grayscale views of 32 x 32, azimuths 20, 56, ..., 344.
using modelnet = Geometry<6, 10, 32, 32, 1, FirstAzimuthDeg<20>>;

/// Smaller variants for quick experiments (same angles, 16 x 16 views).
using sun360_16 = Geometry<4, 8, 16, 16, 3, FirstAzimuthDeg<45>>;
using modelnet_16 = Geometry<6, 10, 16, 16, 1, FirstAzimuthDeg<20>>;

/// What a geometry type must provide; every template in the library is constrained on it.
template <class G>
concept ViewgridGeometry = requires {
  { G::elevations } -> std::convertible_to<int>;
  { G::azimuths } -> std::convertible_to<int>;
  { G::height } -> std::convertible_to<int>;
  { G::width } -> std::convertible_to<int>;
  { G::channels } -> std::convertible_to<int>;
  { G::view_size } -> std::convertible_to<int>;
  { G::grid_size } -> std::convertible_to<int>;
  { G::elevation_deg(0) } -> std::convertible_to<double>;
  { G::azimuth_deg(0) } -> std::convertible_to<double>;
};

}  // namespace lookaround
