// Asymmetric actor-critic in training: a short run with the critic seeing the viewgrid trains
// (finite loss, the panorama branch and the critic move), whole batches or in pieces, and only
// the training rollout encodes the panorama.
#include <catch2/catch.hpp>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>
#include <support/toy_train_options.hpp>

using namespace lookaround;

namespace asymmetric_training_test {
using AsG = Geometry<2, 4, 8, 8, 3>;
using AsModel = model::LookAroundModel<AsG, paper_actions, float>;
}  // namespace asymmetric_training_test
using asymmetric_training_test::AsG;
using asymmetric_training_test::AsModel;

TEST_CASE("asymm-ac: a short training run with the full-observation critic trains", "[training]") {
  const auto data = testing::scene_splits<AsG>(16, 8, 4);
  for (int pieces : {0, 2}) {
    CAPTURE(pieces);
    model::ModelOptions mo;
    mo.critic_full_observation = true;
    AsModel m(mo);
    Rng rng(3);
    m.reset_parameters(rng);
    const AsModel before = m;
    auto o = testing::toy_train_options(pieces, 2);
    o.policy_lr = 1e-3;
    training::Trainer<AsG> t(m, o);
    t.fit(data);
    REQUIRE(t.history().size() == 2);
    for (const auto& r : t.history()) {
      CHECK(std::isfinite(r.loss));
      CHECK(std::isfinite(r.val_error));
    }
    auto& b = const_cast<AsModel&>(before);
    const auto now = m.parameters(model::Part::critic), then = b.parameters(model::Part::critic);
    REQUIRE(now.size() == then.size());
    int fuse = 0;
    for (std::size_t k = 0; k < now.size(); ++k) {
      CAPTURE(now[k]->name);
      const bool branch = now[k]->name.rfind("critic_fuse.", 0) == 0;
      fuse += branch;
      // Every critic weight moves; the biases before a BatchNorm get no gradient, and
      // weight decay alone moves a zero only by zero.
      if (now[k]->name.ends_with(".weight")) CHECK(now[k]->value != then[k]->value);
    }
    CHECK(fuse == 8);
    // The policy learns too: ACT moved.
    CHECK(m.parameters(model::Part::act)[0]->value != b.parameters(model::Part::act)[0]->value);
  }
}

TEST_CASE("asymm-ac: only a rollout that trains the policy encodes the panorama", "[training]") {
  const auto data = testing::scene_splits<AsG>(4, 0, 5);
  model::ModelOptions mo;
  mo.critic_full_observation = true;
  AsModel m(mo);
  Rng rng(4);
  m.reset_parameters(rng);
  const auto batch = preprocess<float>(data.train.viewgrids, data.mean());
  LookAroundEnv<AsG, paper_actions, float> env(batch);
  rollout::Rollout<AsG, paper_actions, float> ep;
  policies::LearnedPolicy policy;
  rollout::RolloutOptions ro;
  ro.glimpses = 3;
  env.reset(rng);
  ep.run(m, env, policy, rng, ro);  // evaluation: ACT only
  CHECK_FALSE(ep.has_panorama);
  CHECK(ep.panorama.features.size() == 0);
  ro.learn_policy = true;
  env.reset(rng);
  ep.run(m, env, policy, rng, ro);
  CHECK(ep.has_panorama);
  CHECK(ep.panorama.features.rows() == 4);
  // It is the rolled targets' panorama: encoding the targets again gives the same features.
  AsModel::Panorama again;
  m.encode_panorama(ep.targets, again);
  CHECK(again.features == ep.panorama.features);
  CHECK(ep.steps[0].critic_input.rightCols(256) == ep.panorama.features);
}
