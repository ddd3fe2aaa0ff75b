// Sharded evaluation over MPI: every start view of every viewgrid, its batches spread over the
// ranks, gives every rank the errors one process computes.
#include <catch2/catch.hpp>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;

namespace {
using EvG = Geometry<4, 8, 8, 8, 3>;
using EvModel = model::LookAroundModel<EvG, paper_actions, float>;

void require_equal(const evaluation::EpisodeErrors& a, const evaluation::EpisodeErrors& b,
                   std::size_t n, int T) {
  for (std::size_t v = 0; v < n; ++v)
    for (int s = 0; s < EvG::views; ++s)
      for (int t = 0; t < T; ++t) {
        INFO("viewgrid " << v << " start " << s << " glimpse " << t);
        REQUIRE(a.at(v, s, t) == b.at(v, s, t));
      }
}
}  // namespace

TEST_CASE("sharded evaluation equals unsharded", "[mpi][evaluation]") {
  mpi::MpiCommunicator world;
  REQUIRE(world.size() >= 2);
  const auto data = testing::scene_splits<EvG>(5, 0, 11);
  EvModel m;
  Rng rng(4);
  m.reset_parameters(rng);
  evaluation::EvaluationOptions o;
  o.episode_length = 3;
  o.batch_size = 48;  // 5 * 32 = 160 episodes: 4 batches, the last of 16, on 2 ranks
  const std::size_t n = data.train.size();
  const auto& grids = data.train.viewgrids;
  const auto mean = data.mean();

  // A sampling policy: each batch's stream is its own, so any rank draws it alike.
  policies::LearnedPolicy sample;
  o.communicator = &world;
  const auto spread = evaluation::evaluate_errors(m, grids, mean, sample, o);
  o.communicator = &local_communicator();
  const auto alone = evaluation::evaluate_errors(m, grids, mean, sample, o);
  require_equal(spread, alone, n, o.episode_length);

  // A greedy policy draws nothing: sharded equals the plain one-stream evaluation too.
  policies::LearnedPolicy greedy;
  greedy.greedy = true;
  o.communicator = &world;
  const auto g_spread = evaluation::evaluate_errors(m, grids, mean, greedy, o);
  o.communicator = nullptr;
  const auto g_plain = evaluation::evaluate_errors(m, grids, mean, greedy, o);
  require_equal(g_spread, g_plain, n, o.episode_length);
  CHECK(evaluation::summarize(g_spread).average == evaluation::summarize(g_plain).average);
}
