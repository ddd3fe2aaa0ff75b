// Peek-saliency: moves to the most salient reachable view, never revisits while an unvisited
// reachable view exists, breaks ties by action index, and scores each viewgrid once.
#include <catch2/catch.hpp>
#include <lookaround/policies/peek_saliency_policy.hpp>
#include <set>
#include <vector>

using namespace lookaround;
using policies::Choice;
using policies::PeekSaliencyPolicy;

namespace {
template <class G>
using Env = LookAroundEnv<G, paper_actions, float>;
using Sun = Geometry<4, 8, 8, 8, 1>;

// A uniform gray viewgrid with a bright 4 x 4 square of the given contrast in some views.
ViewgridBatch<Sun, float> spots(const std::vector<std::pair<GridPosition, float>>& views) {
  ViewgridBatch<Sun, float> g(1, 0.4f);
  for (const auto& [p, contrast] : views)
    for (int y = 2; y < 6; ++y)
      for (int x = 2; x < 6; ++x) g(0, p.elevation, p.azimuth, 0, y, x) = 0.4f + contrast;
  return g;
}
}  // namespace

static_assert(policies::ExplorationPolicy<PeekSaliencyPolicy, Env<Sun>, float>);
// Copy-list-initialisable from {}, as the Trainer's `Explore explore = {}` needs.
[[maybe_unused]] static PeekSaliencyPolicy from_braces() {
  return {};
}

TEST_CASE("peek-saliency moves to the most salient view within reach", "[policies][saliency]") {
  // (1, 4) is the most salient view but out of reach from (1, 0) (azimuth steps are at most 2);
  // (2, 7) beats (1, 1) among the reachable ones.
  const auto grid = spots({{{1, 4}, 0.5f}, {{2, 7}, 0.3f}, {{1, 1}, 0.1f}});
  Env<Sun> env(grid);
  const std::vector<GridPosition> start{{1, 0}};
  env.reset(start);
  PeekSaliencyPolicy peek;
  Rng rng(1);
  std::vector<int> action(1);
  peek.choose(Choice<Env<Sun>, float>{env, nullptr, 0, 4}, action, rng);
  const auto& s = peek.view_scores(0);
  CHECK(s[Sun::view_index(1, 4)] > s[Sun::view_index(2, 7)]);
  CHECK(s[Sun::view_index(2, 7)] > s[Sun::view_index(1, 1)]);
  CHECK(s[Sun::view_index(1, 1)] > 0);
  CHECK(s[Sun::view_index(0, 0)] == 0);  // a uniform view has no saliency
  env.step(action);
  CHECK(env.position(0) == GridPosition{2, 7});
  // (2, 7) is visited now; from there (1, 1) is reachable again (2 steps) and (1, 4) is not.
  peek.choose(Choice<Env<Sun>, float>{env, nullptr, 1, 4}, action, rng);
  env.step(action);
  CHECK(env.position(0) == GridPosition{1, 1});
  // Next (1, 4) is 3 azimuth steps away: still out of reach, so the best of the rest (all
  // uniform, score 0) by the lowest action index: (-2, -2) from (1, 1) -> clamped (0, 7).
  peek.choose(Choice<Env<Sun>, float>{env, nullptr, 2, 4}, action, rng);
  env.step(action);
  CHECK(env.position(0) == GridPosition{0, 7});
}

TEST_CASE("peek-saliency ties go to the lowest action index", "[policies][saliency]") {
  const ViewgridBatch<Sun, float> uniform(1, 0.5f);
  Env<Sun> env(uniform);
  const std::vector<GridPosition> start{{1, 0}};
  env.reset(start);
  PeekSaliencyPolicy peek;
  Rng rng(1);
  std::vector<int> action(1);
  peek.choose(Choice<Env<Sun>, float>{env, nullptr, 0, 4}, action, rng);
  CHECK(action[0] == 0);  // (-2, -2): every view scores 0
}

TEST_CASE("peek-saliency never revisits while an unvisited view is within reach",
          "[policies][saliency]") {
  using G = Geometry<4, 8, 8, 8, 3>;
  ViewgridBatch<G, float> grids(3);
  Rng data_rng(5);
  for (std::size_t k = 0; k < grids.size() * G::grid_size; ++k)
    grids.data()[k] = static_cast<float>(uniform01(data_rng) - 0.5);
  // Every start of every viewgrid: one episode each, 12 glimpses.
  ViewgridBatch<G, float> batch(grids.size() * G::views);
  std::vector<GridPosition> starts;
  for (std::size_t i = 0; i < grids.size(); ++i)
    for (int v = 0; v < G::views; ++v) {
      batch.grid(i * G::views + static_cast<std::size_t>(v)) = grids.grid(i);
      starts.push_back({v / G::azimuths, v % G::azimuths});
    }
  LookAroundEnv<G, paper_actions, float> env(batch);
  env.reset(starts);
  PeekSaliencyPolicy peek;
  Rng rng(1);
  std::vector<int> actions(batch.size());
  int moves_to_new = 0;
  for (int t = 0; t < 11; ++t) {
    peek.choose(Choice<decltype(env), float>{env, nullptr, t, 12}, actions, rng);
    std::vector<char> had_new(batch.size(), 0);
    for (std::size_t i = 0; i < batch.size(); ++i)
      for (int a = 0; a < paper_actions::size; ++a) {
        const auto to = paper_actions::move<G>(env.position(i), a);
        if (!env.visited(i, to.elevation, to.azimuth)) had_new[i] = 1;
      }
    std::vector<GridPosition> before(batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      before[i] = paper_actions::move<G>(env.position(i), actions[i]);
      if (had_new[i]) {
        INFO("item " << i << " glimpse " << t + 1);
        CHECK_FALSE(env.visited(i, before[i].elevation, before[i].azimuth));
        ++moves_to_new;
      }
    }
    env.step(actions);
  }
  CHECK(moves_to_new > 0);
  // Copies of one viewgrid share one scoring.
  CHECK(&peek.view_scores(0) == &peek.view_scores(G::views - 1));
  CHECK(&peek.view_scores(0) != &peek.view_scores(G::views));
}

TEST_CASE("peek-saliency undoes the mean centring before scoring", "[policies][saliency]") {
  using G = Geometry<2, 3, 8, 8, 3>;
  ViewgridBatch<G, std::uint8_t> raw(1);
  Rng rng(3);
  for (std::size_t k = 0; k < G::grid_size; ++k)
    raw.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  const std::array<double, 3> mean{100, 120, 140}, zero{0, 0, 0};
  const auto centred = preprocess<float>(raw, mean);
  const auto plain = preprocess<float>(raw, zero);
  const saliency::GraphSaliency gbvs;
  const auto a = PeekSaliencyPolicy({100, 120, 140}).score_viewgrid<G>(centred.data(), gbvs);
  const auto b = PeekSaliencyPolicy().score_viewgrid<G>(plain.data(), gbvs);
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k] == Approx(b[k]).epsilon(1e-5));
  CHECK_THROWS_WITH(PeekSaliencyPolicy({1.0, 2.0}).score_viewgrid<G>(plain.data(), gbvs),
                    Catch::Contains("2 channel means"));
}
