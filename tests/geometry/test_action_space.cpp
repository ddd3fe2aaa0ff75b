#include <catch2/catch.hpp>
#include <lookaround/geometry/action_space.hpp>

using namespace lookaround;

TEST_CASE("5x5 actions: index <-> motion round trip, row-major from (-2,-2)", "[actions]") {
  using A = paper_actions;
  STATIC_REQUIRE(A::size == 25);
  CHECK(A::motion(0) == Motion{-2, -2});
  CHECK(A::motion(1) == Motion{-2, -1});
  CHECK(A::motion(5) == Motion{-1, -2});
  CHECK(A::motion(12) == Motion{0, 0});
  CHECK(A::motion(24) == Motion{2, 2});
  CHECK(A::no_motion() == 12);
  for (int a = 0; a < A::size; ++a) CHECK(A::index(A::motion(a)) == a);
  for (int de = -2; de <= 2; ++de)
    for (int da = -2; da <= 2; ++da) CHECK(A::motion(A::index({de, da})) == Motion{de, da});
  CHECK_THROWS_AS(A::motion(25), std::out_of_range);
  CHECK_THROWS_AS(A::motion(-1), std::out_of_range);
  CHECK_THROWS_AS(A::index({3, 0}), std::out_of_range);
}

TEST_CASE("3x5 actions of the published code", "[actions]") {
  using A = published_code_actions;
  STATIC_REQUIRE(A::size == 15);
  CHECK(A::motion(0) == Motion{-1, -2});
  CHECK(A::motion(14) == Motion{1, 2});
  CHECK(A::no_motion() == 7);
}

TEST_CASE("elevation clamps at both poles", "[actions]") {
  using A = paper_actions;
  // sun360 has elevations 0..3.
  CHECK(A::move<sun360>({0, 3}, A::index({-2, 0})) == GridPosition{0, 3});
  CHECK(A::move<sun360>({1, 3}, A::index({-2, 0})) == GridPosition{0, 3});
  CHECK(A::move<sun360>({3, 3}, A::index({2, 1})) == GridPosition{3, 4});
  CHECK(A::move<sun360>({2, 3}, A::index({2, 0})) == GridPosition{3, 3});
  CHECK(A::move<sun360>({1, 3}, A::index({1, 0})) == GridPosition{2, 3});
}

TEST_CASE("elevation wraps when the boundary rule says so", "[actions]") {
  using A = ActionSpace<5, 5, ElevationBoundary::wrap>;
  CHECK(A::move<sun360>({0, 0}, A::index({-1, 0})) == GridPosition{3, 0});
  CHECK(A::move<sun360>({3, 0}, A::index({2, 0})) == GridPosition{1, 0});
}

TEST_CASE("azimuth wraps both ways", "[actions]") {
  using A = paper_actions;
  CHECK(A::move<sun360>({1, 7}, A::index({0, 1})) == GridPosition{1, 0});
  CHECK(A::move<sun360>({1, 6}, A::index({0, 2})) == GridPosition{1, 0});
  CHECK(A::move<sun360>({1, 0}, A::index({0, -1})) == GridPosition{1, 7});
  CHECK(A::move<sun360>({1, 1}, A::index({0, -2})) == GridPosition{1, 7});
  CHECK(A::move<modelnet>({5, 9}, A::index({0, 2})) == GridPosition{5, 1});
}
