// The reward sidekick on hand-made tables: scores, non-maximum suppression, the rewards of an
// episode (revisits and neighbours of visited views earn nothing), the decay schedule and the
// rnd-rewards control.
#include <catch2/catch.hpp>
#include <lookaround/env/look_around_env.hpp>
#include <lookaround/sidekicks/reward_sidekick.hpp>
#include <lookaround/training/trainer_hooks.hpp>

using namespace lookaround;
using namespace lookaround::sidekicks;

namespace {
using Toy = Geometry<2, 4, 8, 8, 1>;  // 2 elevations x 4 azimuths
using ToyActions = ActionSpace<3, 3>;
using ToyEnv = LookAroundEnv<Toy, ToyActions, float>;
static_assert(training::RewardShaper<RewardSidekick<Toy>, ToyEnv>);

int view(int e, int a) {
  return Toy::view_index(e, a);
}
int action(int de, int da) {
  return ToyActions::index({de, da});
}
}  // namespace

TEST_CASE("view scores are 1 / (1000 error) min-max normalised", "[sidekicks][scores]") {
  const std::vector<double> errors{0.001, 0.002, 0.004};
  // 1/1, 1/2, 1/4 -> (s - 1/4) / (3/4) = 1, 1/3, 0.
  const auto s = view_scores(errors);
  REQUIRE(s.size() == 3);
  CHECK(s[0] == Approx(1.0));
  CHECK(s[1] == Approx(1.0 / 3.0));
  CHECK(s[2] == Approx(0.0).margin(1e-6));
  CHECK_THROWS_WITH(view_scores(std::vector<double>{0.1, std::nan("")}), Catch::Contains("finite"));
  CHECK_THROWS(view_scores(std::vector<double>{}));
}

TEST_CASE("suppression keeps the right K views (SUN360 grid, neighbourhood 1, K 4)",
          "[sidekicks][nms]") {
  constexpr int N = 4, M = 8;
  std::vector<float> s(N * M, 0.1f);
  auto at = [&](int e, int a) -> float& { return s[static_cast<std::size_t>(e * M + a)]; };
  at(1, 3) = 0.9f;   // kept first
  at(1, 4) = 0.85f;  // its neighbour: suppressed
  at(2, 0) = 0.8f;   // kept second
  at(2, 7) = 0.75f;  // neighbour of (2, 0) across the azimuth seam: suppressed
  at(3, 5) = 0.7f;   // kept third
  at(0, 5) = 0.65f;  // kept fourth: elevation 0 is not next to elevation 3 (no pole wrap)
  at(0, 0) = 0.6f;   // fifth best left: beyond K
  const auto kept = suppress_non_maxima(s, N, M, 1, 4);
  for (int e = 0; e < N; ++e)
    for (int a = 0; a < M; ++a) {
      const float v = kept[static_cast<std::size_t>(e * M + a)];
      INFO("view (" << e << ", " << a << ")");
      if ((e == 1 && a == 3) || (e == 2 && a == 0) || (e == 3 && a == 5) || (e == 0 && a == 5))
        CHECK(v == at(e, a));
      else
        CHECK(v == 0.0f);
    }
}

TEST_CASE("suppression with the ModelNet parameters and with nothing left to keep",
          "[sidekicks][nms]") {
  constexpr int N = 6, M = 10;
  std::vector<float> s(N * M, 0.0f);
  auto at = [&](int e, int a) -> float& { return s[static_cast<std::size_t>(e * M + a)]; };
  // Radius 2: (0, 0) suppresses elevations 0..2 and azimuths 8, 9, 0, 1, 2.
  at(0, 0) = 1.0f;
  at(2, 8) = 0.9f;  // suppressed (2 steps away in both directions, across the seam)
  at(3, 0) = 0.8f;  // kept: 3 elevation steps away
  at(5, 5) = 0.7f;  // kept
  at(0, 3) = 0.6f;  // kept: 3 azimuth steps from (0, 0)
  at(4, 4) = 0.5f;  // suppressed by (5, 5)
  const auto kept = suppress_non_maxima(s, N, M, 2, 6);
  int count = 0;
  for (float v : kept) count += v > 0;
  CHECK(count == 4);  // only four positive views survive, fewer than K = 6
  CHECK(kept[0] == 1.0f);
  CHECK(kept[static_cast<std::size_t>(3 * M)] == 0.8f);
  CHECK(kept[static_cast<std::size_t>(5 * M + 5)] == 0.7f);
  CHECK(kept[3] == 0.6f);
  CHECK(kept[static_cast<std::size_t>(2 * M + 8)] == 0.0f);
  CHECK(kept[static_cast<std::size_t>(4 * M + 4)] == 0.0f);
  CHECK_THROWS(suppress_non_maxima(s, N, M + 1, 2, 6));
}

TEST_CASE("a revisit, or a neighbour of a visited view, earns nothing", "[sidekicks][reward]") {
  // Map of item 0: view (0, 2) pays 1, view (1, 0) pays 0.5. Item 1 pays 0.25 at (0, 1).
  std::vector<float> maps(2 * Toy::views, 0.0f);
  maps[static_cast<std::size_t>(view(0, 2))] = 1.0f;
  maps[static_cast<std::size_t>(view(1, 0))] = 0.5f;
  maps[static_cast<std::size_t>(Toy::views + view(0, 1))] = 0.25f;
  ViewgridBatch<Toy, float> grids(1);
  ToyEnv env(grids);
  std::vector<float> r(1);
  const std::vector<std::size_t> item0{0}, item1{1};
  auto step = [&](RewardSidekick<Toy>& s, int a) {
    env.step(std::vector<int>{a});
    r[0] = 0;
    s.rewards(env, 0, r);
    return r[0];
  };

  RewardSidekickOptions o;
  o.scale = 1.0;
  o.decay = 0.5;
  o.decay_every = 10;
  SECTION("radius 0: only the same view is a revisit") {
    o.revisit_radius = 0;
    RewardSidekick<Toy> s(maps, o);
    env.reset(std::vector<GridPosition>{{0, 0}});
    s.begin_episode(env, item0, 0);
    CHECK(step(s, action(0, 1)) == 0.0f);   // (0, 1)
    CHECK(step(s, action(0, 1)) == 1.0f);   // (0, 2): its score
    CHECK(step(s, action(0, -1)) == 0.0f);  // (0, 1)
    CHECK(step(s, action(0, 1)) == 0.0f);   // (0, 2) again: nothing
    CHECK(step(s, action(1, 0)) == 0.0f);   // (1, 2)
    // A new episode pays again, scaled by the decay at epoch 10.
    env.reset(std::vector<GridPosition>{{1, 1}});
    s.begin_episode(env, item0, 10);
    CHECK(step(s, action(0, -1)) == 0.25f);  // (1, 0): 0.5 * 0.5
    // Items pick their viewgrid's map.
    env.reset(std::vector<GridPosition>{{0, 0}});
    s.begin_episode(env, item1, 0);
    CHECK(step(s, action(0, 1)) == 0.25f);
  }
  SECTION("radius 1 (published): the 3 x 3 neighbourhood of every visited view is cleared") {
    RewardSidekick<Toy> s(maps, o);
    env.reset(std::vector<GridPosition>{{0, 0}});
    s.begin_episode(env, item0, 0);         // the start clears (1, 0), next to it
    CHECK(step(s, action(1, 0)) == 0.0f);   // (1, 0)
    CHECK(step(s, action(-1, 1)) == 0.0f);  // (0, 1): clears (0, 2)
    CHECK(step(s, action(0, 1)) == 0.0f);   // (0, 2): already cleared
  }
  SECTION("a start that does not count as visited pays on a return, as published") {
    o.revisit_radius = 0;
    o.start_counts_as_visited = false;
    RewardSidekick<Toy> s(maps, o);
    env.reset(std::vector<GridPosition>{{0, 2}});
    s.begin_episode(env, item0, 0);
    CHECK(step(s, ToyActions::no_motion()) == 1.0f);
    CHECK(step(s, ToyActions::no_motion()) == 0.0f);
  }
  SECTION("bad input") {
    RewardSidekick<Toy> s(maps, o);
    env.reset(std::vector<GridPosition>{{0, 0}});
    CHECK_THROWS_WITH(s.begin_episode(env, std::vector<std::size_t>{2}, 0),
                      Catch::Contains("item 2"));
    CHECK_THROWS(s.begin_episode(env, std::vector<std::size_t>{0, 1}, 0));
    CHECK_THROWS_WITH(RewardSidekick<Toy>(std::vector<float>(Toy::views + 1, 0.0f)),
                      Catch::Contains("whole maps"));
    CHECK_THROWS_WITH(RewardSidekick<Toy>(std::vector<float>(Toy::views, 2.0f)),
                      Catch::Contains("[0, 1]"));
  }
}

TEST_CASE("the reward scale decays on its schedule", "[sidekicks][reward]") {
  RewardSidekickOptions o;
  CHECK(o.scale == Approx(0.0255));  // published 1e-4 on scores in [0, 255]
  o.scale = 2.0;
  o.decay = 0.5;
  o.decay_every = 100;
  const RewardSidekick<Toy> s(std::vector<float>(Toy::views, 0.0f), o);
  CHECK(s.scale(0) == 2.0);
  CHECK(s.scale(99) == 2.0);
  CHECK(s.scale(100) == 1.0);
  CHECK(s.scale(250) == 0.5);
  CHECK(modelnet_reward_options().neighbourhood == 2);
  CHECK(modelnet_reward_options().keep == 6);
  CHECK(sun360_reward_options().neighbourhood == 1);
  CHECK(sun360_reward_options().keep == 4);
}

TEST_CASE("reward maps from one-view tables keep the K best grid errors", "[sidekicks][reward]") {
  // One viewgrid; reconstruction from view i has error g_i on every other view and 0 on
  // itself, so its pasted grid error is 7 g_i / 8 and the ranking follows 1 / g_i.
  OneViewTables<Toy> t(1);
  const float g[8] = {0.004f, 0.001f, 0.008f, 0.008f, 0.008f, 0.008f, 0.002f, 0.008f};
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) t.error(0, i, j) = i == j ? 0.0f : g[i];
  CHECK(t.grid_error(0, 1, true) == Approx(7 * 0.001 / 8));
  CHECK(t.grid_error(0, 1, false) == Approx(7 * 0.001 / 8));
  RewardSidekickOptions o;
  o.neighbourhood = 0;
  o.keep = 2;
  const auto s = RewardSidekick<Toy>::from_tables(t, o);
  // Scores: 1/g normalised over {250, 1000, 125, 500}: view 1 -> 1, view 6 -> (500-125)/875.
  const auto m = s.map(0);
  CHECK(m[1] == Approx(1.0f));
  CHECK(m[6] == Approx(375.0f / 875.0f));
  for (int v : {0, 2, 3, 4, 5, 7}) CHECK(m[static_cast<std::size_t>(v)] == 0.0f);
}

TEST_CASE("rnd-rewards spreads each viewgrid's kept bonus evenly over its views",
          "[sidekicks][reward]") {
  // Two viewgrids with different best views; view i's error g_i everywhere but on itself.
  OneViewTables<Toy> t(2);
  const float g[2][8] = {{0.004f, 0.001f, 0.008f, 0.008f, 0.008f, 0.008f, 0.002f, 0.008f},
                         {0.008f, 0.008f, 0.008f, 0.001f, 0.008f, 0.008f, 0.008f, 0.008f}};
  for (std::size_t k = 0; k < 2; ++k)
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) t.error(k, i, j) = i == j ? 0.0f : g[k][i];
  RewardSidekickOptions o;
  o.neighbourhood = 0;
  o.keep = 2;
  const auto scored = RewardSidekick<Toy>::from_tables(t, o);
  const auto even = RewardSidekick<Toy>::uniform_from_tables(t, o);
  REQUIRE(even.size() == 2);
  // Viewgrid 0 kept 1 and 375/875 (the case above); viewgrid 1 kept view 3 alone (every other
  // view scores 0 after normalisation).
  const double want[2] = {(1.0 + 375.0 / 875.0) / 8, 1.0 / 8};
  for (std::size_t k = 0; k < 2; ++k) {
    double sum = 0;
    for (float x : scored.map(k)) sum += x;
    CHECK(sum == Approx(8 * want[k]));
    for (float x : even.map(k)) CHECK(x == Approx(want[k]));
  }
  // A first visit to any view earns the same bonus; a revisit nothing.
  ViewgridBatch<Toy, float> grids(1);
  ToyEnv env(grids);
  std::vector<float> r(1);
  const std::vector<std::size_t> item0{0};
  RewardSidekickOptions paid = o;
  paid.scale = 1.0;
  paid.revisit_radius = 0;
  RewardSidekick<Toy> s(std::vector<float>(even.map(0).begin(), even.map(0).end()), paid);
  env.reset(std::vector<GridPosition>{{0, 0}});
  s.begin_episode(env, item0, 0);
  for (int a : {action(0, 1), action(1, 0), action(0, 1), action(-1, -1)}) {
    env.step(std::vector<int>{a});
    r[0] = 0;
    s.rewards(env, 0, r);
    CHECK(r[0] == Approx(a == action(-1, -1) ? 0.0 : want[0]));  // the last returns to (0, 1)
  }
}
