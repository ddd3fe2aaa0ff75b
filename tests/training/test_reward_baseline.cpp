// The average-reward baseline (Advantage::average): its running means by hand, its checkpoint
// record, its advantages, and a trainer that counts every episode whole or in pieces, trains no
// critic and resumes with the same averages.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>
#include <support/toy_train_options.hpp>

using namespace lookaround;
using training::Advantage;
using training::RewardBaseline;

namespace reward_baseline_test {
using G = Geometry<4, 8, 8, 8, 3>;
using Model = model::LookAroundModel<G, paper_actions, float>;

TEST_CASE("the average baseline is the mean return of the episodes counted so far",
          "[training][baseline]") {
  RewardBaseline b;
  CHECK(b.values(3) == std::vector<double>{0, 0, 0});  // nothing counted yet
  const std::vector<double> first{0.2, 0.0, -1.0}, second{0.6, 0.4, -2.0};
  b.add(first, 2);  // two episodes
  b.add(second, 2);
  // Mean rewards per transition: 0.2, 0.1, -0.75; b_t sums them from t on.
  const auto v = b.values(3);
  CHECK(v[2] == Approx(-0.75));
  CHECK(v[1] == Approx(0.1 - 0.75));
  CHECK(v[0] == Approx(0.2 + 0.1 - 0.75));
  CHECK_THROWS_WITH(b.values(2), Catch::Contains("averages of 3 transitions"));
  CHECK_THROWS_WITH(b.add(std::vector<double>{1.0}, 1), Catch::Contains("1 transitions"));
  CHECK_THROWS_WITH(b.add(std::vector<double>{1.0, NAN, 0.0}, 1), Catch::Contains("nan"));

  const RewardBaseline back = RewardBaseline::parse(b.to_string());
  CHECK(back.episodes == b.episodes);
  CHECK(back.sum == b.sum);  // exact
  CHECK_THROWS_WITH(RewardBaseline::parse("4 0.5 x"), Catch::Contains("corrupt record"));
  CHECK_THROWS_WITH(RewardBaseline::parse("-1"), Catch::Contains("corrupt record"));
}

TEST_CASE("average-baseline advantages subtract b_t from the return", "[training][baseline]") {
  using Tensor = nn::Tensor<double>;
  Tensor r0(2, 1), r1(2, 1);
  r0 << 0.1, 0.0;
  r1 << -0.5, -0.2;
  training::LossOptions o;
  o.advantage = Advantage::average;
  const std::vector<const Tensor*> no_critic{nullptr, nullptr};
  const std::vector<double> b{-0.3, -0.4};
  const auto a = training::advantages<double>({r0, r1}, no_critic, o, b);
  CHECK(a[0](0, 0) == Approx(-0.4 + 0.3));
  CHECK(a[0](1, 0) == Approx(-0.2 + 0.3));
  CHECK(a[1](0, 0) == Approx(-0.5 + 0.4));
  CHECK(a[1](1, 0) == Approx(-0.2 + 0.4));
  CHECK_THROWS_WITH(training::advantages<double>({r0, r1}, no_critic, o),
                    Catch::Contains("average baseline of 0 values for 2 transitions"));
}

training::TrainOptions options(int pieces, const std::filesystem::path& dir = {}) {
  training::TrainOptions o = testing::toy_train_options(pieces);
  o.loss.advantage = Advantage::average;
  o.run_dir = dir;
  return o;
}

TEST_CASE("a trainer with the average baseline counts every episode and trains no critic",
          "[training][baseline]") {
  const auto data = testing::scene_splits<G>(16, 8, 2);
  // The largest critic gradient of the last step, whole batches or four pieces.
  auto critic_gradient = [&](int pieces, Advantage advantage, RewardBaseline* counted) {
    Model m;
    Rng rng(3);
    m.reset_parameters(rng);
    auto o = options(pieces);
    o.loss.advantage = advantage;
    training::Trainer<G> t(m, o);
    t.fit(data);
    if (counted) *counted = t.reward_baseline();
    float most = 0;
    for (auto* p : m.parameters())
      if (p->name.rfind("critic.", 0) == 0) most = std::max(most, p->grad.cwiseAbs().maxCoeff());
    return most;
  };
  for (int pieces : {0, 4}) {
    RewardBaseline b;
    CHECK(critic_gradient(pieces, Advantage::average, &b) == 0.0f);
    CHECK(critic_gradient(pieces, Advantage::published, nullptr) > 0.0f);
    CHECK(b.episodes == 16);  // two steps of 8
    REQUIRE(b.sum.size() == 2);
    // The default reward is -error on the last transition only.
    CHECK(b.sum[0] == 0.0);
    CHECK(b.sum[1] < 0.0);
  }
}

TEST_CASE("resuming an average-baseline run restores its averages exactly",
          "[training][baseline]") {
  const auto dir = std::filesystem::temp_directory_path() / "lookaround_test_reward_baseline";
  std::filesystem::remove_all(dir);
  const auto data = testing::scene_splits<G>(16, 8, 2);
  Model m;
  Rng rng(5);
  m.reset_parameters(rng);
  training::Trainer<G> t(m, options(0, dir));
  t.fit(data);
  Model other;
  training::Trainer<G> again(other, options(0, dir));
  again.resume(t.last_checkpoint());
  CHECK(again.reward_baseline().episodes == t.reward_baseline().episodes);
  CHECK(again.reward_baseline().sum == t.reward_baseline().sum);
  std::filesystem::remove_all(dir);
}
}  // namespace reward_baseline_test
