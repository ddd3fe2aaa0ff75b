#include <catch2/catch.hpp>
#include <lookaround/viewgrid/viewgrid_batch.hpp>

using namespace lookaround;
using G = Geometry<2, 3, 8, 8, 2>;

TEST_CASE("batch layout is (count, N, M, C, H, W)", "[viewgrid]") {
  ViewgridBatch<G, float> b(2);
  CHECK(b.size() == 2);
  b(1, 1, 2, 1, 3, 4) = 7.0f;
  const std::size_t flat = ((((1 * 2 + 1) * 3 + 2) * 2 + 1) * 8 + 3) * 8 + 4;
  CHECK(b.data()[flat] == 7.0f);
  CHECK(b.view(1, 1, 2)[(1 * 8 + 3) * 8 + 4] == 7.0f);
  CHECK(b.channel(1, 1, 2, 1)(3, 4) == 7.0f);
  CHECK(b.grid(1)[flat - G::grid_size] == 7.0f);
}

TEST_CASE("maps write through without copying", "[viewgrid]") {
  ViewgridBatch<G, float> b(1);
  b.view(0, 0, 1).setConstant(2.0f);
  CHECK(b(0, 0, 1, 0, 0, 0) == 2.0f);
  CHECK(b(0, 0, 1, 1, 7, 7) == 2.0f);
  CHECK(b(0, 0, 0, 1, 7, 7) == 0.0f);
  CHECK(b(0, 0, 2, 0, 0, 0) == 0.0f);
  CHECK(b.view(0, 0, 1).data() == b.data() + G::view_size);
}

TEST_CASE("push_back, select and bad sizes", "[viewgrid]") {
  ViewgridBatch<G, std::uint8_t> b;
  Eigen::Array<int, G::grid_size, 1> g;
  g.setConstant(3);
  b.push_back(g);
  g.setConstant(9);
  b.push_back(g);
  REQUIRE(b.size() == 2);
  const auto s = b.select({1, 0, 1});
  CHECK(s.size() == 3);
  CHECK(s(0, 0, 0, 0, 0, 0) == 9);
  CHECK(s(1, 1, 2, 1, 7, 7) == 3);
  CHECK_THROWS_AS(b.grid(2), std::out_of_range);
  Eigen::ArrayXi wrong(5);
  CHECK_THROWS_AS(b.push_back(wrong), std::invalid_argument);
  CHECK_THROWS_AS((ViewgridBatch<G, float>(2, std::vector<float>(10))), std::invalid_argument);
}
