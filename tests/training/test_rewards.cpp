// Transition rewards and advantages by hand: the published final -error and the per-step error
// reduction, with and without sidekick rewards; one-step, Monte Carlo and GAE(lambda) advantages.
#include <catch2/catch.hpp>
#include <lookaround/training/actor_critic_loss.hpp>
#include <utility>
#include <vector>

using namespace lookaround;
using training::LossOptions;
using training::RewardSignal;
using Tensor = nn::Tensor<double>;

namespace {
Tensor col(std::initializer_list<double> v) {
  Tensor t(static_cast<Eigen::Index>(v.size()), 1);
  Eigen::Index i = 0;
  for (double x : v) t(i++, 0) = x;
  return t;
}
}  // namespace

TEST_CASE("transition rewards: final error on the last transition, or each step's reduction") {
  // Two items, T = 3 glimpses.
  const std::vector<Tensor> errors{col({0.5, 0.2}), col({0.4, 0.2}), col({0.1, 0.3})};
  const std::vector<Tensor> none{col({0, 0}), col({0, 0})};
  LossOptions o;
  auto r = training::transition_rewards(errors, none, o);
  REQUIRE(r.size() == 2);
  CHECK(r[0](0, 0) == 0.0);
  CHECK(r[0](1, 0) == 0.0);
  CHECK(r[1](0, 0) == Approx(-0.1));
  CHECK(r[1](1, 0) == Approx(-0.3));

  o.reward = RewardSignal::error_reduction;
  r = training::transition_rewards(errors, none, o);
  CHECK(r[0](0, 0) == Approx(0.1));
  CHECK(r[0](1, 0) == Approx(0.0));
  CHECK(r[1](0, 0) == Approx(0.3));
  CHECK(r[1](1, 0) == Approx(-0.1));
  // The returns telescope: the sum is the first error minus the last.
  CHECK(r[0](0, 0) + r[1](0, 0) == Approx(0.5 - 0.1));
}

TEST_CASE("transition rewards add the scaled sidekick rewards under either signal") {
  const std::vector<Tensor> errors{col({0.5}), col({0.4}), col({0.1})};
  const std::vector<Tensor> shaped{col({1.0}), col({2.0})};
  LossOptions o;
  o.shaped_reward_scale = 0.5;
  auto r = training::transition_rewards(errors, shaped, o);
  CHECK(r[0](0, 0) == Approx(0.5));
  CHECK(r[1](0, 0) == Approx(1.0 - 0.1));
  o.reward = RewardSignal::error_reduction;
  r = training::transition_rewards(errors, shaped, o);
  CHECK(r[0](0, 0) == Approx(0.5 + 0.1));
  CHECK(r[1](0, 0) == Approx(1.0 + 0.3));
}

TEST_CASE("advantages by hand: published one-step, Monte Carlo and GAE(lambda)") {
  using training::Advantage;
  // One item, two transitions: rewards 0.1 and 0.3, critic values 0.2 and 0.5.
  const std::vector<Tensor> reward{col({0.1}), col({0.3})};
  const Tensor v0 = col({0.2}), v1 = col({0.5});
  const std::vector<const Tensor*> values{&v0, &v1};
  LossOptions o;
  auto a = training::advantages(reward, values, o);  // published
  CHECK(a[0](0, 0) == Approx(0.1 + 0.5 - 0.2));
  CHECK(a[1](0, 0) == Approx(0.3 - 0.5));
  o.advantage = Advantage::monte_carlo;
  a = training::advantages(reward, values, o);
  CHECK(a[0](0, 0) == Approx(0.4 - 0.2));
  CHECK(a[1](0, 0) == Approx(-0.2));
  o.advantage = Advantage::gae;
  o.gae_lambda = 0.5;  // delta_0 + 0.5 delta_1 = 0.4 + 0.5 * -0.2
  a = training::advantages(reward, values, o);
  CHECK(a[0](0, 0) == Approx(0.3));
  CHECK(a[1](0, 0) == Approx(-0.2));

  // A step without a critic: its advantage is the return, and nothing bootstraps from it.
  const std::vector<const Tensor*> first_only{&v0, nullptr};
  for (auto kind : {Advantage::published, Advantage::monte_carlo, Advantage::gae}) {
    o.advantage = kind;
    a = training::advantages(reward, first_only, o);
    CHECK(a[0](0, 0) == Approx(0.4 - 0.2));
    CHECK(a[1](0, 0) == Approx(0.3));
  }
  o.gae_lambda = 1.5;
  CHECK_THROWS_WITH(training::advantages(reward, values, o), Catch::Contains("gae_lambda"));
  CHECK_THROWS_WITH(training::advantages(reward, std::vector<const Tensor*>{&v0}, o),
                    Catch::Contains("1 values for 2 rewards"));
}

TEST_CASE("GAE(0) is the published advantage and GAE(1) the Monte Carlo one") {
  using training::Advantage;
  // Two items, four transitions, values that do not telescope.
  const std::vector<Tensor> reward{col({0.0, 0.2}), col({0.1, -0.1}), col({0.0, 0.3}),
                                   col({-0.4, 0.05})};
  const std::vector<Tensor> v{col({0.3, -0.2}), col({0.7, 0.1}), col({-0.5, 0.4}), col({0.2, 0.0})};
  const std::vector<const Tensor*> values{&v[0], &v[1], &v[2], &v[3]};
  LossOptions o;
  const std::vector<std::pair<double, Advantage>> ends{{0.0, Advantage::published},
                                                       {1.0, Advantage::monte_carlo}};
  for (const auto& [lambda, same] : ends) {
    o.advantage = same;
    const auto want = training::advantages(reward, values, o);
    o.advantage = Advantage::gae;
    o.gae_lambda = lambda;
    const auto got = training::advantages(reward, values, o);
    for (std::size_t t = 0; t < reward.size(); ++t)
      for (Eigen::Index b = 0; b < 2; ++b) CHECK(got[t](b, 0) == Approx(want[t](b, 0)));
  }
  // In between, GAE differs from both.
  o.gae_lambda = 0.5;
  const auto mid = training::advantages(reward, values, o);
  o.advantage = Advantage::published;
  const auto pub = training::advantages(reward, values, o);
  CHECK(mid[0](0, 0) != Approx(pub[0](0, 0)));
}
