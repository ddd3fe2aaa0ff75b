#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/scenes/equirectangular.hpp>
#include <numbers>

using namespace lookaround;

namespace {

constexpr double pi = std::numbers::pi;

// A panorama whose colour encodes the direction of each pixel centre: red and blue hold the
// cosine and sine of the longitude (smooth across the wrap), green the latitude.
Image analytic_panorama(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lon = (x + 0.5) / w * 2 * pi, lat = 90.0 - (y + 0.5) / h * 180.0;
      img.at(x, y, 0) = static_cast<std::uint8_t>(std::lround(127.5 + 127.4 * std::cos(lon)));
      img.at(x, y, 2) = static_cast<std::uint8_t>(std::lround(127.5 + 127.4 * std::sin(lon)));
      img.at(x, y, 1) = static_cast<std::uint8_t>(std::lround((lat + 90.0) / 180.0 * 255.0));
    }
  return img;
}

// The direction a view pixel shows, decoded from its colour.
template <class G>
Eigen::Vector3d decoded(const ViewgridBatch<G, std::uint8_t>& vg, int e, int a, int x, int y) {
  const double c = (vg(0, e, a, 0, y, x) - 127.5) / 127.4,
               s = (vg(0, e, a, 2, y, x) - 127.5) / 127.4;
  const double lat = vg(0, e, a, 1, y, x) / 255.0 * 180.0 - 90.0;
  const double lon = std::atan2(s, c) * 180 / pi;
  return direction(lon, lat);
}

template <class G>
void check_angles(int pw, int ph, double fov) {
  const auto vg = project_panorama<G>(analytic_panorama(pw, ph), fov);
  const double pixel_deg = fov / G::width;  // one view pixel near the centre
  const int W = G::width, c = W / 2;
  // Hand formula: the centre of corner pixel (0, 0) sits (W/2 - 1/2) pixels off the axis in both
  // directions, at tan(angle) = sqrt(2) tan(fov / 2) (1 - 1 / W).
  const double corner_deg =
      std::atan(std::sqrt(2.0) * std::tan(fov * pi / 360) * (1.0 - 1.0 / W)) * 180 / pi;
  for (int e = 0; e < G::elevations; ++e)
    for (int a = 0; a < G::azimuths; ++a) {
      INFO("panorama " << pw << " x " << ph << ", view (" << e << ", " << a << ")");
      const Eigen::Vector3d axis = direction(G::azimuth_deg(a), G::elevation_deg(e));
      // Pixel (W/2, W/2) is half a pixel right of and below the axis.
      CHECK(angle_between_deg(decoded(vg, e, a, c, c), axis) < pixel_deg);
      const Eigen::Vector3d mean = decoded(vg, e, a, c - 1, c - 1) + decoded(vg, e, a, c, c - 1) +
                                   decoded(vg, e, a, c - 1, c) + decoded(vg, e, a, c, c);
      CHECK(angle_between_deg(mean, axis) < 0.5 * pixel_deg);
      for (auto [x, y] : {std::pair{0, 0}, {W - 1, 0}, {0, W - 1}, {W - 1, W - 1}})
        CHECK(std::abs(angle_between_deg(decoded(vg, e, a, x, y), axis) - corner_deg) < pixel_deg);
      // Orientation: up is higher, right is further east (checked off the poles' views).
      const auto top = direction_angles(decoded(vg, e, a, c, 0));
      const auto bottom = direction_angles(decoded(vg, e, a, c, W - 1));
      CHECK(top[1] > bottom[1]);
      if (std::abs(G::elevation_deg(e)) < 45) {
        const auto left = direction_angles(decoded(vg, e, a, 0, c));
        const auto right = direction_angles(decoded(vg, e, a, W - 1, c));
        const double east = std::remainder(right[0] - left[0], 360.0);
        CHECK(east == Approx(fov).margin(3 * pixel_deg));
      }
    }
}

}  // namespace

TEST_CASE("projection: every view looks where the geometry says", "[equirectangular]") {
  check_angles<sun360>(512, 256, 60.0);
  check_angles<sun360>(1000, 333, 60.0);  // any panorama size
  check_angles<sun360_16>(384, 192, 60.0);
  check_angles<Geometry<3, 5, 16, 16, 3, FirstAzimuthDeg<10>>>(720, 360, 90.0);
}

TEST_CASE("projection: azimuth wraps across column 0", "[equirectangular]") {
  using G = Geometry<1, 4, 8, 8, 1, FirstAzimuthDeg<0>>;  // first view centred on azimuth 0
  Image pano(64, 32, 1, 0);
  // A band over columns 62, 63, 0, 1: azimuths -11.25 to +11.25 degrees, across the seam.
  for (int y = 0; y < 32; ++y)
    for (int x : {62, 63, 0, 1}) pano.at(x, y) = 200;
  const auto vg = project_panorama<G>(pano, 90.0);
  // On the horizon a pixel's azimuth is atan(u): columns 3 and 4 are at -/+7.1 degrees, whose
  // bilinear neighbours (columns 62 and 63, 0 and 1) are all lit; column 2 is at -20.6 degrees.
  // Clamping instead of wrapping would light the left half of the view.
  for (int y = 0; y < 8; ++y) {
    CHECK(vg(0, 0, 0, 0, y, 3) == 200);
    CHECK(vg(0, 0, 0, 0, y, 4) == 200);
    for (int x : {0, 1, 2, 5, 6, 7}) CHECK(vg(0, 0, 0, 0, y, x) == 0);
  }
  CHECK(vg.view(0, 0, 2).maxCoeff() == 0);  // azimuth 180 sees none of it

  // Four columns of 90 degrees: within 45 degrees of azimuth 0, samples fall between the last
  // column (centred at 315) and the first (centred at 45), so both must contribute.
  Image tiny(4, 2, 1, 0);
  tiny.at(3, 0) = tiny.at(3, 1) = 200;
  const auto t = project_panorama<G>(tiny, 10.0);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      // Pixel x is at azimuth atan((x + 0.5 - 4) / 4 * tan 5deg), within 5 degrees of 0: its
      // weight on column 3 is 1/2 - azimuth / 90.
      const double az = std::atan((x + 0.5 - 4) / 4 * std::tan(5 * pi / 180)) * 180 / pi;
      CHECK(std::abs(t(0, 0, 0, 0, y, x) - 200 * (0.5 - az / 90)) <= 2);
    }
}

TEST_CASE("projection: bad panoramas and cameras are refused", "[equirectangular]") {
  const EquirectangularProjector<sun360> p(64, 32, 60.0);
  ViewgridBatch<sun360, std::uint8_t> out(1);
  CHECK_THROWS_WITH(p.project(Image(64, 32, 1), out, 0),
                    Catch::Contains("expected a 64 x 32 panorama of 3 channels, got 64 x 32 x 1"));
  CHECK_THROWS_WITH(p.project(Image(65, 32, 3), out, 0), Catch::Contains("got 65 x 32 x 3"));
  CHECK_THROWS_AS(p.project(Image(64, 32, 3), out, 1), std::out_of_range);
  Image broken(64, 32, 3);
  broken.pixels.pop_back();
  CHECK_THROWS_WITH(p.project(broken, out, 0), Catch::Contains("bytes do not make"));
  CHECK_THROWS_WITH(EquirectangularProjector<sun360>(64, 32, 180.0),
                    Catch::Contains("field of view"));
  CHECK_THROWS_WITH(EquirectangularProjector<sun360>(0, 32), Catch::Contains("empty"));
}

TEST_CASE("shrink_area averages blocks", "[equirectangular]") {
  Image img(4, 2, 1);
  img.pixels = {0, 10, 20, 30, 40, 50, 60, 71};
  const Image s = shrink_area(img, 2, 1);
  CHECK(s.at(0, 0) == 25);  // (0 + 10 + 40 + 50) / 4
  CHECK(s.at(1, 0) == 45);  // (20 + 30 + 60 + 71) / 4 = 45.25
  CHECK_THROWS_AS(shrink_area(img, 8, 2), std::invalid_argument);
  CHECK(recommended_panorama_width<sun360>() == 384);
}
