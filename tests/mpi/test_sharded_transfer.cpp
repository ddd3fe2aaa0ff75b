// Sharded transfer evaluation over MPI: the batches of (viewgrid, start view) episodes spread over
// the ranks give every rank the scores one process computes.
#include <catch2/catch.hpp>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/transfer/transfer_evaluator.hpp>

using namespace lookaround;
namespace tr = lookaround::transfer;

namespace {
using TrG = Geometry<2, 4, 8, 8, 1>;
using TrModel = model::LookAroundModel<TrG, paper_actions, float>;
constexpr std::array<double, 1> tr_mean{128.0};

// Noisy dark (class 0) or bright (class 1) grids; "surface_area" follows the class.
DatasetSplit<TrG> labelled(std::size_t n, std::uint64_t seed) {
  DatasetSplit<TrG> s{ViewgridBatch<TrG, std::uint8_t>(n), {}};
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(i % 2);
    for (std::size_t k = 0; k < TrG::grid_size; ++k)
      s.viewgrids.data()[i * TrG::grid_size + k] =
          static_cast<std::uint8_t>((c ? 170 : 60) + uniform_int(rng, 60) - 30);
    s.labels["category"].push_back(static_cast<float>(c));
    s.labels["surface_area"].push_back(c ? 0.8f : 0.4f);
  }
  return s;
}

void require_same_scores(const tr::TransferScores& a, const tr::TransferScores& b) {
  REQUIRE(a.episodes == b.episodes);
  REQUIRE(a.scores.size() == b.scores.size());
  for (const auto& kv : b.scores) {
    INFO("score " << kv.first);
    REQUIRE(a.at(kv.first) == kv.second);
  }
}
}  // namespace

TEST_CASE("sharded transfer evaluation equals unsharded", "[mpi][transfer]") {
  mpi::MpiCommunicator world;
  REQUIRE(world.size() >= 2);
  TrModel trunk;
  Rng rng(4);
  trunk.reset_parameters(rng);
  const std::vector<tr::TaskSpec> specs{
      {"recognition", "category", tr::TaskKind::classification, 2},
      {"surface_area", "surface_area", tr::TaskKind::regression, 1}};
  tr::TaskModel<TrG> a(trunk, specs);  // trained alike on every rank
  tr::HeadTrainingOptions ho;
  ho.episode_length = 3;
  ho.epochs = 2;
  a.fit(labelled(16, 1), DatasetSplit<TrG>{}, tr_mean, ho);
  TrModel agent = trunk;  // model A's trunk observes a separate agent
  const auto test = labelled(5, 3);
  tr::TransferOptions o;
  o.episode_length = 3;
  o.batch_size = 12;  // 5 * 8 = 40 episodes: 4 batches, the last of 4, on 2 ranks
  o.pose = true;

  // Sampling: each batch draws its own stream, so any rank draws it alike.
  o.communicator = &world;
  const auto spread = tr::evaluate_transfer(agent, policies::RandomPolicy{}, &a, test, tr_mean, o);
  o.communicator = &local_communicator();
  const auto alone = tr::evaluate_transfer(agent, policies::RandomPolicy{}, &a, test, tr_mean, o);
  require_same_scores(spread, alone);
  CHECK(spread.at("surface_area") > 0.0);
  CHECK(spread.at("pose_azimuth") > 0.0);

  // Greedy draws nothing: sharded equals the plain one-stream evaluation; also with a start
  // stride (3 starts per viewgrid, 15 episodes in 2 batches) and pose alone.
  policies::LearnedPolicy greedy;
  greedy.greedy = true;
  for (int stride : {1, 3})
    for (tr::TaskModel<TrG>* task : {&a, static_cast<tr::TaskModel<TrG>*>(nullptr)}) {
      INFO("start stride " << stride << (task ? " with tasks" : " pose alone"));
      o.start_stride = stride;
      o.communicator = &world;
      const auto g_spread = tr::evaluate_transfer(agent, greedy, task, test, tr_mean, o);
      o.communicator = nullptr;
      const auto g_plain = tr::evaluate_transfer(agent, greedy, task, test, tr_mean, o);
      require_same_scores(g_spread, g_plain);
    }
}
