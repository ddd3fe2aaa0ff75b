#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/position_embedding.hpp>
#include <support/fixture.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("sin-cos position embeddings by hand", "[nn][position_embedding]") {
  SECTION("one coordinate: sines then cosines at 1 / 10000^(2i/d)") {
    double out[8];
    nn::sincos_embed_1d(3.0, 8, out);
    for (int i = 0; i < 4; ++i) {
      const double w = std::pow(10000.0, -2.0 * i / 8);
      CHECK(out[i] == Approx(std::sin(3 * w)).epsilon(1e-14));
      CHECK(out[4 + i] == Approx(std::cos(3 * w)).epsilon(1e-14));
    }
  }
  SECTION("2-D, MAE's order: the first half is the column, the second the row") {
    const auto pe = nn::sincos_position_embedding_2d<double>(8, 2, 3);
    REQUIRE(pe.rows() == 6);
    REQUIRE(pe.cols() == 8);
    double row1[4], col2[4];
    nn::sincos_embed_1d(1.0, 4, row1);
    nn::sincos_embed_1d(2.0, 4, col2);
    for (int j = 0; j < 4; ++j) {  // token 1 * 3 + 2: row 1, column 2
      CHECK(pe(5, j) == Approx(col2[j]).epsilon(1e-14));
      CHECK(pe(5, 4 + j) == Approx(row1[j]).epsilon(1e-14));
    }
    // Tokens of one column share the first half, tokens of one row the second.
    CHECK(pe.row(1).head(4) == pe.row(4).head(4));
    CHECK(pe.row(1).head(4) != pe.row(2).head(4));
    CHECK(pe.row(3).tail(4) == pe.row(5).tail(4));
    CHECK(pe.row(0).tail(4) != pe.row(3).tail(4));
  }
  SECTION("four coordinates: a quarter each for elevation, azimuth, patch row, column") {
    const auto pe = nn::viewgrid_position_embedding<double>(16, 2, 3, 2, 2);
    REQUIRE(pe.rows() == 2 * 3 * 2 * 2);
    const Eigen::Index t = ((1 * 3 + 2) * 2 + 0) * 2 + 1;  // elevation 1, azimuth 2, row 0, col 1
    const double coord[4] = {1, 2, 0, 1};
    for (int q = 0; q < 4; ++q) {
      double e[4];
      nn::sincos_embed_1d(coord[q], 4, e);
      for (int j = 0; j < 4; ++j) CHECK(pe(t, 4 * q + j) == Approx(e[j]).epsilon(1e-14));
    }
  }
  SECTION("bad dimensions, grids and coordinates are refused") {
    CHECK_THROWS_WITH(nn::sincos_position_embedding_2d<float>(6, 2, 2),
                      Catch::Contains("sincos_position_embedding: dimension 6 is not a positive "
                                      "multiple of 2 x 2 coordinates"));
    CHECK_THROWS_WITH(nn::viewgrid_position_embedding<float>(12, 2, 2, 2, 2),
                      Catch::Contains("dimension 12 is not a positive multiple of 2 x 4"));
    CHECK_THROWS_WITH(nn::sincos_position_embedding_2d<float>(8, 0, 2),
                      Catch::Contains("sincos_position_embedding_2d: grid 0x2 is empty"));
    CHECK_THROWS_WITH(nn::viewgrid_position_embedding<float>(8, 4, 0, 2, 2),
                      Catch::Contains("viewgrid_position_embedding: 4x0 views"));
    nn::Tensor<double> coords(1, 2);
    coords << 1.0, std::nan("");
    CHECK_THROWS_WITH(nn::sincos_position_embedding<float>(8, coords),
                      Catch::Contains("a coordinate is not finite"));
  }
}

TEST_CASE("sin-cos position embeddings match MAE's numpy code", "[nn][position_embedding]") {
  const Fixture f(fixture_path("nn/position_embedding.lkfx"));
  const double e16 = max_relative_error(nn::sincos_position_embedding_2d<float>(16, 4, 4),
                                        f["mae_16_4x4"].as_batch<float>());
  const double e192 = max_relative_error(nn::sincos_position_embedding_2d<float>(192, 3, 5),
                                         f["mae_192_3x5"].as_batch<float>());
  const double e4 = max_relative_error(nn::viewgrid_position_embedding<float>(64, 4, 8, 2, 3),
                                       f["viewgrid_64_4x8x2x3"].as_batch<float>());
  INFO("max relative error vs numpy: 2-D 16 " << e16 << ", 2-D 192 " << e192 << ", viewgrid 64 "
                                              << e4);
  CHECK(e16 <= 1e-6);
  CHECK(e192 <= 1e-6);
  CHECK(e4 <= 1e-6);
}
