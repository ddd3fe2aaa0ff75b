// The (viewgrid, start view) enumerator: every pair once in the evaluator's order, the transfer's
// rotating strided starts, start-major passes that never cross a pass, and clear errors.
#include <catch2/catch.hpp>
#include <lookaround/rollout/episode_work.hpp>
#include <set>

using namespace lookaround;
using WG = Geometry<2, 3, 8, 8, 1>;  // 6 views

TEST_CASE("every_start visits every (viewgrid, start view) once, viewgrid-major") {
  const auto w = rollout::EpisodeWork<WG>::every_start(5);
  CHECK(w.size() == 30);
  std::set<std::pair<std::size_t, int>> seen;
  std::size_t next = 0, batches = 0;
  w.for_each_batch(4, [&](const rollout::WorkBatch& b) {
    CHECK(b.first == next);
    CHECK(b.items.size() == b.starts.size());
    CHECK(b.items.size() <= 4);
    for (std::size_t r = 0; r < b.items.size(); ++r) {
      const std::size_t k = b.first + r;
      CHECK(b.items[r] == k / 6);
      CHECK(WG::view_index(b.starts[r].elevation, b.starts[r].azimuth) == static_cast<int>(k % 6));
      seen.insert({b.items[r], WG::view_index(b.starts[r].elevation, b.starts[r].azimuth)});
    }
    next += b.items.size();
    ++batches;
  });
  CHECK(seen.size() == 30);
  CHECK(batches == 8);  // batches run across viewgrids: ceil(30 / 4)
}

TEST_CASE("strided starts rotate over the split") {
  const auto w = rollout::EpisodeWork<WG>::every_start(3, 4, true);  // ceil(6 / 4) = 2 per grid
  CHECK(w.size() == 6);
  std::vector<int> starts;
  w.for_each_batch(100, [&](const rollout::WorkBatch& b) {
    for (const auto& s : b.starts) starts.push_back(WG::view_index(s.elevation, s.azimuth));
  });
  CHECK(starts == std::vector<int>{0, 4, 1, 5, 2, 0});  // (i + 4 j) mod 6
  CHECK_THROWS_WITH(rollout::EpisodeWork<WG>::every_start(3, 7),
                    Catch::Contains("start stride must be in [1, N*M]"));
}

TEST_CASE("passes run every viewgrid per start and never cross a pass") {
  const auto w = rollout::EpisodeWork<WG>::passes(5, {GridPosition{1, 2}, std::nullopt});
  CHECK(w.size() == 10);
  std::vector<std::size_t> sizes;
  w.for_each_batch(3, [&](const rollout::WorkBatch& b) {
    sizes.push_back(b.items.size());
    if (b.first < 5) {
      CHECK_FALSE(b.drawn());
      for (const auto& s : b.starts) CHECK((s.elevation == 1 && s.azimuth == 2));
    } else {
      CHECK(b.drawn());
    }
  });
  CHECK(sizes == std::vector<std::size_t>{3, 2, 3, 2});
  const std::vector<std::optional<GridPosition>> outside{GridPosition{2, 0}};
  CHECK_THROWS_WITH(rollout::EpisodeWork<WG>::passes(2, outside),
                    Catch::Contains("outside the viewgrid"));
  CHECK_THROWS_WITH(w.for_each_batch(0, [](const rollout::WorkBatch&) {}),
                    Catch::Contains("batch_size must be >= 1"));
}

TEST_CASE("for_each_environment resets each batch's environment to its starts") {
  ViewgridBatch<WG, std::uint8_t> grids(2);
  for (std::size_t k = 0; k < grids.size() * WG::grid_size; ++k)
    grids.data()[k] = static_cast<std::uint8_t>(k % 251);
  const std::array<double, 1> mean{100.0};
  std::size_t episodes = 0;
  rollout::for_each_environment<paper_actions, float>(
      rollout::EpisodeWork<WG>::every_start(2), grids, mean, 5,
      [&](const rollout::WorkBatch& b, LookAroundEnv<WG, paper_actions, float>& env) {
        REQUIRE(env.size() == b.items.size());
        for (std::size_t r = 0; r < env.size(); ++r) CHECK(env.position(r) == b.starts[r]);
        episodes += env.size();
      });
  CHECK(episodes == 12);
  const auto ignore = [](const rollout::WorkBatch&, LookAroundEnv<WG, paper_actions, float>&) {};
  const auto too_many = rollout::EpisodeWork<WG>::every_start(3);
  const auto run_too_many = [&] {
    rollout::for_each_environment<paper_actions, float>(too_many, grids, mean, 5, ignore);
  };
  CHECK_THROWS_WITH(run_too_many(), Catch::Contains("3 viewgrids of work but 2 given"));
}
