#include <catch2/catch.hpp>
#include <lookaround/geometry/geometry.hpp>

using namespace lookaround;

TEST_CASE("sun360 preset has the paper's sizes and angles", "[geometry]") {
  STATIC_REQUIRE(sun360::elevations == 4);
  STATIC_REQUIRE(sun360::azimuths == 8);
  STATIC_REQUIRE(sun360::view_size == 3 * 32 * 32);
  STATIC_REQUIRE(sun360::grid_size == 4 * 8 * 3 * 32 * 32);
  STATIC_REQUIRE(sun360::scale_steps == 3);
  const double elev[] = {-67.5, -22.5, 22.5, 67.5};
  for (int i = 0; i < 4; ++i) CHECK(sun360::elevation_deg(i) == Approx(elev[i]));
  for (int j = 0; j < 8; ++j) CHECK(sun360::azimuth_deg(j) == Approx(45.0 * (j + 1)));
}

TEST_CASE("modelnet preset has the paper's sizes and angles", "[geometry]") {
  STATIC_REQUIRE(modelnet::views == 60);
  STATIC_REQUIRE(modelnet::channels == 1);
  const double elev[] = {-75, -45, -15, 15, 45, 75};
  for (int i = 0; i < 6; ++i) CHECK(modelnet::elevation_deg(i) == Approx(elev[i]));
  const auto az = modelnet::azimuth_table();
  CHECK(az[0] == Approx(20));
  CHECK(az[1] == Approx(56));
  CHECK(az[2] == Approx(92));
  CHECK(az[9] == Approx(344));
}

TEST_CASE("scale steps follow the view size", "[geometry]") {
  STATIC_REQUIRE(Geometry<2, 3, 8, 8, 1>::scale_steps == 1);
  STATIC_REQUIRE(Geometry<2, 3, 16, 16, 1>::scale_steps == 2);
  STATIC_REQUIRE(Geometry<2, 3, 64, 64, 1>::scale_steps == 4);
  STATIC_REQUIRE(detail::is_network_view_size(128));
  STATIC_REQUIRE_FALSE(detail::is_network_view_size(4));
  STATIC_REQUIRE_FALSE(detail::is_network_view_size(24));
  STATIC_REQUIRE_FALSE(detail::is_network_view_size(33));
}

TEST_CASE("view index is row-major over elevation then azimuth", "[geometry]") {
  STATIC_REQUIRE(sun360::view_index(0, 0) == 0);
  STATIC_REQUIRE(sun360::view_index(1, 0) == 8);
  STATIC_REQUIRE(sun360::view_index(3, 7) == 31);
}

TEST_CASE("the first azimuth is half a step by default, or given in degrees", "[geometry]") {
  // A type, not a double template argument: clang before 18 cannot compile those.
  STATIC_REQUIRE(Geometry<2, 7, 8, 8, 1>::azimuth_deg(0) == 180.0 / 7);
  STATIC_REQUIRE(Geometry<2, 10, 8, 8, 1>::azimuth_deg(0) == 18.0);
  STATIC_REQUIRE(Geometry<2, 8, 8, 8, 1, FirstAzimuthDeg<45>>::azimuth_deg(1) == 90.0);
  STATIC_REQUIRE(Geometry<2, 8, 8, 8, 1, FirstAzimuthDeg<-15, 2>>::azimuth_deg(0) == -7.5);
  STATIC_REQUIRE(Geometry<2, 8, 8, 8, 1, FirstAzimuthDeg<0>>::azimuth_deg(2) == 90.0);
  CHECK(Geometry<1, 4, 8, 8, 1, FirstAzimuthDeg<10>>::azimuth_table()[3] == Approx(280));
}
