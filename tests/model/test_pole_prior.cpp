// The pole prior (ModelOptions::pole_prior): exactly the motions that end on a pole row lose the
// prior from their logits, the gradients are those of the unshifted network, and checkpoints
// keep the prior their policy learned with.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/model/model_io.hpp>
#include <support/gradcheck.hpp>

namespace pole_prior_test {
using lookaround::ActionSpace;
using lookaround::Geometry;
using lookaround::Rng;
using lookaround::uniform_int;
namespace model = lookaround::model;
namespace nn = lookaround::nn;
using lookaround::testing::random_tensor;
using lookaround::testing::weighted_sum;

using PG = Geometry<4, 3, 8, 8, 1>;  // rows 0 and 3 are the poles
using PActions = ActionSpace<3, 3>;  // elevation steps -1, 0, +1
using PModel = model::LookAroundModel<PG, PActions, double>;

PModel pole_model(double prior, std::uint64_t seed) {
  model::ModelOptions o;
  o.init = nn::Init::pytorch;
  o.pole_prior = prior;
  PModel m(o);
  Rng rng(seed);
  m.reset_parameters(rng);
  return m;
}
// One item per elevation, no motion so far.
nn::Tensor<double> every_elevation() {
  nn::Tensor<double> p = nn::Tensor<double>::Zero(PG::elevations, 3);
  for (int e = 0; e < PG::elevations; ++e) p(e, 2) = e;
  return p;
}
}  // namespace pole_prior_test
using namespace pole_prior_test;

TEST_CASE("the pole prior lowers the logit of every motion that ends on a pole", "[model]") {
  Rng rng(31);
  const auto views = random_tensor(PG::elevations, PG::view_size, rng);
  const auto p = every_elevation();
  PModel with = pole_model(1.5, 4), without = pole_model(0, 4);
  with.set_training(false);
  without.set_training(false);
  PModel::StepCache a, b;
  with.step(views, p, 1, with.zero_state(PG::elevations), a);
  without.step(views, p, 1, without.zero_state(PG::elevations), b);
  const nn::Tensor<double> shift = b.logits - a.logits;
  // Action a moves the elevation by a / 3 - 1 (clamped): from row 0 the motions of steps -1 and
  // 0 stay on the pole, from row 1 only step -1 reaches it, from row 2 only step +1.
  const int lowered[PG::elevations][3] = {{1, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}};
  for (int e = 0; e < PG::elevations; ++e)
    for (int act = 0; act < PActions::size; ++act) {
      CAPTURE(e, act);
      CHECK(shift(e, act) == Approx(1.5 * lowered[e][act / 3]).margin(1e-12));
    }
  CHECK(a.value == b.value);  // the critic is not shifted
}

TEST_CASE("the pole prior keeps the gradients of the network it shifts", "[model][gradcheck]") {
  Rng rng(32);
  PModel m = pole_model(2.0, 5), plain = pole_model(0, 5);
  m.set_training(true);
  plain.set_training(true);
  const int B = 4;
  const auto views = random_tensor(B, PG::view_size, rng);
  nn::Tensor<double> p(B, 3);
  for (int b = 0; b < B; ++b) p.row(b) << 0, 0, uniform_int(rng, PG::elevations);
  const auto r_logits = random_tensor(B, PActions::size, rng);
  PModel::StepCache c, c_plain;
  m.step(views, p, 0, m.zero_state(B), c, {false, true, false});
  plain.step(views, p, 0, plain.zero_state(B), c_plain, {false, true, false});
  nn::Tensor<double> dh, dc, dh_plain, dc_plain;
  for (auto* q : m.parameters()) q->zero_grad();
  for (auto* q : plain.parameters()) q->zero_grad();
  m.backward_step(c, nullptr, &r_logits, nullptr, dh, dc);
  plain.backward_step(c_plain, nullptr, &r_logits, nullptr, dh_plain, dc_plain);
  const auto ps = m.parameters(model::Part::act), qs = plain.parameters(model::Part::act);
  for (std::size_t k = 0; k < ps.size(); ++k) CHECK(ps[k]->grad == qs[k]->grad);
  PModel::StepCache scratch;
  const auto loss = [&] {
    m.step(views, p, 0, m.zero_state(B), scratch, {false, true, false});
    return weighted_sum(scratch.logits, r_logits);
  };
  for (auto* q : m.parameters(model::Part::act)) {
    CAPTURE(q->name);
    CHECK(lookaround::testing::gradient_error(q->value, q->grad, loss, 1e-6, 24) < 1e-5);
  }
}

TEST_CASE("the pole prior is refused where it means nothing and kept by checkpoints", "[model]") {
  model::ModelOptions bad;
  bad.pole_prior = -1;
  CHECK_THROWS_WITH(PModel(bad), Catch::Contains("pole_prior must be finite and >= 0"));
  bad.pole_prior = 1;
  bad.known_elevation = false;
  CHECK_THROWS_WITH(PModel(bad), Catch::Contains("needs the absolute elevation"));
  using Flat = model::LookAroundModel<Geometry<2, 3, 8, 8, 1>, PActions, double>;
  model::ModelOptions two;
  two.pole_prior = 1;
  CHECK_THROWS_WITH(Flat(two), Catch::Contains("every view is on a pole"));

  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / "lookaround_pole_prior";
  fs::create_directories(dir);
  using FModel = model::LookAroundModel<PG, PActions, float>;
  model::ModelOptions on;
  on.pole_prior = 0.3;
  FModel with(on), plain;
  Rng rng(8);
  with.reset_parameters(rng);
  plain.reset_parameters(rng);
  CHECK(model::weights_checkpoint(plain).meta.empty());
  model::save_weights(dir / "with.ckpt", with);
  model::save_weights(dir / "plain.ckpt", plain);
  FModel with2(on), plain2;
  CHECK_NOTHROW(model::load_weights(with2, dir / "with.ckpt"));  // 0.3 reads back exactly
  CHECK_THROWS_WITH(model::load_weights(plain2, dir / "with.ckpt"),
                    Catch::Contains("pole_prior = 0.3") && Catch::Contains("the model has 0"));
  CHECK_THROWS_WITH(model::load_weights(with2, dir / "plain.ckpt"),
                    Catch::Contains("pole_prior = 0, the model has 0.3"));
  fs::remove_all(dir);
}
