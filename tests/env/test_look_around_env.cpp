#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <lookaround/env/look_around_env.hpp>
#include <vector>

using namespace lookaround;
using G = sun360_16;
using A = paper_actions;

namespace {
// Each view is filled with its own (elevation, azimuth) code so glimpses can be identified.
ViewgridBatch<G, float> coded_batch(std::size_t n) {
  ViewgridBatch<G, float> b(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a)
        b.view(i, e, a).setConstant(static_cast<float>(100 * i + 10 * e + a));
  return b;
}
}  // namespace

TEST_CASE("a scripted 4-step episode: glimpses and proprioception", "[env]") {
  const auto grids = coded_batch(1);
  LookAroundEnv<G, A> env(grids);
  const std::array<GridPosition, 1> start{{{1, 6}}};
  env.reset(start);
  CHECK(env.time() == 1);
  CHECK(env.proprioception(0) == Proprioception{0, 0, 1});
  CHECK(env.glimpse(0)[0] == 16.0f);

  const std::array<int, 1> up_right{A::index({2, 2})};  // elevation 1 -> 3, azimuth 6 -> 0
  env.step(up_right);
  CHECK(env.position(0) == GridPosition{3, 0});
  CHECK(env.proprioception(0) == Proprioception{2, 2, 3});
  CHECK(env.glimpse(0)[5] == 30.0f);

  env.step(up_right);  // clamped at the top: elevation stays 3, azimuth 0 -> 2
  CHECK(env.position(0) == GridPosition{3, 2});
  CHECK(env.proprioception(0) == Proprioception{0, 2, 3});

  const std::array<int, 1> down_left{A::index({-2, -1})};
  env.step(down_left);
  CHECK(env.position(0) == GridPosition{1, 1});
  CHECK(env.proprioception(0) == Proprioception{-2, -1, 1});
  CHECK(env.time() == 4);
  CHECK(env.agent_position(0) == GridPosition{1, 3});

  int seen = 0;
  for (int e = 0; e < 4; ++e)
    for (int a = 0; a < 8; ++a) seen += env.visited(0, e, a);
  CHECK(seen == 4);
  CHECK(env.visited(0, 1, 6));
  CHECK(env.visited(0, 3, 0));
  CHECK(env.visited(0, 3, 2));
  CHECK(env.visited(0, 1, 1));
  CHECK(env.visited_in_agent_frame(0, 1, 0));  // the start is agent azimuth 0
  CHECK_FALSE(env.visited(0, 0, 0));
}

TEST_CASE("the target is the ground truth rolled by the start azimuth", "[env]") {
  const auto grids = coded_batch(2);
  LookAroundEnv<G, A> env(grids);
  const std::array<GridPosition, 2> starts{{{0, 0}, {2, 5}}};
  env.reset(starts);
  std::vector<float> t(2 * G::grid_size);
  env.targets(t.data());
  CHECK(t[G::view_index(1, 3) * G::view_size] == 13.0f);
  // Item 1 started at azimuth 5: agent azimuth 0 is absolute 5, agent 4 is absolute 1.
  const float* t1 = t.data() + G::grid_size;
  CHECK(t1[G::view_index(2, 0) * G::view_size] == 125.0f);
  CHECK(t1[G::view_index(0, 4) * G::view_size + 7] == 101.0f);
  CHECK(t1[G::view_index(3, 3) * G::view_size] == 100 + 30 + 0);
}

TEST_CASE("glimpses of the whole batch, seeded resets, bad input", "[env]") {
  const auto grids = coded_batch(3);
  LookAroundEnv<G, A> env(grids);
  Rng rng1(42), rng2(42);
  env.reset(rng1);
  std::vector<GridPosition> first;
  for (std::size_t i = 0; i < 3; ++i) first.push_back(env.start(i));
  env.reset(rng2);
  for (std::size_t i = 0; i < 3; ++i) CHECK(env.start(i) == first[i]);

  std::vector<float> g(3 * G::view_size);
  env.glimpses(g.data());
  for (std::size_t i = 0; i < 3; ++i) {
    const GridPosition p = env.position(i);
    CHECK(g[i * G::view_size + 11] == static_cast<float>(100 * i + 10 * p.elevation + p.azimuth));
  }
  const std::array<int, 2> too_few{0, 0};
  CHECK_THROWS_AS(env.step(too_few), std::invalid_argument);
  const std::array<int, 3> bad_action{0, 25, 0};
  CHECK_THROWS_AS(env.step(bad_action), std::out_of_range);
  const std::array<GridPosition, 3> bad_start{{{0, 0}, {4, 0}, {0, 0}}};
  CHECK_THROWS_AS(env.reset(bad_start), std::out_of_range);
  LookAroundEnv<G, A> fresh(grids);
  const std::array<int, 3> ok{0, 0, 0};
  CHECK_THROWS_AS(fresh.step(ok), std::logic_error);
}

TEST_CASE("unknown elevation: the target is rolled in elevation and azimuth from every start",
          "[env]") {
  const auto grids = coded_batch(1);
  LookAroundEnv<G, A> env(grids);
  CHECK(env.known_elevation());
  std::vector<float> t(G::grid_size), back(G::grid_size);
  for (int e0 = 0; e0 < G::elevations; ++e0)
    for (int a0 = 0; a0 < G::azimuths; ++a0) {
      const std::array<GridPosition, 1> start{{{e0, a0}}};
      env.reset(start);
      for (const bool known : {true, false}) {
        env.set_known_elevation(known);
        env.target(0, t.data());
        // View (i, j) of the target holds view (e0 + i mod N, a0 + j mod M), or (i, a0 + j mod
        // M) while the elevation is known.
        for (int i = 0; i < G::elevations; ++i)
          for (int j = 0; j < G::azimuths; ++j) {
            const int e = known ? i : (e0 + i) % G::elevations;
            const int a = (a0 + j) % G::azimuths;
            CHECK(t[G::view_index(i, j) * G::view_size + 5] == static_cast<float>(10 * e + a));
          }
        env.to_absolute(0, t.data(), back.data());
        CHECK(std::equal(back.begin(), back.end(), grids.grid(0).data()));
        // The start view is elevation 0 of the agent's frame only while the elevation is unknown.
        CHECK(env.proprioception(0).elevation == (known ? e0 : 0));
        CHECK(env.agent_position(0) == GridPosition{known ? e0 : 0, 0});
        CHECK(env.visited_in_agent_frame(0, known ? e0 : 0, 0));
      }
    }
}

TEST_CASE("unknown elevation: proprioception and visits follow the start-relative frame", "[env]") {
  const auto grids = coded_batch(1);
  LookAroundEnv<G, A> env(grids);
  env.set_known_elevation(false);
  const std::array<GridPosition, 1> start{{{2, 6}}};
  env.reset(start);
  const std::array<int, 1> up_right{A::index({2, 2})};  // elevation 2 -> 3 (clamped), 6 -> 0
  env.step(up_right);
  CHECK(env.position(0) == GridPosition{3, 0});
  // The realized motion as when the elevation is known; the elevation is 3 - 2 = 1.
  CHECK(env.proprioception(0) == Proprioception{1, 2, 1});
  CHECK(env.agent_position(0) == GridPosition{1, 2});
  const std::array<int, 1> down{A::index({-2, 0})};  // 3 -> 1: agent elevation 1 - 2 = -1 = 3
  env.step(down);
  CHECK(env.proprioception(0) == Proprioception{-2, 0, 3});
  CHECK(env.to_agent_frame(0, {1, 0}) == GridPosition{3, 2});
  CHECK(env.visited_in_agent_frame(0, 3, 2));
  CHECK(env.visited_in_agent_frame(0, 1, 2));
  CHECK_FALSE(env.visited_in_agent_frame(0, 2, 2));
  // The glimpse is the absolute view, whatever the frame.
  CHECK(env.glimpse(0)[0] == 10.0f);
}
