// Transition rewards by hand: the published final -error and the per-step error reduction, with
// and without sidekick rewards.
#include <catch2/catch.hpp>
#include <lookaround/training/actor_critic_loss.hpp>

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
