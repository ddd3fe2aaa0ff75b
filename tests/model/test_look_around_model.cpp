#include <catch2/catch.hpp>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/model/model_io.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace {
using Tiny = Geometry<2, 3, 8, 8, 1>;
using TinyActions = ActionSpace<3, 3>;
using TinyModel = model::LookAroundModel<Tiny, TinyActions, double>;

struct Inputs {
  std::vector<nn::Tensor<double>> views, proprio, r_pred, r_logits, r_value;
};

Inputs make_inputs(int T, int B, Rng& rng) {
  Inputs in;
  for (int t = 0; t < T; ++t) {
    in.views.push_back(random_tensor(B, Tiny::view_size, rng));
    nn::Tensor<double> p(B, 3);
    for (int b = 0; b < B; ++b)
      p.row(b) << uniform_int(rng, 3) - 1, uniform_int(rng, 3) - 1, uniform_int(rng, 2);
    in.proprio.push_back(p);
    in.r_pred.push_back(random_tensor(B, Tiny::grid_size, rng));
    in.r_logits.push_back(random_tensor(B, TinyActions::size, rng));
    in.r_value.push_back(random_tensor(B, 1, rng));
  }
  return in;
}

// The test loss: a fixed random linear function of every output of every glimpse.
double run(TinyModel& m, const Inputs& in, std::vector<TinyModel::StepCache>& caches) {
  double loss = 0;
  const int T = static_cast<int>(in.views.size());
  caches.resize(static_cast<std::size_t>(T));
  auto state = m.zero_state(in.views[0].rows());
  for (int t = 0; t < T; ++t) {
    auto& c = caches[static_cast<std::size_t>(t)];
    m.step(in.views[t], in.proprio[t], t, t == 0 ? state : caches[t - 1].state, c);
    loss += weighted_sum(c.prediction, in.r_pred[t]) + weighted_sum(c.logits, in.r_logits[t]) +
            weighted_sum(c.value, in.r_value[t]);
  }
  return loss;
}
}  // namespace

// Under ASan + UBSan every forward pass of the whole model is ~50x slower, and probing every
// tensor made this one test take 13 minutes of CI there. The sanitizers need the code paths,
// not the statistics: one backward pass runs every layer, so there every 4th tensor is probed
// (still 24 coordinates: with 4, small-gradient tensors such as critic.2.bias fail on noise).
#ifdef LOOKAROUND_SANITIZED
constexpr std::size_t probe_every = 4;
#else
constexpr std::size_t probe_every = 1;
#endif

TEST_CASE("whole-model gradients through 3 glimpses match finite differences",
          "[model][gradcheck]") {
  for (bool normalize : {true, false}) {
    CAPTURE(normalize);
    Rng rng(3);
    model::ModelOptions options;
    options.init = nn::Init::pytorch;
    options.normalize_decoder_input = normalize;
    options.temperature = 1.5;
    TinyModel m(options);
    m.reset_parameters(rng);
    m.set_training(true);
    const Inputs in = make_inputs(3, 4, rng);
    std::vector<TinyModel::StepCache> caches;
    run(m, in, caches);
    for (auto* p : m.parameters()) p->zero_grad();
    nn::Tensor<double> dh, dc;
    for (int t = 2; t >= 0; --t)
      m.backward_step(caches[t], &in.r_pred[t], &in.r_logits[t], &in.r_value[t], dh, dc);
    std::vector<TinyModel::StepCache> scratch;
    const auto loss = [&] { return run(m, in, scratch); };
    std::size_t index = 0;
    for (auto* p : m.parameters()) {
      CAPTURE(p->name);
      if (p->name == "fuse.2.bias") {
        // It feeds a training-mode BatchNorm, which removes any shift: its gradient is zero.
        CHECK(p->grad.cwiseAbs().maxCoeff() < 1e-9);
        continue;
      }
      if (index++ % probe_every != 0) continue;
      CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 24) < 1e-5);
    }
  }
}

TEST_CASE("DECODE's gradient holds when memorised views are pasted over the prediction",
          "[model][gradcheck]") {
  // DECODE's backward reads its last LeakyReLU's sign back from the prediction, which
  // memorisation overwrites with the seen views; their loss gradient is zero, so the gradient
  // is still that of the pasted prediction's loss. The pasted targets have the opposite sign.
  Rng rng(9);
  model::ModelOptions options;
  options.init = nn::Init::pytorch;
  TinyModel m(options);
  m.reset_parameters(rng);
  m.set_training(true);
  const Inputs in = make_inputs(1, 4, rng);
  const nn::Tensor<double> target = random_tensor(4, Tiny::grid_size, rng);
  TinyModel::StepCache c;
  nn::Tensor<double> pasted_target = target;
  const auto pasted_loss = [&](TinyModel::StepCache& k) {
    m.step(in.views[0], in.proprio[0], 0, m.zero_state(4), k, {true, false, false});
    for (Eigen::Index b = 0; b < 4; ++b)
      for (int i = 0; i < Tiny::view_size; ++i) {  // view 0 is seen
        pasted_target(b, i) = k.prediction(b, i) > 0 ? -0.5 : 0.5;
        k.prediction(b, i) = pasted_target(b, i);
      }
    return (k.prediction - pasted_target).squaredNorm();
  };
  pasted_loss(c);
  const nn::Tensor<double> d_prediction = 2.0 * (c.prediction - pasted_target);
  CHECK(d_prediction.leftCols(Tiny::view_size).isZero(0));
  for (auto* p : m.parameters()) p->zero_grad();
  nn::Tensor<double> dh, dc;
  m.backward_step(c, &d_prediction, nullptr, nullptr, dh, dc);
  TinyModel::StepCache scratch;
  const auto loss = [&] { return pasted_loss(scratch); };
  for (auto* p : m.parameters(model::Part::decode)) {
    CAPTURE(p->name);
    CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 24) < 1e-5);
  }
}

TEST_CASE("frozen SENSE and FUSE get no gradient while the rest still learns", "[model]") {
  Rng rng(4);
  TinyModel m;
  m.reset_parameters(rng);
  m.set_frozen(model::Part::sense, true);
  m.set_frozen(model::Part::fuse, true);
  CHECK(m.frozen(model::Part::sense));
  CHECK_FALSE(m.frozen(model::Part::aggregate));
  const Inputs in = make_inputs(2, 3, rng);
  std::vector<TinyModel::StepCache> caches;
  run(m, in, caches);
  for (auto* p : m.parameters()) p->zero_grad();
  nn::Tensor<double> dh, dc;
  for (int t = 1; t >= 0; --t)
    m.backward_step(caches[t], &in.r_pred[t], &in.r_logits[t], &in.r_value[t], dh, dc);
  for (auto* p : m.parameters(model::Part::sense)) CHECK(p->grad.isZero());
  for (auto* p : m.parameters(model::Part::fuse)) CHECK(p->grad.isZero());
  for (auto* p : m.parameters(model::Part::aggregate)) CHECK_FALSE(p->grad.isZero());
  for (auto* p : m.parameters(model::Part::decode)) CHECK_FALSE(p->grad.isZero());
}

TEST_CASE("a frozen SENSE keeps no caches, gives the same outputs, refuses a late unfreeze",
          "[model]") {
  Rng rng(6);
  TinyModel m;
  m.reset_parameters(rng);
  const Inputs in = make_inputs(1, 3, rng);
  TinyModel::StepCache live, frozen;
  const auto s0 = m.zero_state(3);
  m.step(in.views[0], in.proprio[0], 0, s0, live);
  m.set_frozen(model::Part::sense, true);
  m.step(in.views[0], in.proprio[0], 0, s0, frozen);
  CHECK(live.sense_cached);
  CHECK_FALSE(frozen.sense_cached);
  CHECK(live.sense.first_out.size() > 0);
  CHECK(frozen.sense.first_out.size() == 0);
  CHECK(frozen.image_features == live.image_features);
  CHECK(frozen.prediction == live.prediction);
  m.set_frozen(model::Part::sense, false);
  nn::Tensor<double> dh, dc;
  CHECK_THROWS_WITH(m.backward_step(frozen, &in.r_pred[0], nullptr, nullptr, dh, dc),
                    Catch::Contains("SENSE was frozen"));
}

TEST_CASE("an inference step keeps no caches, gives the same outputs, refuses backward",
          "[model]") {
  Rng rng(7);
  TinyModel m;
  m.reset_parameters(rng);
  m.set_training(false);
  const Inputs in = make_inputs(2, 3, rng);
  TinyModel::StepCache kept[2], bare[2];
  const auto s0 = m.zero_state(3);
  const model::StepParts infer{.keep_caches = false};
  for (int t = 0; t < 2; ++t) {
    m.step(in.views[t], in.proprio[t], t, t == 0 ? s0 : kept[0].state, kept[t]);
    m.step(in.views[t], in.proprio[t], t, t == 0 ? s0 : bare[0].state, bare[t], infer);
    CHECK_FALSE(bare[t].sense_cached);
    CHECK(bare[t].sense.first_out.size() == 0);
    CHECK(bare[t].fuse0.x.size() == 0);
    CHECK(bare[t].lstm.x.size() == 0);
    CHECK(kept[t].lstm.x.size() > 0);
    CHECK(bare[t].state.h == kept[t].state.h);
    CHECK(bare[t].state.c == kept[t].state.c);
    CHECK(bare[t].logits == kept[t].logits);
    CHECK(bare[t].value == kept[t].value);
    CHECK(bare[t].prediction == kept[t].prediction);
  }
  nn::Tensor<double> dh, dc;
  CHECK_THROWS_WITH(m.backward_step(bare[1], &in.r_pred[1], nullptr, nullptr, dh, dc),
                    Catch::Contains("kept nothing for backward"));
  CHECK_NOTHROW(m.backward_step(kept[1], &in.r_pred[1], nullptr, nullptr, dh, dc));
}

TEST_CASE("act_precision bf16 rounds SENSE's convolutions in inference steps only", "[model]") {
  using M = model::LookAroundModel<sun360, paper_actions, float>;
  Rng rng(8);
  M fp32;
  fp32.reset_parameters(rng);
  model::ModelOptions o;
  o.act_precision = nn::Precision::bf16;
  M bf16(o);
  model::copy_weights(fp32, bf16);
  fp32.set_training(false);
  bf16.set_training(false);
  const nn::Tensor<float> views = random_tensor(2, sun360::view_size, rng).cast<float>();
  nn::Tensor<float> proprio(2, 3);
  proprio << 0, 1, 1, 1, -1, 2;
  const auto s0 = fp32.zero_state(2);
  const model::StepParts infer{.decode = false, .critic = false, .keep_caches = false};
  M::StepCache a, b, c, d;
  fp32.step(views, proprio, 0, s0, a, infer);
  bf16.step(views, proprio, 0, s0, b, infer);
  const double scale = a.image_features.cwiseAbs().maxCoeff();
  CHECK(b.image_features != a.image_features);
  CHECK((b.image_features - a.image_features).cwiseAbs().maxCoeff() <= 2e-2 * scale);
  CHECK((b.logits - a.logits).cwiseAbs().maxCoeff() <= 1e-2 * a.logits.cwiseAbs().maxCoeff());
  // A training step (caches kept, here with SENSE frozen as in phase 2) stays fp32: the same
  // bits as the fp32 model's.
  fp32.set_frozen(model::Part::sense, true);
  bf16.set_frozen(model::Part::sense, true);
  fp32.step(views, proprio, 0, s0, c);
  bf16.step(views, proprio, 0, s0, d);
  CHECK(d.image_features == c.image_features);
  CHECK(d.logits == c.logits);
  CHECK(d.prediction == c.prediction);
}

TEST_CASE("parameter names follow the published state_dict", "[model]") {
  model::LookAroundModel<sun360, paper_actions, float> m;
  std::vector<std::string> names;
  for (auto* p : m.parameters()) names.push_back(p->name);
  for (const char* expected :
       {"sense_im.0.weight", "sense_im.3.weight", "sense_im.6.bias", "sense_im.10.weight",
        "sense_pro.0.weight", "fuse.0.weight", "fuse.2.bias", "fuse.3.weight",
        "aggregate.weight_ih_l0", "aggregate.bias_hh_l0", "act.0.weight", "act.4.weight",
        "act.5.bias", "critic.5.weight", "decode.0.weight", "decode.1.weight", "decode.4.weight",
        "decode.6.weight", "decode.8.bias"})
    CHECK(std::find(names.begin(), names.end(), expected) != names.end());
  CHECK(m.parameters(model::Part::act).back()->value.cols() == 25);
}

template <class G>
void check_shapes() {
  Rng rng(5);
  model::LookAroundModel<G, paper_actions, float> m;
  m.reset_parameters(rng);
  m.set_training(false);
  typename decltype(m)::StepCache c;
  const nn::Tensor<float> views = nn::Tensor<float>::Random(2, G::view_size);
  const nn::Tensor<float> pro = nn::Tensor<float>::Zero(2, 3);
  m.step(views, pro, 0, m.zero_state(2), c);
  CHECK(c.prediction.rows() == 2);
  CHECK(c.prediction.cols() == G::grid_size);
  CHECK(c.logits.cols() == 25);
  CHECK(c.value.cols() == 1);
  CHECK(c.prediction.allFinite());
  // The act-only path skips DECODE and gives the same logits.
  typename decltype(m)::StepCache a;
  m.step(views, pro, 0, m.zero_state(2), a, {false, true, false});
  CHECK(a.prediction.size() == 0);
  CHECK(a.logits.isApprox(c.logits));
  nn::Tensor<float> decoded;
  m.decode(a.state, decoded);
  CHECK(decoded.isApprox(c.prediction));
}

TEST_CASE("the model instantiates for every view size with no per-size layer list", "[model]") {
  check_shapes<sun360>();
  check_shapes<modelnet>();
  check_shapes<sun360_16>();
  check_shapes<Geometry<2, 4, 64, 64, 1>>();
}

TEST_CASE("bad inputs are refused with a message", "[model]") {
  TinyModel m;
  TinyModel::StepCache c;
  const nn::Tensor<double> views = nn::Tensor<double>::Zero(2, Tiny::view_size + 1);
  const nn::Tensor<double> pro = nn::Tensor<double>::Zero(2, 3);
  CHECK_THROWS_WITH(m.step(views, pro, 0, m.zero_state(2), c), Catch::Contains("views have 65"));
  const nn::Tensor<double> ok = nn::Tensor<double>::Zero(2, Tiny::view_size);
  const nn::Tensor<double> bad_pro = nn::Tensor<double>::Zero(2, 2);
  CHECK_THROWS_WITH(m.step(ok, bad_pro, 0, m.zero_state(2), c),
                    Catch::Contains("proprioception must be (batch, 3)"));
}

TEST_CASE("actOnElev / actOnTime off: ACT and the critic see a zero in that column", "[model]") {
  Rng rng(11);
  const Inputs in = make_inputs(1, 4, rng);
  // Time enters nothing but ACT and the critic, so with it off the glimpse index cannot matter.
  const auto outputs = [&](model::ModelOptions o, int t) {
    TinyModel m(o);
    Rng init(5);
    m.reset_parameters(init);
    m.set_training(false);
    TinyModel::StepCache c;
    m.step(in.views[0], in.proprio[0], t, m.zero_state(4), c);
    return c;
  };
  const auto on1 = outputs({}, 1), on3 = outputs({}, 3);
  CHECK_FALSE(on1.logits.isApprox(on3.logits));
  CHECK(on3.act_input.col(TinyModel::hidden + 3).isConstant(3.0));
  CHECK(on3.act_input.col(TinyModel::hidden + 2).isApprox(in.proprio[0].col(2)));
  model::ModelOptions off;
  off.act_on_time = false;
  off.act_on_elevation = false;
  const auto off1 = outputs(off, 1), off3 = outputs(off, 3);
  CHECK(off1.logits == off3.logits);
  CHECK(off1.value == off3.value);
  CHECK(off3.act_input.col(TinyModel::hidden + 2).isZero());
  CHECK(off3.act_input.col(TinyModel::hidden + 3).isZero());
  // The motion still reaches ACT.
  CHECK(off3.act_input.middleCols(TinyModel::hidden, 2) == in.proprio[0].leftCols(2));
}

TEST_CASE("bf16 DECODE: the same policy, a prediction within bf16's rounding of fp32's",
          "[model][bf16]") {
  // 16 maps of 16x16: both up-convolutions take the direct kernels, which offer bf16.
  using Wide = Geometry<2, 8, 16, 16, 1>;
  using Model = model::LookAroundModel<Wide, TinyActions, float>;
  model::ModelOptions bf16;
  bf16.precision = nn::Precision::bf16;
  Model full, half(bf16);
  Rng r1(5), r2(5);
  full.reset_parameters(r1);
  half.reset_parameters(r2);
  Rng rng(6);
  const nn::Tensor<float> view = random_tensor(3, Wide::view_size, rng).cast<float>();
  nn::Tensor<float> pro(3, 3);
  pro << 0, 0, 0, 1, -1, 1, -1, 1, 0;
  Model::StepCache a, b;
  full.step(view, pro, 0, full.zero_state(3), a);
  half.step(view, pro, 0, half.zero_state(3), b);
  CHECK(a.logits == b.logits);  // ACT is fp32 in both
  CHECK(a.value == b.value);
  const double scale = a.prediction.cwiseAbs().maxCoeff();
  const double err = (a.prediction - b.prediction).cwiseAbs().maxCoeff() / scale;
  INFO("relative error of the bf16 prediction " << err);
  CHECK(err > 0);
  CHECK(err < 2e-2);
}
