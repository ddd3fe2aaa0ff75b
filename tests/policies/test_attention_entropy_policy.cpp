// Attention entropy (AME's rule): moves to the reachable unvisited view the model scores highest,
// reads the scores in the agent's frame, keeps moving once all of its reach is seen, and refuses
// a glimpse without scores.
#include <catch2/catch.hpp>
#include <limits>
#include <lookaround/policies/attention_entropy_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <vector>

using namespace lookaround;
using policies::AttentionEntropyPolicy;
using policies::Choice;

namespace attention_entropy_test {
using Sun = Geometry<4, 8, 8, 8, 1>;
using SunEnv = LookAroundEnv<Sun, paper_actions, float>;

// Scores (batch 1) that are 0 except at the given agent-frame views.
nn::Tensor<float> scores(const std::vector<std::pair<GridPosition, float>>& views) {
  nn::Tensor<float> s = nn::Tensor<float>::Zero(1, Sun::views);
  for (const auto& [p, v] : views) s(0, Sun::view_index(p.elevation, p.azimuth)) = v;
  return s;
}
}  // namespace attention_entropy_test

using namespace attention_entropy_test;

static_assert(policies::ExplorationPolicy<AttentionEntropyPolicy, SunEnv, float>);
static_assert(policies::needs_view_scores<AttentionEntropyPolicy>());
static_assert(!policies::needs_view_scores<policies::RandomPolicy>());

TEST_CASE("attention entropy moves to the highest-scored view within reach", "[policies]") {
  const ViewgridBatch<Sun, float> grid(1, 0.5f);
  SunEnv env(grid);
  env.set_known_elevation(true);
  const std::vector<GridPosition> start{{1, 3}};
  env.reset(start);
  AttentionEntropyPolicy ame;
  Rng rng(1);
  std::vector<int> action(1);
  // Agent frame: azimuth 0 is the start's (3). (1, 4) in that frame is absolute (1, 7): out of
  // reach (4 azimuth steps); (2, 1) is absolute (2, 4), reachable, and beats (0, 7) = (0, 2).
  auto s = scores({{{1, 4}, 3.0f}, {{2, 1}, 2.0f}, {{0, 7}, 1.0f}});
  ame.choose(Choice<SunEnv, float>{env, nullptr, 0, 4, &s}, action, rng);
  env.step(action);
  CHECK(env.position(0) == GridPosition{2, 4});
  // That view is seen now. From (2, 4), agent (1, 4) = absolute (1, 7) is 3 azimuth steps away,
  // still out of reach; agent (0, 7) = absolute (0, 2) is 2 elevation and 2 azimuth steps away.
  ame.choose(Choice<SunEnv, float>{env, nullptr, 1, 4, &s}, action, rng);
  env.step(action);
  CHECK(env.position(0) == GridPosition{0, 2});
}

TEST_CASE("attention entropy never stands still while a reachable view is unseen", "[policies]") {
  using G = Geometry<4, 8, 8, 8, 1>;
  const ViewgridBatch<G, float> grid(1, 0.5f);
  SunEnv env(grid);
  const std::vector<GridPosition> start{{0, 0}};
  env.reset(start);
  AttentionEntropyPolicy ame;
  Rng rng(3), draw(7);
  std::vector<int> action(1);
  nn::Tensor<float> s(1, G::views);
  for (int t = 0; t < 20; ++t) {
    for (int v = 0; v < G::views; ++v) s(0, v) = static_cast<float>(uniform01(draw));
    bool unseen = false;
    for (int a = 0; a < paper_actions::size; ++a) {
      const auto to = paper_actions::move<G>(env.position(0), a);
      unseen = unseen || !env.visited(0, to.elevation, to.azimuth);
    }
    ame.choose(Choice<SunEnv, float>{env, nullptr, t, 21, &s}, action, rng);
    const auto to = paper_actions::move<G>(env.position(0), action[0]);
    INFO("glimpse " << t + 1);
    if (unseen) CHECK_FALSE(env.visited(0, to.elevation, to.azimuth));
    CHECK_FALSE(to == env.position(0));  // the fallback keeps the camera moving
    env.step(action);
  }
}

TEST_CASE("attention entropy refuses a glimpse without scores or with wrong ones", "[policies]") {
  const ViewgridBatch<Sun, float> grid(1, 0.5f);
  SunEnv env(grid);
  const std::vector<GridPosition> start{{1, 0}};
  env.reset(start);
  AttentionEntropyPolicy ame;
  Rng rng(1);
  std::vector<int> action(1);
  CHECK_THROWS_WITH(ame.choose(Choice<SunEnv, float>{env, nullptr, 0, 4}, action, rng),
                    Catch::Contains("no view scores"));
  nn::Tensor<float> wrong = nn::Tensor<float>::Zero(1, Sun::views - 1);
  CHECK_THROWS_WITH(ame.choose(Choice<SunEnv, float>{env, nullptr, 0, 4, &wrong}, action, rng),
                    Catch::Contains("expected (1, 32)"));
  auto nan = scores({});
  nan(0, 5) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(ame.choose(Choice<SunEnv, float>{env, nullptr, 0, 4, &nan}, action, rng),
                    Catch::Contains("NaN or infinity"));
}
