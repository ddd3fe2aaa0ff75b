// The eager decoder (RolloutOptions::eager_reconstruction_weight): each glimpse's DECODE
// backward right after its forward gives backpropagate the gradients of the plain order (up to
// the order DECODE's parameter gradients are summed in), and one glimpse's DECODE buffers serve
// every glimpse of the episode.
#include <catch2/catch.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/training/actor_critic_loss.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;

namespace eager_decoder_test {
using EgG = Geometry<2, 4, 8, 8, 3>;
using EgModel = model::LookAroundModel<EgG, paper_actions, float>;

struct Run {
  std::vector<nn::Tensor<float>> grads;
  training::LossStats stats;
};

// One training episode of T glimpses from fixed seeds, eager or not, and its gradients.
Run gradients(EgModel& m, const DatasetSplit<EgG>& split, const std::array<double, 3>& mean,
              double eager, double lambda_rec, rollout::Rollout<EgG, paper_actions, float>& ep) {
  const auto batch = preprocess<float>(split.viewgrids, mean);
  LookAroundEnv<EgG, paper_actions, float> env(batch);
  Rng rng(11);
  env.reset(rng);
  policies::LearnedPolicy policy;
  rollout::RolloutOptions ro;
  ro.glimpses = 4;
  ro.learn_policy = true;
  ro.eager_reconstruction_weight = eager;
  for (auto* p : m.parameters()) p->grad.setZero();
  ep.run(m, env, policy, rng, ro);
  training::LossOptions lo;
  lo.lambda_rec = lambda_rec;
  Run r;
  r.stats = training::backpropagate(m, ep, lo);
  for (auto* p : m.parameters()) r.grads.push_back(p->grad);
  return r;
}
}  // namespace eager_decoder_test
using eager_decoder_test::EgG;
using eager_decoder_test::EgModel;
using eager_decoder_test::gradients;
using eager_decoder_test::Run;

TEST_CASE("eager decoder: backpropagate's gradients as in the plain order, one DECODE set",
          "[training]") {
  const auto data = testing::scene_splits<EgG>(6, 0, 7);
  for (bool normalize : {false, true}) {
    CAPTURE(normalize);
    model::ModelOptions mo;
    mo.normalize_decoder_input = normalize;
    EgModel m(mo);
    Rng rng(5);
    m.reset_parameters(rng);
    m.set_training(true);
    const EgModel start = m;  // the same BatchNorm running statistics for both runs
    rollout::Rollout<EgG, paper_actions, float> plain_ep, eager_ep;
    const Run plain = gradients(m, data.train, data.mean(), 0, 2.0, plain_ep);
    m = start;
    const Run eager = gradients(m, data.train, data.mean(), 2.0, 2.0, eager_ep);
    CHECK(eager.stats.total() == plain.stats.total());
    REQUIRE(eager.grads.size() == plain.grads.size());
    const auto params = m.parameters();
    int nonzero = 0;
    for (std::size_t k = 0; k < plain.grads.size(); ++k) {
      CAPTURE(params[k]->name);
      const double scale =
          std::max(1e-6, static_cast<double>(plain.grads[k].cwiseAbs().maxCoeff()));
      CHECK(static_cast<double>((eager.grads[k] - plain.grads[k]).cwiseAbs().maxCoeff()) <
            1e-4 * scale);
      nonzero += plain.grads[k].cwiseAbs().maxCoeff() > 0;
    }
    CHECK(nonzero > 20);  // the comparison covers real gradients, DECODE's and the trunk's
    // One set of DECODE buffers: only the last glimpse holds a prediction.
    for (std::size_t t = 0; t + 1 < eager_ep.steps.size(); ++t)
      CHECK(eager_ep.steps[t].prediction.size() == 0);
    CHECK(eager_ep.steps.back().prediction.rows() == 6);
    // The errors (and so the rewards) are those of the plain run.
    for (std::size_t t = 0; t < plain_ep.errors.size(); ++t)
      CHECK(eager_ep.errors[t] == plain_ep.errors[t]);
    // Run again: the buffers circulate, still one set.
    m = start;
    gradients(m, data.train, data.mean(), 2.0, 2.0, eager_ep);
    for (std::size_t t = 0; t + 1 < eager_ep.steps.size(); ++t)
      CHECK(eager_ep.steps[t].prediction.size() == 0);
  }
}

TEST_CASE("eager decoder: a weight other than lambda_rec is refused", "[training]") {
  const auto data = testing::scene_splits<EgG>(4, 0, 8);
  EgModel m;
  Rng rng(6);
  m.reset_parameters(rng);
  m.set_training(true);
  rollout::Rollout<EgG, paper_actions, float> ep;
  CHECK_THROWS_WITH(gradients(m, data.train, data.mean(), 1.0, 2.0, ep),
                    Catch::Contains("eager reconstruction weight 1"));
}
