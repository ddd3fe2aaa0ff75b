// The stopping rule on a tiny geometry: +inf stops after the first glimpse with no motion, 0 runs
// the whole budget, a stopped episode's record ends at its stop with the error the fixed-T
// evaluation has at that glimpse, and bad thresholds are refused by name.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <lookaround/core/communicator.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/stopping/stopping_episodes.hpp>
#include <set>

using namespace lookaround;

namespace {
using StopG = Geometry<2, 3, 8, 8, 1>;
using StopModel = model::LookAroundModel<StopG, paper_actions, float>;
using StopEnv = LookAroundEnv<StopG, paper_actions, float>;
constexpr std::array<double, 1> stop_mean{128.0};
constexpr double inf = std::numeric_limits<double>::infinity();

ViewgridBatch<StopG, std::uint8_t> stop_grids(std::size_t n) {
  ViewgridBatch<StopG, std::uint8_t> b(n);
  Rng rng(5);
  for (std::size_t k = 0; k < n * StopG::grid_size; ++k)
    b.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return b;
}
StopModel stop_model() {
  StopModel m;
  Rng rng(4);
  m.reset_parameters(rng);
  m.set_training(false);
  return m;
}
stopping::ErrorHead<float> stop_head() {
  stopping::ErrorHead<float> h(stopping::error_feature_width<StopModel>, 16);
  Rng rng(8);
  h.reset_parameters(rng, -3.0);
  return h;
}
// Moves at random and counts its calls: each call is one motion of the batch.
struct CountingPolicy {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  int* calls;
  void choose(const policies::Choice<StopEnv, float>&, std::span<int> actions, Rng& rng) {
    ++*calls;
    for (int& a : actions) a = uniform_int(rng, paper_actions::size);
  }
};
int visited_views(const StopEnv& env, std::size_t i) {
  int n = 0;
  for (int e = 0; e < StopG::elevations; ++e)
    for (int a = 0; a < StopG::azimuths; ++a) n += env.visited(i, e, a) ? 1 : 0;
  return n;
}
}  // namespace

TEST_CASE("a threshold of +inf stops after the first glimpse: no motion follows", "[stopping]") {
  StopModel m = stop_model();
  const auto head = stop_head();
  const auto data = stop_grids(3);
  const auto batch = preprocess<float>(data, stop_mean);
  StopEnv env(batch);
  env.reset(std::vector<GridPosition>{{0, 0}, {1, 2}, {0, 1}});
  int calls = 0;
  CountingPolicy policy{&calls};
  Rng rng(1);
  stopping::BatchEpisodes b;
  stopping::run_batch(m, &head, env, policy, rng, 4, {inf}, b);
  CHECK(calls == 0);  // a stop is never a motion
  CHECK(b.ran == 1);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(visited_views(env, i) == 1);  // no later glimpse either
    const auto e = stopping::episode_of(b, 0, i, 0);
    CHECK(e.glimpses == 1);
    CHECK(e.actions.empty());
    CHECK(e.error == b.errors[i][0]);
    CHECK(e.estimates.size() == 1);
  }
}

TEST_CASE("a threshold of 0 uses every glimpse of the budget", "[stopping]") {
  StopModel m = stop_model();
  const auto head = stop_head();
  const auto data = stop_grids(2);
  const auto batch = preprocess<float>(data, stop_mean);
  StopEnv env(batch);
  env.reset(std::vector<GridPosition>{{0, 0}, {1, 1}});
  int calls = 0;
  CountingPolicy policy{&calls};
  Rng rng(2);
  stopping::BatchEpisodes b;
  stopping::run_batch(m, &head, env, policy, rng, 5, {0.0, inf}, b);
  CHECK(calls == 4);
  CHECK(b.ran == 5);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto all = stopping::episode_of(b, 0, i, 0);
    CHECK(all.glimpses == 5);
    CHECK(all.actions.size() == 4);
    CHECK(all.error == b.errors[i][4]);
    for (double e : all.estimates) CHECK(e > 0);          // exp of the head: 0 is never reached
    const auto first = stopping::episode_of(b, 1, i, 0);  // +inf beside it
    CHECK(first.glimpses == 1);
    CHECK(first.actions.empty());
  }
}

TEST_CASE("a stopped episode ends at its stop with the fixed-T error there", "[stopping]") {
  StopModel m = stop_model();
  const auto head = stop_head();
  const auto data = stop_grids(4);
  constexpr int T = 4;
  stopping::StoppingOptions so;
  so.budget = T;
  so.batch_size = 5;  // 24 episodes, a partial last batch
  so.seed = 3;
  // Every estimate of every glimpse, to put a threshold inside their range.
  const auto full =
      stopping::evaluate_stopping(m, head, data, stop_mean, policies::RandomPolicy{}, {0.0}, so);
  std::vector<double> all;
  for (const auto& e : full.episodes[0])
    all.insert(all.end(), e.estimates.begin(), e.estimates.end());
  REQUIRE(all.size() == 4 * StopG::views * T);
  std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
  const double threshold = all[all.size() / 2];
  const auto stopped = stopping::evaluate_stopping(m, head, data, stop_mean,
                                                   policies::RandomPolicy{}, {threshold}, so);
  // The fixed-T evaluation of the same episodes (same batches, same per-batch streams).
  evaluation::EvaluationOptions eo;
  eo.episode_length = T;
  eo.batch_size = so.batch_size;
  eo.seed = so.seed;
  eo.communicator = &local_communicator();
  const auto fixed = evaluation::evaluate_errors(m, data, stop_mean, policies::RandomPolicy{}, eo);
  REQUIRE(stopped.viewgrids == 4);
  REQUIRE(stopped.starts == StopG::views);
  std::set<int> stops;
  for (std::size_t v = 0; v < 4; ++v)
    for (int s = 0; s < StopG::views; ++s) {
      const auto& e = stopped.episodes[0][v * StopG::views + static_cast<std::size_t>(s)];
      INFO("viewgrid " << v << " start " << s << " stopped at " << e.glimpses);
      stops.insert(e.glimpses);
      REQUIRE(e.glimpses >= 1);
      REQUIRE(e.glimpses <= T);
      CHECK(e.start_view == fixed.start_views[fixed.episode(v, s)]);
      // The first glimpse at or under the threshold, or the budget.
      REQUIRE(e.estimates.size() == static_cast<std::size_t>(e.glimpses));
      for (int t = 0; t + 1 < e.glimpses; ++t)
        CHECK(e.estimates[static_cast<std::size_t>(t)] > threshold);
      if (e.glimpses < T) CHECK(e.estimates.back() <= threshold);
      // Its record ends at the stop: glimpses - 1 motions, the fixed-T episode's first ones.
      REQUIRE(e.actions.size() == static_cast<std::size_t>(e.glimpses - 1));
      for (int t = 0; t + 1 < e.glimpses; ++t)
        CHECK(e.actions[static_cast<std::size_t>(t)] ==
              fixed.actions[fixed.episode(v, s) * (T - 1) + static_cast<std::size_t>(t)]);
      // Its final error is the reconstruction error after that glimpse.
      CHECK(e.error == fixed.at(v, s, e.glimpses - 1));
      // The same episode under threshold 0 ran on, moving the same way.
      const auto& longer = full.episodes[0][v * StopG::views + static_cast<std::size_t>(s)];
      CHECK(longer.glimpses == T);
      CHECK(longer.error == fixed.at(v, s, T - 1));
    }
  CHECK(stops.size() >= 2);  // the threshold splits the episodes
}

TEST_CASE("bad thresholds are refused by name", "[stopping]") {
  using stopping::ThresholdList;
  CHECK_THROWS_WITH(stopping::check_threshold(std::nan("")), Catch::Contains("NaN"));
  CHECK_THROWS_WITH(stopping::check_threshold(-1.0), Catch::Contains(">= 0"));
  CHECK(stopping::check_threshold(inf) == inf);
  CHECK_THROWS_WITH(ThresholdList::parse("4,nan"),
                    Catch::Contains("'nan'") && Catch::Contains("NaN"));
  CHECK_THROWS_WITH(ThresholdList::parse("4,-2"), Catch::Contains("'-2'"));
  CHECK_THROWS_WITH(ThresholdList::parse("4,x"), Catch::Contains("'x'"));
  CHECK_THROWS_WITH(ThresholdList::parse("4,,6"), Catch::Contains("--stopping"));
  CHECK_THROWS_WITH(ThresholdList::parse(""), Catch::Contains("--stopping"));
  const auto ok = ThresholdList::parse("4,6.5,8");
  CHECK_FALSE(ok.automatic);
  CHECK(ok.values == std::vector<double>{4, 6.5, 8});
  CHECK(ThresholdList::parse("auto").automatic);
  CHECK(stopping::stop_glimpse({5, 3, 1}, 3) == 2);
  CHECK(stopping::stop_glimpse({5, 3, 1}, 0) == 3);
  CHECK_THROWS_WITH(stopping::stop_glimpse({5, 3}, std::nan("")), Catch::Contains("NaN"));
  // The episode runner refuses them too, before any glimpse.
  StopModel m = stop_model();
  const auto head = stop_head();
  const auto batch = preprocess<float>(stop_grids(1), stop_mean);
  StopEnv env(batch);
  env.reset(std::vector<GridPosition>{{0, 0}});
  int calls = 0;
  CountingPolicy policy{&calls};
  Rng rng(1);
  stopping::BatchEpisodes b;
  CHECK_THROWS_WITH(stopping::run_batch(m, &head, env, policy, rng, 3, {std::nan("")}, b),
                    Catch::Contains("NaN"));
  CHECK_THROWS_WITH(stopping::run_batch(m, &head, env, policy, rng, 3, {-0.5}, b),
                    Catch::Contains(">= 0"));
  CHECK(calls == 0);
}
