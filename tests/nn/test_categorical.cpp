#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <lookaround/nn/categorical.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>
#include <vector>

using namespace lookaround;
using namespace lookaround::testing;

namespace {
std::vector<int> as_actions(const FixtureTensor& t) {
  std::vector<int> a;
  for (float v : t.values) a.push_back(static_cast<int>(v));
  return a;
}
}  // namespace

TEST_CASE("Categorical by hand: softmax, entropy, argmax, huge logits", "[nn][categorical]") {
  nn::Tensor<double> z(2, 3);
  z << 0.0, std::log(2.0), std::log(5.0),                        // probabilities 1/8, 2/8, 5/8
      1000.0, 1000.0, -std::numeric_limits<double>::infinity();  // no overflow, one impossible
  const nn::Categorical<double> d(z);
  CHECK(d.probs()(0, 0) == Approx(0.125).epsilon(1e-14));
  CHECK(d.probs()(0, 2) == Approx(0.625).epsilon(1e-14));
  CHECK(d.probs()(1, 0) == Approx(0.5).epsilon(1e-14));
  CHECK(d.probs()(1, 2) == 0.0);
  CHECK(d.log_probs()(1, 1) == Approx(-std::log(2.0)).epsilon(1e-14));
  const auto h = d.entropy();
  CHECK(h(0, 0) ==
        Approx(-(0.125 * std::log(0.125) + 0.25 * std::log(0.25) + 0.625 * std::log(0.625))));
  CHECK(h(1, 0) == Approx(std::log(2.0)));  // the impossible action adds nothing (not NaN)
  CHECK(d.argmax() == std::vector<int>{2, 0});
  const auto lp = d.log_prob({1, 0});
  CHECK(lp(0, 0) == Approx(std::log(0.25)));
  nn::Tensor<double> grad;
  d.policy_gradient({0, 1}, nn::Tensor<double>::Ones(2, 1), nn::Tensor<double>::Ones(2, 1), grad);
  CHECK(std::isfinite(grad.sum()));
  CHECK(grad(1, 2) == 0.0);
}

TEST_CASE("Categorical sampling follows the probabilities", "[nn][categorical]") {
  nn::Tensor<double> z(1, 4);
  z << std::log(0.1), std::log(0.2), std::log(0.3), std::log(0.4);
  nn::Tensor<double> batch = z.replicate(1000, 1);
  const nn::Categorical<double> d(batch);
  Rng rng(41);
  std::vector<int> counts(4, 0);
  for (int rep = 0; rep < 20; ++rep)
    for (int a : d.sample(rng)) ++counts[static_cast<std::size_t>(a)];
  for (int a = 0; a < 4; ++a)  // 20000 draws: 5 standard deviations is under 0.018
    CHECK(std::abs(counts[static_cast<std::size_t>(a)] / 20000.0 - 0.1 * (a + 1)) < 0.018);
  // Inverse CDF on one uniform01 draw per row: replaying the generator replays the samples.
  Rng a(7), b(7);
  const auto s = d.sample(a);
  for (std::size_t k = 0; k < 5; ++k) {
    const double u = uniform01(b);
    const int expected = u < 0.1 ? 0 : u < 0.3 ? 1 : u < 0.6 ? 2 : 3;
    CHECK(s[k] == expected);
  }
  // An impossible action is never drawn.
  nn::Tensor<double> m(1, 3);
  m << -std::numeric_limits<double>::infinity(), 0.0, -std::numeric_limits<double>::infinity();
  const nn::Categorical<double> only(m.replicate(50, 1));
  for (int x : only.sample(rng)) CHECK(x == 1);
}

TEST_CASE("Categorical gradients match finite differences", "[nn][categorical][gradcheck]") {
  Rng rng(42);
  auto z = random_tensor(4, 6, rng, -2.0, 2.0);
  const std::vector<int> actions{0, 5, 2, 2};
  const auto wlogp = random_tensor(4, 1, rng), went = random_tensor(4, 1, rng);
  nn::Tensor<double> grad;
  nn::Categorical<double>(z).policy_gradient(actions, wlogp, went, grad);
  const auto loss = [&] {
    const nn::Categorical<double> d(z);
    return weighted_sum(d.log_prob(actions), wlogp) + weighted_sum(d.entropy(), went);
  };
  CHECK(gradient_error(z, grad, loss) < 1e-6);

  nn::Tensor<double> q = random_tensor(4, 6, rng, 0.0, 1.0);  // unnormalised on purpose
  const auto w = random_tensor(4, 1, rng);
  nn::Categorical<double>(z).cross_entropy_gradient(q, w, grad);
  const auto ce = [&] { return weighted_sum(nn::Categorical<double>(z).cross_entropy(q), w); };
  CHECK(gradient_error(z, grad, ce) < 1e-6);

  nn::Categorical<double>(z).cross_entropy_gradient(actions, w, grad);
  const auto ce_a = [&] {
    return weighted_sum(nn::Categorical<double>(z).cross_entropy(actions), w);
  };
  CHECK(gradient_error(z, grad, ce_a) < 1e-6);
}

TEST_CASE("Categorical rejects bad input", "[nn][categorical]") {
  nn::Tensor<double> z = nn::Tensor<double>::Zero(2, 3);
  z(1, 2) = std::nan("");
  CHECK_THROWS_WITH(nn::Categorical<double>(z), Catch::Contains("logit (1, 2) is"));
  z(1, 2) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(nn::Categorical<double>(z), std::invalid_argument);
  z.row(1).setConstant(-std::numeric_limits<double>::infinity());
  CHECK_THROWS_WITH(nn::Categorical<double>(z), Catch::Contains("every logit of row 1 is -inf"));
  CHECK_THROWS_WITH(nn::Categorical<double>(nn::Tensor<double>(0, 3)),
                    Catch::Contains("empty logits"));
  const nn::Categorical<double> d(nn::Tensor<double>::Zero(2, 3));
  CHECK_THROWS_WITH(d.log_prob({0}), Catch::Contains("1 actions for a batch of 2"));
  CHECK_THROWS_WITH(d.log_prob({0, 3}), Catch::Contains("action 3 of row 1 is outside [0, 3)"));
  nn::Tensor<double> g;
  CHECK_THROWS_WITH(d.policy_gradient({0, 1}, nn::Tensor<double>::Ones(3, 1), {}, g),
                    Catch::Contains("wlogp is 3x1, expected 2x1"));
  CHECK_THROWS_WITH(d.cross_entropy(nn::Tensor<double>::Ones(2, 4)),
                    Catch::Contains("target is 2x4, expected 2x3"));
}

namespace {
void check_fixture(const std::string& file) {
  INFO(file);
  const Fixture f(fixture_path(file));
  const auto z = f["logits"].as_batch<float>();
  const auto B = z.rows();
  const nn::Categorical<float> d(z);
  CHECK(close(d.probs(), f["probs"].as_batch<float>()));
  CHECK(close(d.log_probs(), f["log_probs"].as_batch<float>()));
  const auto actions = as_actions(f["actions"]);
  CHECK(close(d.log_prob(actions), f["log_prob"].as<float>(B, 1)));
  CHECK(close(d.entropy(), f["entropy"].as<float>(B, 1)));
  nn::Tensor<float> grad;
  d.policy_gradient(actions, f["wlogp"].as<float>(B, 1), f["went"].as<float>(B, 1), grad);
  CHECK(close(grad, f["dlogits"].as_batch<float>()));
  const auto w = f["ce_weights"].as<float>(B, 1);
  CHECK(close(d.cross_entropy(f["target"].as_batch<float>()), f["ce"].as<float>(B, 1)));
  d.cross_entropy_gradient(f["target"].as_batch<float>(), w, grad);
  CHECK(close(grad, f["dlogits_ce"].as_batch<float>()));
  const auto ta = as_actions(f["target_actions"]);
  CHECK(close(d.cross_entropy(ta), f["ce_actions"].as<float>(B, 1)));
  d.cross_entropy_gradient(ta, w, grad);
  CHECK(close(grad, f["dlogits_ce_actions"].as_batch<float>()));
}
}  // namespace

TEST_CASE("Categorical matches PyTorch", "[nn][categorical][pytorch]") {
  SECTION("small shape") {
    check_fixture("nn/categorical_small.lkfx");
  }
  SECTION("published policy head, batch 32, 25 actions") {
    check_fixture("nn/categorical_published.lkfx");
  }
}
