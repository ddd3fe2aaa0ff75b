// The CompletionModel concept: the 2019 model satisfies it and a type missing a member does not;
// a linear test double runs through every consumer (Rollout, backpropagate, Trainer, the
// evaluator, the transfer harness) with the loss gradient exact; a model's view scores reach the
// policy, and only when the glimpse decoded.
#include <catch2/catch.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/model/completion_model.hpp>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/training/trainer.hpp>
#include <lookaround/transfer/task_model.hpp>
#include <lookaround/transfer/transfer_evaluator.hpp>
#include <support/gradcheck.hpp>
#include <support/linear_completion_model.hpp>
#include <support/scene_splits.hpp>
#include <support/toy_train_options.hpp>

using namespace lookaround;

namespace completion_model_test {
using CmG = Geometry<2, 4, 8, 8, 3>;
using A = paper_actions;
using Linear = testing::LinearCompletionModel<CmG, A, double>;
using Scored = testing::LinearCompletionModel<CmG, A, double, true>;
using Paper = model::LookAroundModel<CmG, A, float>;
using Tensor = nn::Tensor<double>;

// Types one requirement short: step hidden, parameters of the wrong type, a state without h.
struct NoStep : Linear {
  void step() = delete;
};
struct WrongParameters : Linear {
  int parameters() { return 0; }
};
struct NoH : Linear {
  struct State {
    Tensor c;
  };
};
struct Empty {};

static_assert(model::CompletionModel<Paper>);
static_assert(model::CompletionModel<model::LookAroundModel<CmG, A, double>>);
static_assert(model::CompletionModelOf<Paper, CmG, A, float>);
static_assert(!model::CompletionModelOf<Paper, CmG, A, double>);
static_assert(!model::HasViewScores<Paper>);
static_assert(model::CompletionModel<Linear> && !model::HasViewScores<Linear>);
static_assert(model::HasViewScores<Scored>);
static_assert(!model::CompletionModel<NoStep>);
static_assert(!model::CompletionModel<WrongParameters>);
static_assert(!model::CompletionModel<NoH>);
static_assert(!model::CompletionModel<Empty>);
static_assert(!model::HasViewScores<Empty>);
// The defaults instantiate the 2019 model's types exactly as before.
static_assert(
    std::is_same_v<rollout::Rollout<CmG, A, float>, rollout::Rollout<CmG, A, float, Paper>>);
static_assert(
    std::is_same_v<training::Trainer<CmG, A, float>,
                   training::Trainer<CmG, A, float, policies::LearnedPolicy,
                                     rollout::NoRewardShaping, rollout::NoImitation, Paper>>);

template <class M>
M initialised(std::uint64_t seed) {
  M m;
  Rng rng(seed);
  m.reset_parameters(rng);
  return m;
}

// Learned motions replaying a fixed table, so every evaluation of the loss takes one path.
struct CmReplay {
  static constexpr bool learned = true;
  static constexpr bool needs_logits = false;
  template <class Env>
  void choose(const policies::Choice<Env, double>& c, std::span<int> actions, Rng&) const {
    for (std::size_t b = 0; b < actions.size(); ++b)
      actions[b] = static_cast<int>((5 * b + 3 * static_cast<std::size_t>(c.t) + 1) %
                                    static_cast<std::size_t>(A::size));
  }
};

// Keeps what the policy saw of the view scores after each glimpse.
struct ScoreRecorder {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  std::vector<bool> had;
  std::vector<Tensor> seen;
  template <class Env>
  void choose(const policies::Choice<Env, double>& c, std::span<int> actions, Rng& rng) {
    had.push_back(c.view_scores != nullptr);
    seen.push_back(c.view_scores ? *c.view_scores : Tensor());
    for (int& a : actions) a = uniform_int(rng, A::size);
  }
};

// The same, declaring that it reads them: Rollout decodes for it whatever the options say.
struct NeedsScores : ScoreRecorder {
  static constexpr bool needs_view_scores = true;
};

struct CmFixture {
  Dataset<CmG> data = testing::scene_splits<CmG>(16, 8, 3);
  ViewgridBatch<CmG, double> batch = preprocess<double>(data.train.viewgrids, data.mean());

  template <class M, class Policy>
  void run(M& m, rollout::Rollout<CmG, A, double, M>& ep, Policy& policy, int T,
           rollout::Decode decode = rollout::Decode::every_step, bool learn = true) const {
    LookAroundEnv<CmG, A, double> env(batch);
    Rng rng(9);
    env.reset(rng);
    rollout::RolloutOptions ro;
    ro.glimpses = T;
    ro.learn_policy = learn;
    ro.decode = decode;
    ep.run(m, env, policy, rng, ro);
  }
};
}  // namespace completion_model_test

TEST_CASE("a linear CompletionModel: Rollout and backpropagate give the exact loss gradient",
          "[model][completion]") {
  using namespace completion_model_test;
  const CmFixture fx;
  Linear m = initialised<Linear>(2);
  CmReplay policy;
  rollout::Rollout<CmG, A, double, Linear> ep;
  constexpr int T = 3;
  fx.run(m, ep, policy, T);
  // h is the running mean of the projected views: h_1 = (h_0 + x_1 W^T) / 2.
  REQUIRE(ep.steps[1].state.h.cols() == Linear::hidden);
  const Tensor x1 = ep.steps[1].views * m.parameters(model::Part::sense)[0]->value.transpose();
  CHECK((ep.steps[1].state.h - (ep.steps[0].state.h + x1) / 2).cwiseAbs().maxCoeff() < 1e-12);

  training::LossOptions o;
  o.critic_coeff = 0.5;
  o.entropy_coeff = 0.2;
  for (auto* p : m.parameters()) p->zero_grad();
  const training::LossStats stats = training::backpropagate(m, ep, o);
  CHECK(stats.reconstruction > 0);
  CHECK(std::abs(stats.policy) > 1e-4);
  // The surrogate backpropagate differentiates: advantages and returns held at their values.
  const auto reward = training::transition_rewards(ep.errors, ep.shaped, o);
  const auto ret = training::returns(reward);
  std::vector<const Tensor*> values;
  for (int t = 0; t + 1 < T; ++t) values.push_back(&ep.steps[static_cast<std::size_t>(t)].value);
  const auto adv = training::advantages(reward, values, o, {});
  rollout::Rollout<CmG, A, double, Linear> scratch;
  const auto loss = [&] {
    fx.run(m, scratch, policy, T);
    double l = 0;
    for (const auto& e : scratch.errors) l += o.lambda_rec * e.mean();
    for (std::size_t k = 0; k + 1 < static_cast<std::size_t>(T); ++k) {
      const auto& c = scratch.steps[k];
      const nn::Categorical<double> dist(c.logits);
      l -= o.reward_scale * (dist.log_prob(scratch.actions[k]).array() * adv[k].array()).mean();
      l -= o.entropy_coeff * dist.entropy().mean();
      l += o.critic_coeff * (c.value - ret[k]).array().square().mean();
    }
    return l;
  };
  CHECK(loss() == Approx(stats.total()).epsilon(1e-12));
  for (auto* p : m.parameters()) {
    CAPTURE(p->name);
    CHECK(p->grad.cwiseAbs().maxCoeff() > 0);
    CHECK(testing::gradient_error(p->value, p->grad, loss, 1e-6, 40) < 1e-6);
  }
}

TEST_CASE("a linear CompletionModel trains, validates and evaluates through the library",
          "[model][completion]") {
  using namespace completion_model_test;
  const CmFixture fx;
  Linear m = initialised<Linear>(5);
  auto opts = testing::toy_train_options(0);
  opts.lr = 3e-2;
  training::Trainer trainer(m, opts);  // deduces the model from the argument
  static_assert(
      std::is_same_v<decltype(trainer),
                     training::Trainer<CmG, A, double, policies::LearnedPolicy,
                                       rollout::NoRewardShaping, rollout::NoImitation, Linear>>);
  trainer.set_mean(fx.data.mean());
  const std::vector<std::size_t> items{0, 1, 2, 3, 4, 5, 6, 7};
  const double before = trainer.validate(fx.data.val);
  double first = 0, last = 0;
  for (int i = 0; i < 40; ++i) {
    const double e = trainer.iteration(fx.data.train, items, 1).reconstruction;
    (i == 0 ? first : last) = e;
  }
  CHECK(std::isfinite(before));
  CHECK(last < 0.8 * first);
  CHECK(trainer.validate(fx.data.val) < before);

  // The evaluator's protocol on it: pasting seen views can only lower each episode's error.
  evaluation::EvaluationOptions eo;
  eo.episode_length = 3;
  const auto pasted = evaluation::evaluate_errors(m, fx.data.val.viewgrids, fx.data.mean(),
                                                  policies::RandomPolicy{}, eo);
  eo.memorize = false;
  const auto raw = evaluation::evaluate_errors(m, fx.data.val.viewgrids, fx.data.mean(),
                                               policies::RandomPolicy{}, eo);
  REQUIRE(pasted.viewgrids == fx.data.val.size());
  CHECK(pasted.actions == raw.actions);
  for (std::size_t v = 0; v < pasted.viewgrids; ++v)
    for (int s = 0; s < CmG::views; ++s)
      for (int t = 0; t < 3; ++t) CHECK(pasted.at(v, s, t) <= raw.at(v, s, t) + 1e-12);
  CHECK(std::isfinite(
      evaluation::evaluate_one_view(m, fx.data.val.viewgrids, fx.data.mean()).average));
}

TEST_CASE("a linear CompletionModel as the transfer trunk: its states are M::hidden wide",
          "[model][completion]") {
  using namespace completion_model_test;
  const CmFixture fx;
  Linear m = initialised<Linear>(6);
  const auto states = transfer::collect_states(m, fx.data.val, fx.data.mean(), 2, 1, 11);
  REQUIRE(states.h.size() == 2);
  REQUIRE(states.h[1].cols() == Linear::hidden);
  // The same episodes written out: one batch, random starts and motions from the seed.
  Rng rng(11);
  const auto batch = preprocess<double>(fx.data.val.viewgrids, fx.data.mean());
  LookAroundEnv<CmG, A, double> env(batch);
  env.reset(rng);
  policies::RandomPolicy random;
  rollout::RolloutOptions ro;
  ro.glimpses = 2;
  ro.decode = rollout::Decode::never;
  ro.errors = false;
  rollout::Rollout<CmG, A, double, Linear> ep;
  ep.run(m, env, random, rng, ro);
  CHECK(states.h[0] == ep.state(0));
  CHECK(states.h[1] == ep.state(1));

  // The harness's pose estimation runs on the model's own reconstruction.
  transfer::TransferOptions to;
  to.episode_length = 2;
  to.pose = true;
  const auto scores = transfer::evaluate_transfer(m, policies::RandomPolicy{}, nullptr, fx.data.val,
                                                  fx.data.mean(), to);
  CHECK(scores.episodes == fx.data.val.size() * CmG::views);
  CHECK(std::isfinite(scores.at("pose_azimuth")));
}

TEST_CASE("Choice::view_scores: a model's scores reach the policy when the glimpse decoded",
          "[model][completion]") {
  using namespace completion_model_test;
  const CmFixture fx;
  constexpr int T = 4;
  Scored scored = initialised<Scored>(7);
  rollout::Rollout<CmG, A, double, Scored> ep;
  ScoreRecorder every;
  fx.run(scored, ep, every, T, rollout::Decode::every_step, false);
  REQUIRE(every.had.size() == T - 1);
  for (std::size_t k = 0; k + 1 < T; ++k) {
    CAPTURE(k);
    REQUIRE(every.had[k]);
    const Tensor& kept = ep.steps[k].view_scores;
    REQUIRE(kept.rows() == static_cast<Eigen::Index>(fx.data.train.size()));
    REQUIRE(kept.cols() == CmG::views);
    CHECK(every.seen[k] == kept);
    // The double's score: the mean predicted value of the view.
    CHECK(kept(1, 5) ==
          Approx(ep.steps[k].prediction.row(1).segment(5 * CmG::view_size, CmG::view_size).mean()));
  }
  // Glimpses that did not decode hand none, nor does a model without scores.
  ScoreRecorder last;
  fx.run(scored, ep, last, T, rollout::Decode::last_step, false);
  CHECK(last.had == std::vector<bool>(T - 1, false));
  NeedsScores needs;
  fx.run(scored, ep, needs, T, rollout::Decode::never, false);
  CHECK(needs.had == std::vector<bool>(T - 1, true));
  CHECK(needs.seen[1] == ep.steps[1].view_scores);
  Linear plain = initialised<Linear>(7);
  rollout::Rollout<CmG, A, double, Linear> plain_ep;
  ScoreRecorder none;
  fx.run(plain, plain_ep, none, T, rollout::Decode::every_step, false);
  CHECK(none.had == std::vector<bool>(T - 1, false));
}
