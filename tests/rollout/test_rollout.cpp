// The rollout engine: it reproduces a glimpse loop written out by hand over model.step on a fixed
// seed, decoding only the last glimpse gives that glimpse's result of decoding every one, an
// observer model sees the same glimpses, and the hooks and random motion take the steps they say.
#include <catch2/catch.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/rollout/rollout.hpp>

using namespace lookaround;
using RG = Geometry<2, 4, 8, 8, 1>;
using RModel = model::LookAroundModel<RG, paper_actions, float>;
using REnv = LookAroundEnv<RG, paper_actions, float>;

namespace {
ViewgridBatch<RG, float> rollout_batch(std::size_t n, std::uint64_t seed) {
  ViewgridBatch<RG, std::uint8_t> raw(n);
  Rng rng(seed);
  for (std::size_t k = 0; k < n * RG::grid_size; ++k)
    raw.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return preprocess<float>(raw, std::array<double, 1>{128.0});
}
RModel rollout_model(std::uint64_t seed) {
  RModel m;
  Rng rng(seed);
  m.reset_parameters(rng);
  m.set_training(false);
  return m;
}

// The loop as the trainer and evaluator wrote it before the engine: every glimpse decoded, seen
// views pasted in when `memorize`, the learned policy's heads at every glimpse but the last.
struct HandLoop {
  std::vector<nn::Tensor<float>> errors;
  std::vector<std::vector<int>> actions;
  std::vector<nn::Tensor<float>> predictions;
};
HandLoop hand_loop(RModel& m, REnv& env, int T, Rng& rng, bool memorize) {
  HandLoop out;
  const auto B = static_cast<Eigen::Index>(env.size());
  nn::Tensor<float> targets(B, RG::grid_size), views, proprio;
  env.targets(targets.data());
  std::vector<RModel::StepCache> c(static_cast<std::size_t>(T));
  const auto zero = m.zero_state(B);
  policies::LearnedPolicy policy;
  for (int t = 0; t < T; ++t) {
    const auto k = static_cast<std::size_t>(t);
    views.resize(B, RG::view_size);
    env.glimpses(views.data());
    rollout::proprio_tensor(env, proprio);
    const bool last = t == T - 1;
    m.step(views, proprio, t, t == 0 ? zero : c[k - 1].state, c[k], {true, !last, !last});
    if (memorize) rollout::paste_seen_views(env, c[k].prediction);
    out.predictions.push_back(c[k].prediction);
    out.errors.push_back(nn::mse_per_row(c[k].prediction, targets));
    if (last) break;
    std::vector<int> act(env.size());
    policy.choose(policies::Choice<REnv, float>{env, &c[k].logits, t, T}, act, rng);
    env.step(act);
    out.actions.push_back(act);
  }
  return out;
}

// Marks one step as demonstrated (always action 0) and pays 1 per transition.
struct DemoFirstStep {
  static constexpr bool active = true;
  bool supervises(int t, int) const { return t == 0; }
  void targets(const REnv&, std::span<const std::size_t>, int, std::span<int> out) const {
    for (int& a : out) a = 0;
  }
  double weight() const { return 1.0; }
};
struct PayOne {
  static constexpr bool active = true;
  int episodes = 0;
  void begin_episode(const REnv&, std::span<const std::size_t>, int) { ++episodes; }
  void rewards(const REnv&, int t, std::span<float> out) const {
    for (float& r : out) r += static_cast<float>(t + 1);
  }
};
}  // namespace

TEST_CASE("the rollout reproduces the hand-written glimpse loop on a fixed seed") {
  const auto batch = rollout_batch(6, 3);
  const int T = 4;
  for (const bool memorize : {false, true}) {
    RModel a = rollout_model(5), b = rollout_model(5);
    REnv ea(batch), eb(batch);
    Rng start_a(9), start_b(9);
    ea.reset(start_a);
    eb.reset(start_b);
    Rng ra(11), rb(11);
    const HandLoop ref = hand_loop(a, ea, T, ra, memorize);
    rollout::Rollout<RG, paper_actions, float> r;
    rollout::RolloutOptions o;
    o.glimpses = T;
    o.memorize = memorize;
    o.learn_policy = true;
    policies::LearnedPolicy policy;
    r.run(b, eb, policy, rb, o);
    REQUIRE(r.errors.size() == ref.errors.size());
    for (int t = 0; t < T; ++t) {
      const auto k = static_cast<std::size_t>(t);
      CHECK(r.errors[k] == ref.errors[k]);
      CHECK(r.steps[k].prediction == ref.predictions[k]);
      if (t < T - 1) CHECK(r.actions[k] == ref.actions[k]);
    }
    CHECK(r.final_error() == static_cast<double>(ref.errors.back().mean()));
    CHECK(ra() == rb());  // the same number of draws
    CHECK(std::all_of(r.from_model.begin(), r.from_model.end(), [](char f) { return f == 1; }));
  }
}

TEST_CASE("decoding only the last glimpse equals decoding every one, at the last") {
  const auto batch = rollout_batch(5, 4);
  const int T = 3;
  RModel m = rollout_model(6);
  rollout::RolloutOptions every;
  every.glimpses = T;
  every.memorize = true;
  auto last = every;
  last.decode = rollout::Decode::last_step;
  rollout::Rollout<RG, paper_actions, float> a, b;
  policies::RandomPolicy random;
  REnv ea(batch), eb(batch);
  Rng sa(2), sb(2);
  ea.reset(sa);
  eb.reset(sb);
  Rng ra(8), rb(8);
  a.run(m, ea, random, ra, every);
  b.run(m, eb, random, rb, last);
  CHECK(a.actions == b.actions);
  CHECK(a.steps.back().prediction == b.steps.back().prediction);
  CHECK(a.errors.back() == b.errors.back());
  CHECK(b.errors.front().size() == 0);  // not decoded, so no error
  CHECK(b.steps.front().parts.decode == false);
  for (int t = 0; t < T; ++t) CHECK(a.state(t) == b.state(t));
}

TEST_CASE("an observer model steps on the rollout's glimpses") {
  const auto batch = rollout_batch(4, 5);
  RModel agent = rollout_model(7), trunk = rollout_model(8);
  rollout::RolloutOptions o;
  o.glimpses = 3;
  o.decode = rollout::Decode::never;
  o.errors = false;
  policies::RandomPolicy random;
  rollout::Rollout<RG, paper_actions, float> with, alone, of_trunk;
  with.observer = &trunk;
  REnv e1(batch), e2(batch), e3(batch);
  for (REnv* e : {&e1, &e2, &e3}) e->reset(std::vector<GridPosition>(4, GridPosition{1, 2}));
  Rng r1(3), r2(3), r3(3);
  with.run(agent, e1, random, r1, o);
  alone.run(agent, e2, random, r2, o);
  of_trunk.run(trunk, e3, random, r3, o);  // the same motions: RandomPolicy ignores the model
  CHECK(with.actions == alone.actions);
  for (int t = 0; t < 3; ++t) {
    CHECK(with.state(t) == of_trunk.state(t));                                 // the observer's
    CHECK(with.steps[static_cast<std::size_t>(t)].state.h == alone.state(t));  // the agent's
    CHECK_FALSE(with.state(t) == alone.state(t));
  }
}

TEST_CASE("the rollout's hooks and random motion take the steps they say") {
  const auto batch = rollout_batch(4, 6);
  RModel m = rollout_model(9);
  REnv env(batch);
  Rng rng(1);
  env.reset(rng);
  rollout::RolloutOptions o;
  o.glimpses = 3;
  o.learn_policy = true;
  o.random_motion = true;
  PayOne pay;
  DemoFirstStep demo;
  const std::vector<std::size_t> items{0, 1, 2, 3};
  policies::LearnedPolicy policy;
  rollout::Rollout<RG, paper_actions, float> r;
  r.run(m, env, policy, rng, o, pay, demo, items);
  CHECK(pay.episodes == 1);
  CHECK(r.supervised == std::vector<char>{1, 0});
  CHECK(r.from_model == std::vector<char>{0, 0});  // step 1 moved at random
  CHECK(r.actions[0] == std::vector<int>(4, 0));
  CHECK(r.shaped[0](0, 0) == 1.0f);
  CHECK(r.shaped[1](3, 0) == 2.0f);
  CHECK(r.steps[0].parts.critic);
  CHECK_FALSE(r.steps[2].parts.act);
  o.glimpses = 0;
  CHECK_THROWS_WITH(r.run(m, env, policy, rng, o), Catch::Contains("glimpses must be >= 1"));
}

TEST_CASE("a model with unknown elevation rolls its episodes' targets and proprioception") {
  // Each view holds its own (elevation, azimuth) code, so the targets show the frame.
  ViewgridBatch<RG, float> coded(2);
  for (std::size_t i = 0; i < 2; ++i)
    for (int e = 0; e < RG::elevations; ++e)
      for (int a = 0; a < RG::azimuths; ++a)
        coded.view(i, e, a).setConstant(static_cast<float>(10 * e + a));
  model::ModelOptions mo;
  mo.known_elevation = false;
  RModel known = rollout_model(3), unknown(mo);
  rollout::RolloutOptions o;
  o.glimpses = 2;
  policies::RandomPolicy random;
  rollout::Rollout<RG, paper_actions, float> ep;
  REnv env(coded);
  const std::vector<GridPosition> starts{{1, 3}, {0, 1}};
  for (const bool is_known : {false, true}) {
    env.reset(starts);
    Rng rng(4);
    ep.run(is_known ? known : unknown, env, random, rng, o);
    CHECK(env.known_elevation() == is_known);
    for (std::size_t i = 0; i < 2; ++i)
      for (int e = 0; e < RG::elevations; ++e)
        for (int a = 0; a < RG::azimuths; ++a) {
          const int te = is_known ? e : (e + starts[i].elevation) % RG::elevations;
          const int ta = (a + starts[i].azimuth) % RG::azimuths;
          CHECK(ep.targets(static_cast<Eigen::Index>(i), RG::view_index(e, a) * RG::view_size) ==
                static_cast<float>(10 * te + ta));
        }
  }
  // The first glimpse's proprioception shows elevation 0 while it is unknown.
  env.reset(starts);
  Rng rng(4);
  ep.run(unknown, env, random, rng, o);
  nn::Tensor<float> p;
  REnv again(coded);
  again.set_known_elevation(false);
  again.reset(starts);
  rollout::proprio_tensor(again, p);
  CHECK(p(0, 2) == 0.0f);
  CHECK(p(1, 2) == 0.0f);
  // A transfer observer must predict in the model's frame.
  ep.observer = &known;
  env.reset(starts);
  CHECK_THROWS_WITH(ep.run(unknown, env, random, rng, o), Catch::Contains("known_elevation"));
}

TEST_CASE("the proprioception's fourth column is the azimuth in the agent's frame") {
  const auto batch = rollout_batch(2, 9);
  REnv env(batch);
  env.reset(std::vector<GridPosition>{{0, 3}, {1, 1}});
  const std::array<int, 2> moves{paper_actions::index({0, 2}), paper_actions::index({1, -1})};
  env.step(moves);
  nn::Tensor<float> p;
  rollout::proprio_tensor(env, p);
  REQUIRE(p.cols() == 4);
  CHECK(p(0, 3) == 2.0f);  // absolute 3 + 2 = 1 (mod 4), the start's 3 is 0: agent azimuth 2
  CHECK(p(1, 3) == 3.0f);  // absolute 1 - 1 = 0, the start's 1 is 0: agent azimuth -1 = 3
  CHECK(p(0, 1) == 2.0f);
  CHECK(p(1, 2) == 1.0f);  // the elevation stays absolute while it is known
}
