// End to end: a tiny model trains a few iterations through training::Trainer with each sidekick
// (and with the demonstration policy driving), on one-view tables computed from the model.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/sidekicks/demonstration_policy.hpp>
#include <lookaround/sidekicks/demonstration_sidekick.hpp>
#include <lookaround/sidekicks/reward_sidekick.hpp>
#include <lookaround/training/trainer.hpp>

using namespace lookaround;
using namespace lookaround::sidekicks;

namespace {
using Toy = Geometry<2, 4, 8, 8, 1>;
using ToyActions = ActionSpace<3, 3>;
using Model = model::LookAroundModel<Toy, ToyActions, float>;

Dataset<Toy> toy_data(std::uint64_t seed) {
  Dataset<Toy> d;
  Rng rng(seed);
  for (auto* split : {&d.train, &d.val}) {
    split->viewgrids = ViewgridBatch<Toy, std::uint8_t>(split == &d.train ? 8 : 4);
    for (std::size_t k = 0; k < split->size() * Toy::grid_size; ++k)
      split->viewgrids.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  }
  return d;
}

training::TrainOptions tiny_options() {
  training::TrainOptions o;
  o.episode_length = 3;
  o.batch_size = 4;
  o.epochs = 2;
  o.lr = 1e-3;
  o.progress = false;
  return o;
}

struct Fixture {
  Dataset<Toy> data = toy_data(21);
  Model model;
  OneViewTables<Toy> tables;
  Fixture() {
    Rng rng(8);
    model.reset_parameters(rng);
    OneViewOptions o;
    o.progress = false;
    tables = compute_one_view_tables(model, data.train.viewgrids, data.mean(), o);
  }
};

void check_finite(const std::vector<training::EpochRecord>& h) {
  REQUIRE(!h.empty());
  for (const auto& r : h) {
    CHECK(std::isfinite(r.loss));
    CHECK(std::isfinite(r.val_error));
  }
}
}  // namespace

TEST_CASE("training with the reward sidekick", "[sidekicks][training]") {
  Fixture f;
  auto reward = RewardSidekick<Toy>::from_tables(f.tables, sun360_reward_options());
  REQUIRE(reward.size() == f.data.train.size());
  training::Trainer<Toy, ToyActions, float, policies::LearnedPolicy, RewardSidekick<Toy>> trainer(
      f.model, tiny_options(), {}, reward);
  trainer.fit(f.data);
  check_finite(trainer.history());
  CHECK(trainer.history().size() == 2);
}

TEST_CASE("training with the demonstration sidekick, its cross entropy fading out",
          "[sidekicks][training]") {
  Fixture f;
  DemonstrationOptions d;
  d.episode_length = 3;
  d.drop_every = 1;  // t_sup: 2 at epoch 0, 1 at epoch 1, 0 from epoch 2
  auto demo = DemonstrationSidekick<Toy, ToyActions>::from_tables(f.tables, d);
  training::Trainer<Toy, ToyActions, float, policies::LearnedPolicy, training::NoRewardShaping,
                    DemonstrationSidekick<Toy, ToyActions>>
      trainer(f.model, tiny_options(), {}, {}, demo);
  trainer.set_mean(f.data.mean());
  const std::vector<std::size_t> items{0, 3, 5, 7};
  const auto s0 = trainer.iteration(f.data.train, items, 0);
  const auto s2 = trainer.iteration(f.data.train, items, 2);
  CHECK(std::isfinite(s0.total()));
  CHECK(s0.imitation > 0);
  CHECK(s0.policy == 0);  // every transition was demonstrated
  CHECK(s2.imitation == 0);
  CHECK(std::isfinite(s2.total()));
  trainer.fit(f.data);
  check_finite(trainer.history());
}

TEST_CASE("the demonstration policy follows the sidekick's greedy choices", "[sidekicks][policy]") {
  Fixture f;
  DemonstrationPolicy<Toy, ToyActions> policy(f.data.mean());
  policy.add(f.data.train.viewgrids, f.tables);
  CHECK(policy.size() == f.data.train.size());
  // Same actions as the sidekick from every start of a shuffled batch.
  const auto demo = DemonstrationSidekick<Toy, ToyActions>::from_tables(f.tables);
  const std::vector<std::size_t> items{6, 2, 4};
  const auto batch = preprocess<float>(f.data.train.viewgrids.select(items), f.data.mean());
  LookAroundEnv<Toy, ToyActions, float> env(batch);
  Rng rng(1);
  for (int start = 0; start < Toy::views; ++start) {
    env.reset(std::vector<GridPosition>(3, {start / Toy::azimuths, start % Toy::azimuths}));
    for (int t = 0; t < 2; ++t) {
      std::vector<int> got(3), want(3);
      policy.choose(policies::Choice<decltype(env), float>{env, nullptr, t, 3}, got, rng);
      demo.targets(env, items, t, want);
      CHECK(got == want);
      env.step(got);
    }
  }
  // A viewgrid it was not given is an error, not a guess.
  const auto val = preprocess<float>(f.data.val.viewgrids, f.data.mean());
  LookAroundEnv<Toy, ToyActions, float> other(val);
  other.reset(rng);
  std::vector<int> out(val.size());
  CHECK_THROWS_WITH(
      policy.choose(policies::Choice<decltype(other), float>{other, nullptr, 0, 3}, out, rng),
      Catch::Contains("no split"));

  // As the exploration policy of a Trainer (train and val registered).
  OneViewOptions o;
  o.progress = false;
  policy.add(f.data.val.viewgrids,
             compute_one_view_tables(f.model, f.data.val.viewgrids, f.data.mean(), o));
  training::Trainer<Toy, ToyActions, float, DemonstrationPolicy<Toy, ToyActions>> trainer(
      f.model, tiny_options(), policy);
  trainer.fit(f.data);
  check_finite(trainer.history());
}
