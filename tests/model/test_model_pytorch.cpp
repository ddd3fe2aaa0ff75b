// Parity with the published PyTorch network (tools/fixtures/model.py): same weights, same
// 4-glimpse episode, evaluation mode; predictions, action probabilities and values agree.
#include <catch2/catch.hpp>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/nn/categorical.hpp>
#include <support/fixture.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("the whole model matches the published PyTorch network over 4 glimpses",
          "[model][pytorch]") {
  const Fixture f(fixture_path("nn/model_sun360.lkfx"));
  model::LookAroundModel<sun360, paper_actions, float> m;
  auto params = m.parameters();
  nn::append_parameters(params, m.buffers());
  int loaded = 0;
  for (auto* p : params) {
    if (!f.contains("scale/" + p->name)) continue;  // num_batches_tracked has no counterpart
    const double scale = f["scale/" + p->name].values.at(0);
    const double offset = f["offset/" + p->name].values.at(0);
    p->value = formula_tensor<float>(p->value.rows(), p->value.cols(), offset, scale);
    if (p->name.ends_with("running_var")) p->value = (p->value.array().abs() + 1.0f).matrix();
    ++loaded;
  }
  CHECK(loaded == 54);
  m.set_training(false);
  decltype(m)::StepCache c[4];
  for (int t = 0; t < 4; ++t) {
    CAPTURE(t);
    const auto im = f["im/" + std::to_string(t)].as_batch<float>();
    const auto pro = f["pro/" + std::to_string(t)].as_batch<float>();
    m.step(im, pro, t, t == 0 ? m.zero_state(2) : c[t - 1].state, c[t]);
    const auto probs = nn::Categorical<float>(c[t].logits).probs();
    const auto want_probs = f["probs/" + std::to_string(t)].as_batch<float>();
    CHECK(max_abs_diff(probs, want_probs) < 1e-4);
    CHECK(max_abs_diff(c[t].value, f["value/" + std::to_string(t)].as_batch<float>()) < 1e-4);
    const auto pred = subsample(c[t].prediction, f, "pred/" + std::to_string(t));
    const auto want = f["pred/" + std::to_string(t)].as_row<float>();
    CHECK(max_abs_diff(pred, want) < 1e-4);
    // The reference is not degenerate: predictions vary and the policy is not uniform.
    CHECK(want.cwiseAbs().maxCoeff() > 1e-3f);
    CHECK((want_probs.maxCoeff() - want_probs.minCoeff()) > 1e-3f);
  }
}
