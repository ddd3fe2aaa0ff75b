// The whole training loss's gradient against finite differences: one rollout of a tiny double
// model with every term switched on (reconstruction, policy gradient, entropy bonus, critic,
// imitation, sidekick rewards) and coefficients large enough that a sign or scale slip in any
// term moves some parameter's gradient far beyond the tolerance. The loss differentiated is the
// surrogate backpropagate differentiates: the advantages and returns held at their values (a
// policy gradient's stop-gradient), the actions replayed; at those values it equals
// LossStats::total().
#include <catch2/catch.hpp>
#include <lookaround/training/actor_critic_loss.hpp>
#include <support/gradcheck.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;

namespace whole_loss_test {
using WlG = Geometry<2, 4, 8, 8, 3>;
using WlModel = model::LookAroundModel<WlG, paper_actions, double>;
using WlRollout = rollout::Rollout<WlG, paper_actions, double>;
using WlEnv = LookAroundEnv<WlG, paper_actions, double>;
using Tensor = nn::Tensor<double>;
constexpr int kGlimpses = 4;
constexpr int kBatch = 5;
// Under ASan + UBSan a forward pass is ~50x slower: there the first case alone (the code paths
// are the same; the three run in the plain build). Eight coordinates a tensor in both: with two,
// a bias whose probed units were both inactive compared noise with zero.
constexpr std::size_t kProbes = 8;
#ifdef LOOKAROUND_SANITIZED
constexpr std::size_t kCases = 1;
#else
constexpr std::size_t kCases = 3;
#endif

// Learned motions (the policy gradient applies to them) that replay a fixed table, so every
// evaluation of the loss takes the same path whatever the parameters.
struct ReplayPolicy {
  static constexpr bool learned = true;
  static constexpr bool needs_logits = false;
  void choose(const policies::Choice<WlEnv, double>& c, std::span<int> actions, Rng&) const {
    for (std::size_t b = 0; b < actions.size(); ++b)
      actions[b] = static_cast<int>((7 * b + 11 * static_cast<std::size_t>(c.t) + 3) %
                                    static_cast<std::size_t>(paper_actions::size));
  }
};

// A sidekick reward that differs per item and step (it enters the returns, held fixed).
struct FixedRewards {
  static constexpr bool active = true;
  void begin_episode(const WlEnv&, std::span<const std::size_t>, int) {}
  void rewards(const WlEnv&, int t, std::span<double> out) {
    for (std::size_t b = 0; b < out.size(); ++b)
      out[b] += 0.02 * static_cast<double>(t + 1) - 0.01 * static_cast<double>(b);
  }
};

// The first motion is demonstrated (cross entropy), the later ones learned.
struct FirstStepDemonstrated {
  static constexpr bool active = true;
  bool supervises(int t, int) const { return t == 0; }
  void targets(const WlEnv&, std::span<const std::size_t>, int, std::span<int> out) {
    for (std::size_t b = 0; b < out.size(); ++b)
      out[b] = static_cast<int>((5 * b + 2) % static_cast<std::size_t>(paper_actions::size));
  }
  double weight() const { return 1.0; }
};

struct Fixture {
  Dataset<WlG> data = testing::scene_splits<WlG>(kBatch, 0, 13);
  ViewgridBatch<WlG, double> batch = preprocess<double>(data.train.viewgrids, data.mean());
  std::vector<std::size_t> items = std::vector<std::size_t>(kBatch, 0);

  // One training episode from fixed seeds with every hook on.
  void run(WlModel& m, WlRollout& ep) const {
    WlEnv env(batch);
    Rng rng(21);
    env.reset(rng);
    ReplayPolicy policy;
    FixedRewards reward;
    FirstStepDemonstrated imitate;
    rollout::RolloutOptions ro;
    ro.glimpses = kGlimpses;
    ro.learn_policy = true;
    ep.run(m, env, policy, rng, ro, reward, imitate, items);
  }
};

// The loss backpropagate differentiates, written out term by term from its definition: the
// advantages `adv` and returns `ret` are those of the reference episode.
double surrogate(const WlRollout& ep, const training::LossOptions& o,
                 const std::vector<Tensor>& adv, const std::vector<Tensor>& ret) {
  double loss = 0;
  for (const auto& e : ep.errors) loss += o.lambda_rec * e.mean();
  for (int t = 0; t + 1 < ep.length; ++t) {
    const auto k = static_cast<std::size_t>(t);
    const auto& c = ep.steps[k];
    const nn::Categorical<double> dist(c.logits);
    if (ep.from_model[k]) {
      loss -= o.lambda_act * o.reward_scale *
              (dist.log_prob(ep.actions[k]).array() * adv[k].array()).mean();
      loss -= o.lambda_act * o.entropy_coeff * dist.entropy().mean();
    }
    if (ep.supervised[k])
      loss += o.lambda_act * o.imitation_weight * dist.cross_entropy(ep.actions[k]).mean();
    if (o.advantage != training::Advantage::average)
      loss += o.lambda_act * o.critic_coeff * (c.value - ret[k]).array().square().mean();
  }
  return loss;
}

struct Case {
  const char* name;
  training::LossOptions options;
};

std::vector<Case> cases() {
  training::LossOptions base;
  base.reward_scale = 3.0;
  base.shaped_reward_scale = 2.0;
  base.critic_coeff = 0.5;
  base.entropy_coeff = 0.3;
  base.imitation_weight = 0.4;
  std::vector<Case> out;
  out.push_back({"published advantage, final error", base});
  auto gae = base;
  gae.advantage = training::Advantage::gae;
  gae.gae_lambda = 0.5;
  gae.reward = training::RewardSignal::error_reduction;
  gae.lambda_rec = 1.5;
  gae.lambda_act = 0.7;
  out.push_back({"GAE(0.5), error reduction, lambda_rec 1.5, lambda_act 0.7", gae});
  auto avg = base;
  avg.advantage = training::Advantage::average;
  avg.reward = training::RewardSignal::error_reduction;
  out.push_back({"average baseline (no critic), error reduction", avg});
  return out;
}
}  // namespace whole_loss_test

TEST_CASE("the whole loss: every term's gradient matches finite differences of the loss",
          "[training][gradcheck]") {
  using namespace whole_loss_test;
  const Fixture fx;
  const auto all = cases();
  for (std::size_t c = 0; c < kCases; ++c) {
    const Case& k = all[c];
    CAPTURE(k.name);
    const training::LossOptions& o = k.options;
    model::ModelOptions mo;
    mo.init = nn::Init::pytorch;
    WlModel m(mo);
    Rng init(4);
    m.reset_parameters(init);
    m.set_training(true);
    WlRollout ep;
    fx.run(m, ep);
    // Every kind of step is present: one demonstrated, the others learned.
    REQUIRE(ep.supervised[0]);
    REQUIRE(!ep.from_model[0]);
    REQUIRE(ep.from_model[1]);
    REQUIRE(ep.from_model[2]);
    const std::vector<double> baseline{0.01, -0.02, 0.03};
    const std::span<const double> b = o.advantage == training::Advantage::average
                                          ? std::span<const double>(baseline)
                                          : std::span<const double>();
    for (auto* p : m.parameters()) p->zero_grad();
    const training::LossStats stats = training::backpropagate(m, ep, o, b);

    // The advantages and returns the gradient holds fixed.
    const auto reward = training::transition_rewards(ep.errors, ep.shaped, o);
    const auto ret = training::returns(reward);
    std::vector<const Tensor*> values;
    for (int t = 0; t + 1 < kGlimpses; ++t) values.push_back(&ep.steps[t].value);
    const auto adv = training::advantages(reward, values, o, b);

    // At the reference point the written-out loss is the one LossStats reports (total() has
    // no lambdas: compare where they are 1).
    if (o.lambda_rec == 1 && o.lambda_act == 1)
      CHECK(surrogate(ep, o, adv, ret) == Approx(stats.total()).epsilon(1e-12));
    // Each term is large enough to matter.
    CHECK(std::abs(stats.policy) > 1e-3);
    CHECK(stats.entropy_bonus > 0.1);
    CHECK(stats.imitation > 0.1);
    if (o.advantage != training::Advantage::average) CHECK(stats.critic > 1e-3);

    WlRollout scratch;
    const auto loss = [&] {
      fx.run(m, scratch);
      return surrogate(scratch, o, adv, ret);
    };
    int checked = 0;
    for (auto* p : m.parameters()) {
      CAPTURE(p->name);
      if (p->name == "fuse.2.bias") {
        // It feeds a training-mode BatchNorm, which removes any shift: its gradient is zero.
        CHECK(p->grad.cwiseAbs().maxCoeff() < 1e-9);
        continue;
      }
      if (o.advantage == training::Advantage::average && p->name.rfind("critic", 0) == 0) {
        CHECK(p->grad.cwiseAbs().maxCoeff() == 0);  // no critic is trained
        continue;
      }
      CHECK(testing::gradient_error(p->value, p->grad, loss, 1e-6, kProbes) < 1e-5);
      ++checked;
    }
    CHECK(checked > 20);
  }
}
