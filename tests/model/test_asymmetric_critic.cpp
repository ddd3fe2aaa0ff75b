// The asymmetric critic (published critic_full_obs): its input holds the episode's viewgrid, so
// changing one view changes the value but not the policy, and nothing of it exists when off; the
// gradients of its panorama branch, summed over the glimpses, match finite differences.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/model/model_io.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace asymmetric_critic_test {
using CG = Geometry<2, 3, 8, 8, 1>;
using CActions = ActionSpace<3, 3>;
using CModel = model::LookAroundModel<CG, CActions, double>;

model::ModelOptions full_critic() {
  model::ModelOptions o;
  o.init = nn::Init::pytorch;
  o.critic_full_observation = true;
  return o;
}
CModel critic_model(model::ModelOptions o, std::uint64_t seed) {
  CModel m(o);
  Rng rng(seed);
  m.reset_parameters(rng);
  return m;
}
nn::Tensor<double> critic_proprio(int B, Rng& rng) {
  nn::Tensor<double> p(B, 4);
  for (int b = 0; b < B; ++b)
    p.row(b) << uniform_int(rng, 3) - 1, uniform_int(rng, 3) - 1, uniform_int(rng, 2),
        uniform_int(rng, CG::azimuths);
  return p;
}
}  // namespace asymmetric_critic_test
using namespace asymmetric_critic_test;

TEST_CASE("asymm-ac: the critic's input holds the viewgrid, the actor's does not", "[model]") {
  Rng rng(31);
  const int B = 4;
  const auto views = random_tensor(B, CG::view_size, rng);
  const auto p = critic_proprio(B, rng);
  const auto grids = random_tensor(B, CG::grid_size, rng);
  nn::Tensor<double> changed = grids;  // one view of item 2 differs
  changed.row(2).segment(CG::view_index(1, 2) * CG::view_size, CG::view_size).array() += 0.5;

  CModel m = critic_model(full_critic(), 4);
  m.set_training(false);
  CModel::Panorama a, b;
  m.encode_panorama(grids, a);
  m.encode_panorama(changed, b);
  CModel::StepCache ca, cb;
  m.step(views, p, 1, m.zero_state(B), ca, {false, true, true}, &a);
  m.step(views, p, 1, m.zero_state(B), cb, {false, true, true}, &b);
  // [h, d_elev, d_azim, elevation, azimuth, t, panorama features]: 256 + 5 + 256 as published.
  REQUIRE(ca.critic_input.cols() == CModel::hidden + 5 + 256);
  CHECK(ca.critic_input.rightCols(256) == a.features);
  CHECK(ca.critic_input.col(CModel::hidden + 3) == p.col(3));
  CHECK(ca.critic_input.col(CModel::hidden + 4).isConstant(1.0));
  CHECK(ca.value(2, 0) != cb.value(2, 0));
  CHECK(ca.value.row(0) == cb.value.row(0));  // the other items' viewgrids are the same
  CHECK(ca.logits == cb.logits);              // the actor never sees the viewgrid
  // Without a panorama the critic cannot run; ACT alone can (evaluation, deployment).
  CHECK_THROWS_WITH(m.step(views, p, 1, m.zero_state(B), ca, {false, true, true}),
                    Catch::Contains("encode_panorama"));
  CHECK_NOTHROW(m.step(views, p, 1, m.zero_state(B), ca, {false, true, false}));

  // Off, the model has no panorama branch and a panorama changes nothing.
  model::ModelOptions off;
  off.init = nn::Init::pytorch;
  CModel plain = critic_model(off, 4);
  plain.set_training(false);
  CHECK_THROWS_AS(plain.encode_panorama(grids, a), std::logic_error);
  CModel::StepCache pa, pb;
  plain.step(views, p, 1, plain.zero_state(B), pa, {false, true, true}, &a);
  plain.step(views, p, 1, plain.zero_state(B), pb, {false, true, true}, &b);
  CHECK(pa.value == pb.value);
  CHECK(pa.critic_input.size() == 0);
  for (auto* q : plain.parameters()) CHECK(q->name.rfind("critic_fuse", 0) != 0);
  // The branch is Part::critic's, named as the published critic_fuse.
  std::size_t fuse = 0;
  for (auto* q : m.parameters(model::Part::critic)) fuse += q->name.rfind("critic_fuse.", 0) == 0;
  CHECK(fuse == 8);  // .0 and .4 Linear, .1 and .5 BatchNorm: weight and bias each
  CHECK(m.parameters(model::Part::critic)[0]->value.cols() == CModel::hidden + 5 + 256);
  CHECK(plain.parameters(model::Part::critic)[0]->value.cols() == CModel::act_features);
}

TEST_CASE("asymm-ac: the critic and its panorama branch match finite differences",
          "[model][gradcheck]") {
  Rng rng(32);
  CModel m = critic_model(full_critic(), 5);
  m.set_training(true);
  const int T = 3, B = 4;
  const auto grids = random_tensor(B, CG::grid_size, rng);
  std::vector<nn::Tensor<double>> views, pro, r_value;
  for (int t = 0; t < T; ++t) {
    views.push_back(random_tensor(B, CG::view_size, rng));
    pro.push_back(critic_proprio(B, rng));
    r_value.push_back(random_tensor(B, 1, rng));
  }
  // The value at every glimpse, one panorama per episode (re-encoded with each probe).
  const auto run = [&](std::vector<CModel::StepCache>& c, CModel::Panorama& pano) {
    m.encode_panorama(grids, pano);
    double loss = 0;
    for (int t = 0; t < T; ++t) {
      const auto k = static_cast<std::size_t>(t);
      m.step(views[k], pro[k], t, t == 0 ? m.zero_state(B) : c[k - 1].state, c[k],
             {false, false, true}, &pano);
      loss += weighted_sum(c[k].value, r_value[k]);
    }
    return loss;
  };
  std::vector<CModel::StepCache> caches(T), scratch(T);
  CModel::Panorama pano, scratch_pano;
  run(caches, pano);
  for (auto* p : m.parameters()) p->zero_grad();
  nn::Tensor<double> dh, dc, d_pano;
  for (int t = T - 1; t >= 0; --t) {
    const auto k = static_cast<std::size_t>(t);
    m.backward_step(caches[k], nullptr, nullptr, &r_value[k], dh, dc, &d_pano);
  }
  REQUIRE(d_pano.rows() == B);
  m.backward_panorama(pano, d_pano);
  const auto loss = [&] { return run(scratch, scratch_pano); };
  for (model::Part part : {model::Part::critic, model::Part::aggregate})
    for (auto* p : m.parameters(part)) {
      CAPTURE(p->name);
      if (p->name == "critic_fuse.0.bias" || p->name == "critic_fuse.4.bias") {
        // Each feeds a training-mode BatchNorm, which removes any shift: no gradient.
        CHECK(p->grad.cwiseAbs().maxCoeff() < 1e-9);
        continue;
      }
      CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 24) < 1e-5);
    }
  // SENSE is detached from the panorama: the gradient of its first convolution is that of the
  // glimpses alone, the same as with a panorama gradient of zero.
  const nn::Tensor<double> with_panorama = m.parameters(model::Part::sense)[0]->grad;
  for (auto* p : m.parameters()) p->zero_grad();
  dh.resize(0, 0), dc.resize(0, 0), d_pano.resize(0, 0);
  for (int t = T - 1; t >= 0; --t) {
    const auto k = static_cast<std::size_t>(t);
    m.backward_step(caches[k], nullptr, nullptr, &r_value[k], dh, dc, &d_pano);
  }
  CHECK(m.parameters(model::Part::sense)[0]->grad == with_panorama);
  CHECK_THROWS_WITH(m.backward_step(caches[0], nullptr, nullptr, &r_value[0], dh, dc),
                    Catch::Contains("d_panorama"));
}

TEST_CASE("asymm-ac: phase 2 starts from a one-view model with its own critic", "[model]") {
  model::ModelOptions off;
  off.init = nn::Init::pytorch;
  CModel one_view = critic_model(off, 6), asymm = critic_model(full_critic(), 7);
  const CModel fresh = asymm;
  CHECK_THROWS_WITH(model::copy_weights(one_view, asymm), Catch::Contains("critic.0.weight"));
  model::copy_weights(one_view, asymm, {model::Part::critic});
  for (model::Part part : {model::Part::sense, model::Part::fuse, model::Part::aggregate,
                           model::Part::act, model::Part::decode}) {
    const auto a = asymm.parameters(part), o = one_view.parameters(part);
    REQUIRE(a.size() == o.size());
    for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k]->value == o[k]->value);
  }
  auto& f = const_cast<CModel&>(fresh);
  const auto a = asymm.parameters(model::Part::critic), kept = f.parameters(model::Part::critic);
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k]->value == kept[k]->value);
  CHECK(asymm.buffers(model::Part::critic).size() == 3 * 3);  // critic.4, critic_fuse.1 and .5
}

TEST_CASE("asymm-ac: its checkpoints load only into a model whose critic sees the viewgrid",
          "[model]") {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / "lookaround_asymm_ac";
  fs::create_directories(dir);
  using FModel = model::LookAroundModel<CG, CActions, float>;
  model::ModelOptions on;
  on.critic_full_observation = true;
  FModel asymm(on), plain, again(on);
  Rng rng(8);
  asymm.reset_parameters(rng);
  model::save_weights(dir / "asymm.ckpt", asymm);
  CHECK_THROWS_WITH(model::load_weights(plain, dir / "asymm.ckpt"),
                    Catch::Contains("critic_full_observation = true"));
  model::load_weights(again, dir / "asymm.ckpt");
  const auto a = again.parameters(), b = asymm.parameters();
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k]->value == b[k]->value);
  fs::remove_all(dir);
}
