// Motion costs: the presets and their errors, the cost of a motion, and that the cost enters
// each transition's reward exactly (the loss's reward sums move by the episode's costs).
#include <catch2/catch.hpp>
#include <lookaround/training/actor_critic_loss.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;

namespace motion_cost_test {
using McG = Geometry<2, 4, 8, 8, 3>;
using McEnv = LookAroundEnv<McG, paper_actions, double>;

// Learned motions replaying a fixed table, so both losses see one episode.
struct Replay {
  static constexpr bool learned = true;
  static constexpr bool needs_logits = false;
  void choose(const policies::Choice<McEnv, double>& c, std::span<int> actions, Rng&) const {
    for (std::size_t b = 0; b < actions.size(); ++b)
      actions[b] = static_cast<int>((5 * b + 7 * static_cast<std::size_t>(c.t) + 1) %
                                    static_cast<std::size_t>(paper_actions::size));
  }
};
}  // namespace motion_cost_test

TEST_CASE("motion-cost presets parse, name themselves and refuse what they are not",
          "[training][motion_cost]") {
  using training::MotionCost;
  CHECK_FALSE(MotionCost::parse("none").active());
  const auto u = MotionCost::parse("uniform");
  CHECK(u.azimuth == 1e-3);
  CHECK(u.elevation == 1e-3);
  const auto a = MotionCost::parse("azimuth-dear:2");
  CHECK(a.azimuth == Approx(2e-3).epsilon(1e-15));
  CHECK(a.elevation == Approx(0.5e-3).epsilon(1e-15));
  const auto e = MotionCost::parse("elevation-dear:0.5");
  CHECK(e.elevation == Approx(0.5e-3).epsilon(1e-15));
  CHECK(e.azimuth == Approx(0.125e-3).epsilon(1e-15));
  for (const auto& c : {u, a, e, MotionCost{}}) CHECK(MotionCost::parse(c.name()) == c);
  for (const char* bad : {"fast", "uniform:", "uniform:-1", "uniform:x", "uniform:1x", "none:2",
                          "azimuth-dear:nan", ""})
    CHECK_THROWS_WITH(MotionCost::parse(bad), Catch::Contains("motion cost '" + std::string(bad)));
}

TEST_CASE("a motion costs its commanded steps; staying is free", "[training][motion_cost]") {
  const training::MotionCost c{0.004, 0.001};
  CHECK(c.of<paper_actions>(paper_actions::no_motion()) == 0);
  CHECK(c.of<paper_actions>(paper_actions::index({1, -2})) == Approx(0.001 + 2 * 0.004));
  CHECK(c.of<paper_actions>(paper_actions::index({-2, 0})) == Approx(2 * 0.001));
}

TEST_CASE("a motion cost enters each transition's reward exactly", "[training][motion_cost]") {
  using namespace motion_cost_test;
  constexpr int B = 4, T = 4;
  const auto data = testing::scene_splits<McG>(B, 0, 17);
  const auto batch = preprocess<double>(data.train.viewgrids, data.mean());
  model::LookAroundModel<McG, paper_actions, double> m{model::ModelOptions{}};
  Rng init(3);
  m.reset_parameters(init);
  m.set_training(true);
  rollout::Rollout<McG, paper_actions, double> ep;
  McEnv env(batch);
  Rng rng(5);
  env.reset(rng);
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.learn_policy = true;
  Replay policy;
  ep.run(m, env, policy, rng, ro);

  for (auto reward :
       {training::RewardSignal::final_error, training::RewardSignal::error_reduction}) {
    training::LossOptions free;
    free.reward = reward;
    training::LossOptions dear = free;
    dear.motion_cost = training::MotionCost::parse("azimuth-dear:3");
    for (auto* p : m.parameters()) p->zero_grad();
    const auto s0 = training::backpropagate(m, ep, free);
    std::vector<nn::Tensor<double>> g0;
    for (auto* p : m.parameters()) g0.push_back(p->grad), p->zero_grad();
    const auto s1 = training::backpropagate(m, ep, dear);
    REQUIRE(s0.reward_sums.size() == T - 1);
    REQUIRE(s1.reward_sums.size() == T - 1);
    double charged = 0;
    for (int t = 0; t + 1 < T; ++t) {
      double cost = 0;
      for (int b = 0; b < B; ++b) cost += dear.motion_cost.of<paper_actions>(ep.actions[t][b]);
      CHECK(cost > 0);
      CHECK(s1.reward_sums[t] == Approx(s0.reward_sums[t] - cost).margin(1e-12));
      charged += cost;
    }
    CHECK(charged > 0.01);
    // The reconstruction does not see the cost; the policy's gradient does.
    CHECK(s1.reconstruction == s0.reconstruction);
    double moved = 0;
    std::size_t k = 0;
    for (auto* p : m.parameters()) {
      if (p->name.rfind("act.", 0) == 0) moved += (p->grad - g0[k]).cwiseAbs().sum();
      ++k;
    }
    CHECK(moved > 0);
  }
}
