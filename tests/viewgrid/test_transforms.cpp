#include <catch2/catch.hpp>
#include <lookaround/viewgrid/transforms.hpp>

using namespace lookaround;
using Grid = Geometry<2, 4, 8, 8, 2>;

TEST_CASE("channel mean and preprocessing of known pixels", "[transforms]") {
  ViewgridBatch<Grid, std::uint8_t> b(1);
  // Channel 0 is 10 everywhere, channel 1 is 200 everywhere except one view at 0.
  for (int e = 0; e < 2; ++e)
    for (int a = 0; a < 4; ++a) {
      b.channel(0, e, a, 0).setConstant(10);
      b.channel(0, e, a, 1).setConstant(a == 3 && e == 1 ? 0 : 200);
    }
  const auto mean = channel_mean(b);
  CHECK(mean[0] == Approx(10.0));
  CHECK(mean[1] == Approx(200.0 * 7 / 8));
  const auto p = preprocess<float>(b, mean);
  CHECK(p(0, 0, 0, 0, 5, 5) == Approx(0.0f));
  CHECK(p(0, 0, 0, 1, 0, 0) == Approx((200.0 - 175.0) / 255.0));
  CHECK(p(0, 1, 3, 1, 0, 0) == Approx(-175.0 / 255.0));
  const std::array<double, 2> zero{0.0, 0.0};
  const auto q = preprocess<double>(b, zero);
  CHECK(q(0, 1, 2, 1, 3, 3) == Approx(200.0 / 255.0));
  const auto back = deprocess(p, mean);
  CHECK(back.storage() == b.storage());
}

TEST_CASE("preprocess_into selects and preprocesses into a reused buffer, as preprocess does",
          "[transforms]") {
  ViewgridBatch<Grid, std::uint8_t> b(5);
  std::uint8_t* p = b.data();
  for (std::size_t i = 0; i < b.size() * Grid::grid_size; ++i)
    p[i] = static_cast<std::uint8_t>((i * 37 + i / 7) % 256);
  const std::array<double, 2> mean{101.3, 17.9};
  const std::vector<std::size_t> items{4, 1, 1};
  ViewgridBatch<Grid, float> out(7, 5.0f);  // larger than needed: shrinks to 3
  preprocess_into(b, items, mean, out);
  const auto expected = preprocess<float>(b.select(items), mean);
  REQUIRE(out.size() == 3);
  CHECK(out.storage() == expected.storage());  // bit for bit
  // Reused for a batch of another size and other items.
  preprocess_into(b, std::vector<std::size_t>{0, 2, 3, 4}, mean, out);
  CHECK(out.size() == 4);
  CHECK(out.storage() == preprocess<float>(b.select({0, 2, 3, 4}), mean).storage());
  CHECK_THROWS_AS(preprocess_into(b, std::vector<std::size_t>{5}, mean, out), std::out_of_range);
}

TEST_CASE("roll by the start azimuth puts the first glimpse at azimuth 0", "[transforms]") {
  ViewgridBatch<Grid, float> b(1);
  for (int e = 0; e < 2; ++e)
    for (int a = 0; a < 4; ++a) b.view(0, e, a).setConstant(static_cast<float>(10 * e + a));
  ViewgridBatch<Grid, float> out(1);
  roll_azimuth<Grid>(b.data(), 3, out.data());
  // Agent azimuth a is absolute azimuth (a + 3) mod 4.
  CHECK(out(0, 0, 0, 0, 0, 0) == 3.0f);
  CHECK(out(0, 0, 1, 0, 0, 0) == 0.0f);
  CHECK(out(0, 0, 2, 1, 7, 7) == 1.0f);
  CHECK(out(0, 1, 3, 0, 0, 0) == 12.0f);
  roll_azimuth<Grid>(b.data(), 0, out.data());
  CHECK(out.storage() == b.storage());
  CHECK(agent_azimuth<Grid>(3, 3) == 0);
  CHECK(agent_azimuth<Grid>(1, 3) == 2);
  CHECK_THROWS_AS(roll_azimuth<Grid>(b.data(), 1, b.data()), std::invalid_argument);
}
