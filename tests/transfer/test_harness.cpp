// Model A, the transfer harness and the supervised policy end to end on a tiny geometry: heads
// learn a label the glimpses show, model A gives the same answers whether or not it is the agent,
// a policy that sees every view estimates every pose exactly, and REINFORCE learns a rewarded
// action.
#include <catch2/catch.hpp>
#include <lookaround/policies/large_action_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/transfer/supervised_policy.hpp>
#include <lookaround/transfer/transfer_evaluator.hpp>

using namespace lookaround;
using namespace lookaround::transfer;
using G = Geometry<2, 4, 8, 8, 1>;
using Model = model::LookAroundModel<G, paper_actions, float>;
using Env = LookAroundEnv<G, paper_actions, float>;

namespace {
constexpr std::array<double, 1> mean{128.0};

// Class c grids are dark (c = 0) or bright (c = 1) with noise; "area" grows with brightness.
DatasetSplit<G> split(std::size_t n, std::uint64_t seed) {
  DatasetSplit<G> s{ViewgridBatch<G, std::uint8_t>(n), {}};
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(i % 2);
    const int base = c ? 170 : 60;
    for (std::size_t k = 0; k < G::grid_size; ++k)
      s.viewgrids.data()[i * G::grid_size + k] =
          static_cast<std::uint8_t>(base + uniform_int(rng, 60) - 30);
    s.labels["category"].push_back(static_cast<float>(c));
    s.labels["surface_area"].push_back(c ? 0.8f : 0.4f);
  }
  return s;
}
Model untrained() {
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  return m;
}
const std::vector<TaskSpec> tasks{{"recognition", "category", TaskKind::classification, 2},
                                  {"surface_area", "surface_area", TaskKind::regression, 1}};

// Sees every view of a 2 x 4 grid in 8 glimpses: along the row, to the other row, along it.
struct Raster {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  void choose(const policies::Choice<Env, float>& c, std::span<int> actions, Rng&) const {
    for (std::size_t i = 0; i < actions.size(); ++i) {
      const int de = c.t == 3 ? (c.env.position(i).elevation == 0 ? 1 : -1) : 0;
      actions[i] = paper_actions::index({de, c.t == 3 ? 0 : 1});
    }
  }
};
}  // namespace

TEST_CASE("model A's heads learn a label the glimpses show, for every glimpse count") {
  Model trunk = untrained();
  TaskModel<G> a(trunk, tasks);
  HeadTrainingOptions o;
  o.episode_length = 3;
  o.epochs = 200;  // 2 minibatches an epoch
  a.fit(split(48, 1), split(16, 2), mean, o);
  REQUIRE(a.episode_length() == 3);
  const auto test = split(12, 3);
  for (int T : {1, 3}) {
    TransferOptions to;
    to.episode_length = T;
    const auto r = evaluate_transfer(trunk, policies::RandomPolicy{}, &a, test, mean, to);
    CHECK(r.episodes == 12 * G::views);
    CHECK(r.at("recognition") == Approx(100.0));
    CHECK(r.at("surface_area") < 10.0);
    CHECK_THROWS_WITH(r.at("pose_azimuth"), Catch::Contains("no score"));
  }
  CHECK_THROWS_WITH(a.head(0, 4), Catch::Contains("trained for 1..3"));
  TransferOptions to;
  to.episode_length = 4;
  CHECK_THROWS(evaluate_transfer(trunk, policies::RandomPolicy{}, &a, test, mean, to));
}

TEST_CASE("model A predicts the same whether the agent is its own trunk or a copy of it") {
  Model trunk = untrained();
  TaskModel<G> a(trunk, tasks);
  HeadTrainingOptions o;
  o.episode_length = 3;
  o.epochs = 2;
  a.fit(split(16, 1), DatasetSplit<G>{}, mean, o);
  Model copy = trunk;
  const auto test = split(4, 3);
  TransferOptions to;
  to.episode_length = 3;
  const auto same = evaluate_transfer(trunk, policies::LargeActionPolicy{}, &a, test, mean, to);
  const auto other = evaluate_transfer(copy, policies::LargeActionPolicy{}, &a, test, mean, to);
  CHECK(same.scores == other.scores);
}

TEST_CASE("pose estimation in the harness: an agent that saw every view has zero error") {
  Model agent = untrained();
  const auto test = split(3, 5);
  TransferOptions to;
  to.episode_length = G::views;
  to.pose = true;
  const auto full = evaluate_transfer(agent, Raster{}, nullptr, test, mean, to);
  CHECK(full.at("pose_azimuth") == 0.0);
  CHECK(full.at("pose_elevation") == 0.0);
  to.episode_length = 2;  // most views come from an untrained decoder
  const auto part = evaluate_transfer(agent, Raster{}, nullptr, test, mean, to);
  CHECK(part.at("pose_azimuth") > 0.0);
}

TEST_CASE("the supervised trainer learns the action its reward asks for") {
  Model m = untrained();
  const auto train = split(16, 7);
  const int wanted = paper_actions::index({1, -1});
  EpisodeReward<G, paper_actions, float> reward =
      [&](const rollout::Rollout<G, paper_actions, float>& ep, Env&, std::span<const std::size_t>) {
        nn::Tensor<float> r(static_cast<Eigen::Index>(ep.actions[0].size()), 1);
        for (std::size_t b = 0; b < ep.actions[0].size(); ++b)
          r(static_cast<Eigen::Index>(b), 0) = ep.actions[0][b] == wanted ? 1.0f : 0.0f;
        return r;
      };
  SupervisedOptions o;
  o.episode_length = 2;
  o.batch_size = 8;
  o.iterations = 150;
  o.lr = 1e-2;
  const Model before = m;
  const auto history = train_supervised_policy(m, train, mean, reward, false, o);
  REQUIRE(history.size() == 150);
  double late = 0;
  for (std::size_t k = 130; k < 150; ++k) late += history[k] / 20;
  CHECK(late > 0.5);  // a uniform policy earns 1/25
  // Only ACT and the critic moved.
  Model b = before;
  auto now = m.parameters(model::Part::aggregate), was = b.parameters(model::Part::aggregate);
  for (std::size_t k = 0; k < now.size(); ++k) CHECK(now[k]->value == was[k]->value);
  CHECK_FALSE(m.parameters(model::Part::act)[0]->value == b.parameters(model::Part::act)[0]->value);
}

TEST_CASE("a start stride runs every k-th start of each viewgrid, rotating over the split") {
  Model agent = untrained();
  const auto test = split(3, 5);
  TransferOptions to;
  to.episode_length = 1;
  to.pose = true;
  to.start_stride = 3;  // 8 views: starts i, i + 3, i + 6 of viewgrid i
  CHECK(evaluate_transfer(agent, policies::RandomPolicy{}, nullptr, test, mean, to).episodes == 9);
  to.start_stride = 8;
  CHECK(evaluate_transfer(agent, policies::RandomPolicy{}, nullptr, test, mean, to).episodes == 3);
  to.start_stride = 9;
  CHECK_THROWS_WITH(evaluate_transfer(agent, policies::RandomPolicy{}, nullptr, test, mean, to),
                    Catch::Contains("start_stride"));
}
