// The published switches of what ACT and the critic see: the azimuth column (actOnAzim) holds
// the agent-frame azimuth and its gradients are right, and a checkpoint of the other input
// width is refused by name while default models keep their shapes.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/agent/agent.hpp>
#include <lookaround/model/model_io.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace model_options_test {
using OG = Geometry<2, 3, 8, 8, 1>;
using OActions = ActionSpace<3, 3>;
using OModel = model::LookAroundModel<OG, OActions, double>;

// (batch, 4) proprioception: motion, elevation and agent-frame azimuth.
nn::Tensor<double> proprio4(int B, Rng& rng) {
  nn::Tensor<double> p(B, 4);
  for (int b = 0; b < B; ++b)
    p.row(b) << uniform_int(rng, 3) - 1, uniform_int(rng, 3) - 1, uniform_int(rng, 2),
        uniform_int(rng, OG::azimuths);
  return p;
}
OModel options_model(model::ModelOptions o, std::uint64_t seed) {
  o.init = nn::Init::pytorch;
  OModel m(o);
  Rng rng(seed);
  m.reset_parameters(rng);
  return m;
}
}  // namespace model_options_test
using namespace model_options_test;

TEST_CASE("actOnAzim: ACT and the critic see the azimuth in a 261st column", "[model]") {
  Rng rng(21);
  const auto views = random_tensor(4, OG::view_size, rng);
  nn::Tensor<double> p = proprio4(4, rng);
  model::ModelOptions on;
  on.act_on_azimuth = true;
  OModel with = options_model(on, 5), without = options_model({}, 5);
  with.set_training(false);
  without.set_training(false);
  OModel::StepCache a, b;
  with.step(views, p, 2, with.zero_state(4), a);
  without.step(views, p, 2, without.zero_state(4), b);
  REQUIRE(a.act_input.cols() == OModel::hidden + 5);
  REQUIRE(b.act_input.cols() == OModel::hidden + 4);
  // [h, d_elev, d_azim, elevation, azimuth, t], the published column order.
  CHECK(a.act_input.middleCols(OModel::hidden, 3) == p.leftCols(3));
  CHECK(a.act_input.col(OModel::hidden + 3) == p.col(3));
  CHECK(a.act_input.col(OModel::hidden + 4).isConstant(2.0));
  CHECK(b.act_input.col(OModel::hidden + 3).isConstant(2.0));
  // SENSE never sees the azimuth: the state is the same with and without the switch.
  CHECK(a.state.h == b.state.h);
  // Another azimuth changes ACT and the critic only with the switch on.
  nn::Tensor<double> turned = p;
  for (Eigen::Index b = 0; b < 4; ++b)
    turned(b, 3) = static_cast<double>((static_cast<int>(p(b, 3)) + 1) % OG::azimuths);
  OModel::StepCache a2, b2;
  with.step(views, turned, 2, with.zero_state(4), a2);
  without.step(views, turned, 2, without.zero_state(4), b2);
  CHECK_FALSE(a2.logits.isApprox(a.logits));
  CHECK_FALSE(a2.value.isApprox(a.value));
  CHECK(b2.logits == b.logits);
  // A 3-column proprioception has no azimuth: refused with the switch on, fine without.
  const nn::Tensor<double> p3 = p.leftCols(3);
  CHECK_THROWS_WITH(with.step(views, p3, 0, with.zero_state(4), a),
                    Catch::Contains("act_on_azimuth needs the azimuth"));
  OModel::StepCache b3;
  without.step(views, p3, 2, without.zero_state(4), b3);
  CHECK(b3.logits == b.logits);
}

TEST_CASE("actOnAzim: gradients of the wider ACT and critic match finite differences",
          "[model][gradcheck]") {
  Rng rng(22);
  model::ModelOptions on;
  on.act_on_azimuth = true;
  OModel m = options_model(on, 6);
  m.set_training(true);
  const int T = 2, B = 4;
  std::vector<nn::Tensor<double>> views, pro, r_logits, r_value;
  for (int t = 0; t < T; ++t) {
    views.push_back(random_tensor(B, OG::view_size, rng));
    pro.push_back(proprio4(B, rng));
    r_logits.push_back(random_tensor(B, OActions::size, rng));
    r_value.push_back(random_tensor(B, 1, rng));
  }
  std::vector<OModel::StepCache> caches(T);
  const auto run = [&](std::vector<OModel::StepCache>& c) {
    double loss = 0;
    for (int t = 0; t < T; ++t) {
      const auto k = static_cast<std::size_t>(t);
      m.step(views[k], pro[k], t, t == 0 ? m.zero_state(B) : c[k - 1].state, c[k],
             {false, true, true});
      loss += weighted_sum(c[k].logits, r_logits[k]) + weighted_sum(c[k].value, r_value[k]);
    }
    return loss;
  };
  run(caches);
  for (auto* p : m.parameters()) p->zero_grad();
  nn::Tensor<double> dh, dc;
  for (int t = T - 1; t >= 0; --t) {
    const auto k = static_cast<std::size_t>(t);
    m.backward_step(caches[k], nullptr, &r_logits[k], &r_value[k], dh, dc);
  }
  std::vector<OModel::StepCache> scratch(T);
  const auto loss = [&] { return run(scratch); };
  for (model::Part part : {model::Part::act, model::Part::critic, model::Part::aggregate})
    for (auto* p : m.parameters(part)) {
      CAPTURE(p->name);
      CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 24) < 1e-5);
    }
  // The azimuth's own weights learn.
  const auto* w = m.parameters(model::Part::act)[0];
  REQUIRE(w->value.cols() == OModel::hidden + 5);
  CHECK_FALSE(w->grad.col(OModel::hidden + 3).isZero());
}

TEST_CASE("actOnAzim: checkpoints of the other width are refused by name, defaults unchanged",
          "[model]") {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / "lookaround_act_on_azimuth";
  fs::create_directories(dir);
  using FModel = model::LookAroundModel<OG, OActions, float>;
  model::ModelOptions on;
  on.act_on_azimuth = true;
  FModel plain, wide(on);
  Rng rng(7);
  plain.reset_parameters(rng);
  wide.reset_parameters(rng);
  // A default model is the network it was before the switch: 260-wide heads, no new metadata.
  std::size_t values = 0;
  for (auto* p : plain.parameters()) values += static_cast<std::size_t>(p->value.size());
  std::size_t wide_values = 0;
  for (auto* p : wide.parameters()) wide_values += static_cast<std::size_t>(p->value.size());
  CHECK(plain.parameters(model::Part::act)[0]->value.cols() == 260);
  CHECK(plain.parameters(model::Part::critic)[0]->value.cols() == 260);
  CHECK(wide_values == values + 2 * 128);  // one more input column in ACT and in the critic
  CHECK(model::weights_checkpoint(plain).meta.empty());
  model::save_weights(dir / "plain.ckpt", plain);
  model::save_weights(dir / "wide.ckpt", wide);
  FModel plain2, wide2(on);
  CHECK_NOTHROW(model::load_weights(plain2, dir / "plain.ckpt"));
  CHECK_NOTHROW(model::load_weights(wide2, dir / "wide.ckpt"));
  CHECK(wide2.parameters(model::Part::act)[0]->value ==
        wide.parameters(model::Part::act)[0]->value);
  CHECK_THROWS_WITH(model::load_weights(plain2, dir / "wide.ckpt"),
                    Catch::Contains("act_on_azimuth = true") && Catch::Contains("261"));
  CHECK_THROWS_WITH(model::load_weights(wide2, dir / "plain.ckpt"),
                    Catch::Contains("act_on_azimuth = false"));
  fs::remove_all(dir);
}

TEST_CASE("the deployed Agent feeds ACT the azimuth its motions sum to", "[model]") {
  using AG = Geometry<2, 4, 8, 8, 1>;
  model::ModelOptions on;
  on.act_on_azimuth = true;
  model::LookAroundModel<AG, paper_actions, float> m(on);
  Rng rng(8);
  m.reset_parameters(rng);
  Agent<AG> agent(m, std::array<double, 1>{128.0});
  m.set_training(false);
  std::vector<std::uint8_t> view(AG::view_size, 100);
  nn::Tensor<float> v = nn::Tensor<float>::Constant(1, AG::view_size, (100.0f - 128.0f) / 255.0f);
  // The agent's frame: azimuth 0 at the start, then -1 -> 3 (mod 4), then +2 -> 1.
  const int deltas[3] = {0, -1, 2}, azimuths[3] = {0, 3, 1};
  decltype(m)::StepCache c;
  auto state = m.zero_state(1), before_last = state;
  for (int t = 0; t < 3; ++t) {
    before_last = state;
    agent.observe(view.data(), {0, deltas[t], 1});
    nn::Tensor<float> p(1, 4);
    p << 0.0f, static_cast<float>(deltas[t]), 1.0f, static_cast<float>(azimuths[t]);
    m.step(v, p, t, state, c, {false, true, false});
    state = c.state;
    CHECK(agent.probabilities().isApprox(nn::Categorical<float>(c.logits).probs(), 1e-5f));
  }
  // The last glimpse at another azimuth is another policy: the comparison above can fail.
  nn::Tensor<float> p(1, 4);
  p << 0.0f, 2.0f, 1.0f, 2.0f;
  m.step(v, p, 2, before_last, c, {false, true, false});
  CHECK_FALSE(agent.probabilities().isApprox(nn::Categorical<float>(c.logits).probs(), 1e-5f));
}
