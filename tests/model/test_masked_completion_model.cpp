#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/model/completion_model.hpp>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/model/masked_completion_model.hpp>
#include <lookaround/nn/mse_loss.hpp>
#include <lookaround/optim/adam.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace mae_test {
using MG = Geometry<2, 3, 8, 8, 1>;  // 6 views of 8x8: patches of 4, 4 tokens per view
using MActions = ActionSpace<3, 3>;
using MModel = model::MaskedCompletionModel<MG, MActions, double>;

model::MaskedCompletionOptions small_arch() {
  model::MaskedCompletionOptions a;
  a.depth = 2;
  a.decoder_depth = 2;
  a.decoder_embed = 32;
  a.mlp_ratio = 2;
  return a;
}

// One episode of T glimpses for a batch: views, (batch, 4) proprioception of a walk that
// starts at azimuth 0 and moves by random motions (revisits allowed), targets and weights.
struct Episode {
  std::vector<nn::Tensor<double>> views, proprio, r_logits, r_value;
  nn::Tensor<double> target;
};

Episode make_episode(int T, int B, Rng& rng) {
  Episode ep;
  ep.target = random_tensor(B, MG::grid_size, rng);
  std::vector<int> elev(static_cast<std::size_t>(B)), azim(static_cast<std::size_t>(B), 0);
  for (int b = 0; b < B; ++b) elev[static_cast<std::size_t>(b)] = uniform_int(rng, 2);
  for (int t = 0; t < T; ++t) {
    nn::Tensor<double> p(B, 4);
    for (int b = 0; b < B; ++b) {
      auto& e = elev[static_cast<std::size_t>(b)];
      auto& a = azim[static_cast<std::size_t>(b)];
      int de = 0, da = 0;
      if (t > 0) {
        de = std::clamp(e + uniform_int(rng, 3) - 1, 0, 1) - e;
        da = uniform_int(rng, 3) - 1;
      }
      e += de;
      a = (a + da + MG::azimuths) % MG::azimuths;
      p.row(b) << de, da, e, a;
    }
    ep.proprio.push_back(p);
    nn::Tensor<double> v(B, MG::view_size);
    for (int b = 0; b < B; ++b) {
      const int view = MG::view_index(static_cast<int>(p(b, 2)), static_cast<int>(p(b, 3)));
      v.row(b) = ep.target.row(b).segment(view * MG::view_size, MG::view_size);
    }
    ep.views.push_back(v);
    ep.r_logits.push_back(random_tensor(B, MActions::size, rng));
    ep.r_value.push_back(random_tensor(B, 1, rng));
  }
  return ep;
}

// The test loss: the reconstruction MSE at every glimpse (or only the last) plus fixed random
// linear functions of the logits and values.
double episode_loss(MModel& m, const Episode& ep, std::vector<MModel::StepCache>& caches,
                    bool every_glimpse = true) {
  const int T = static_cast<int>(ep.views.size());
  caches.resize(static_cast<std::size_t>(T));
  const auto zero = m.zero_state(ep.target.rows());
  double loss = 0;
  for (int t = 0; t < T; ++t) {
    auto& c = caches[static_cast<std::size_t>(t)];
    m.step(ep.views[t], ep.proprio[t], t, t == 0 ? zero : caches[t - 1].state, c);
    if (every_glimpse || t == T - 1) loss += nn::mse_per_row(c.prediction, ep.target).mean();
    loss += weighted_sum(c.logits, ep.r_logits[t]) + weighted_sum(c.value, ep.r_value[t]);
  }
  return loss;
}

// The same loss's gradient, backward through time.
void episode_backward(MModel& m, const Episode& ep, const std::vector<MModel::StepCache>& caches,
                      bool every_glimpse = true) {
  nn::Tensor<double> dh, dc, dp;
  const int T = static_cast<int>(ep.views.size());
  for (int t = T - 1; t >= 0; --t) {
    const auto& c = caches[static_cast<std::size_t>(t)];
    const bool decoded = every_glimpse || t == T - 1;
    if (decoded) nn::mse_loss(c.prediction, ep.target, dp, 1.0);
    m.backward_step(c, decoded ? &dp : nullptr, &ep.r_logits[t], &ep.r_value[t], dh, dc);
  }
  CHECK(dc.cols() == 0);  // nothing before the first glimpse
}
}  // namespace mae_test

using namespace mae_test;

#ifdef LOOKAROUND_SANITIZED
constexpr std::size_t mae_probe_every = 4;
#else
constexpr std::size_t mae_probe_every = 1;
#endif

TEST_CASE("MaskedCompletionModel: shapes, names, parts, view scores", "[model][mae]") {
  Rng rng(5);
  MModel m({}, small_arch());
  m.reset_parameters(rng);
  m.set_training(true);
  CHECK(m.tokens_per_view() == 4);
  const Episode ep = make_episode(3, 2, rng);
  std::vector<MModel::StepCache> caches;
  episode_loss(m, ep, caches);
  for (int t = 0; t < 3; ++t) {
    const auto& c = caches[static_cast<std::size_t>(t)];
    CHECK(c.prediction.rows() == 2);
    CHECK(c.prediction.cols() == MG::grid_size);
    CHECK(c.logits.cols() == MActions::size);
    CHECK(c.value.cols() == 1);
    CHECK(c.state.h.cols() == MModel::hidden);
    CHECK(c.state.c.cols() == (t + 1) * 4 * MModel::hidden);
    REQUIRE(c.state.views.cols() == t + 1);
    for (int b = 0; b < 2; ++b)
      CHECK(c.state.views(b, t) == MG::view_index(static_cast<int>(ep.proprio[t](b, 2)),
                                                  static_cast<int>(ep.proprio[t](b, 3))));
    REQUIRE(c.view_scores.rows() == 2);
    REQUIRE(c.view_scores.cols() == MG::views);
    const double bound = std::log(static_cast<double>((t + 1) * 4 + MG::views * 4));
    CHECK(c.view_scores.allFinite());
    CHECK(c.view_scores.minCoeff() >= 0);
    CHECK(c.view_scores.maxCoeff() <= bound + 1e-12);
    CHECK(c.view_scores.maxCoeff() > c.view_scores.minCoeff());  // views differ
  }
  // Names and the Part mapping.
  CHECK(m.parameters(model::Part::sense).size() == 2);
  CHECK(m.parameters(model::Part::sense)[0]->name == "sense.proj.weight");
  CHECK(m.parameters(model::Part::fuse).empty());
  CHECK(m.frozen(model::Part::fuse));
  CHECK(m.parameters(model::Part::aggregate).front()->name == "encoder.blocks.0.norm1.weight");
  CHECK(m.parameters(model::Part::aggregate).back()->name == "encoder.norm.bias");
  CHECK(m.parameters(model::Part::decode)[2]->name == "decoder.mask_token");
  CHECK(m.parameters(model::Part::act).front()->name == "act.0.weight");
  CHECK(m.buffers().size() == m.buffers(model::Part::act).size() * 2);
  std::size_t total = 0;
  for (auto part : {model::Part::sense, model::Part::fuse, model::Part::aggregate, model::Part::act,
                    model::Part::critic, model::Part::decode})
    total += m.parameters(part).size();
  CHECK(m.parameters().size() == total);

  SECTION("the azimuth accumulates from d_azim when the proprioception has 3 columns") {
    std::vector<MModel::StepCache> three(3);
    const auto zero = m.zero_state(2);
    for (int t = 0; t < 3; ++t) {
      const nn::Tensor<double> p = ep.proprio[t].leftCols(3);
      m.step(ep.views[t], p, t, t == 0 ? zero : three[t - 1].state, three[t]);
      CHECK(three[t].state.views == caches[t].state.views);
      CHECK((three[t].prediction - caches[t].prediction).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
  SECTION("an inference step gives the same outputs, keeps no caches, refuses backward") {
    m.set_training(false);
    MModel::StepCache trained, inferred;
    const auto zero = m.zero_state(2);
    m.step(ep.views[0], ep.proprio[0], 0, zero, trained);
    m.step(ep.views[0], ep.proprio[0], 0, zero, inferred, {true, true, true, false});
    CHECK((inferred.prediction - trained.prediction).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((inferred.logits - trained.logits).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((inferred.view_scores - trained.view_scores).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(inferred.encoder.blocks.empty());
    CHECK(inferred.decode.blocks.empty());
    CHECK(inferred.sense.patches.size() == 0);
    nn::Tensor<double> dh, dc;
    CHECK_THROWS_AS(m.backward_step(inferred, nullptr, nullptr, nullptr, dh, dc), std::logic_error);
    nn::Tensor<double> decoded;
    m.decode(trained.state, decoded);
    CHECK((decoded - trained.prediction).cwiseAbs().maxCoeff() < 1e-12);
    m.step(ep.views[0], ep.proprio[0], 0, zero, trained, {false, true, true, false});
    CHECK(trained.view_scores.size() == 0);  // not decoded: no scores from the previous use
  }
  SECTION("bad input and unsupported options are refused with a message") {
    MModel::StepCache c;
    const auto zero = m.zero_state(2);
    CHECK_THROWS_WITH(m.step(nn::Tensor<double>::Zero(2, 63), ep.proprio[0], 0, zero, c),
                      Catch::Contains("views have 63 values"));
    nn::Tensor<double> far = ep.proprio[0];
    far(1, 2) = 2;
    CHECK_THROWS_WITH(m.step(ep.views[0], far, 0, zero, c),
                      Catch::Contains("item 1 is at view (2, "));
    CHECK_THROWS_WITH(m.step(ep.views[0], ep.proprio[0], 0, m.zero_state(3), c),
                      Catch::Contains("previous state does not match"));
    model::ModelOptions asym;
    asym.critic_full_observation = true;
    CHECK_THROWS_WITH(MModel(asym), Catch::Contains("critic_full_observation is not supported"));
    auto bad = small_arch();
    bad.patch = 3;
    CHECK_THROWS_WITH(MModel({}, bad), Catch::Contains("patch 3 must divide"));
  }
}

TEST_CASE("MaskedCompletionModel gradients through 3 glimpses match finite differences",
          "[model][mae][gradcheck]") {
  for (bool every : {true, false}) {  // false: only the last glimpse decodes (through time)
    CAPTURE(every);
    Rng rng(6);
    model::ModelOptions options;
    options.init = nn::Init::pytorch;
    options.temperature = 1.5;
    MModel m(options, small_arch());
    m.reset_parameters(rng);
    m.set_training(true);
    for (auto* p : m.parameters())  // norms and biases off their initial 1 and 0
      if (p->value.rows() == 1) p->value += random_tensor(1, p->value.cols(), rng, -0.2, 0.2);
    const Episode ep = make_episode(3, 3, rng);
    std::vector<MModel::StepCache> caches, scratch;
    episode_loss(m, ep, caches, every);
    for (auto* p : m.parameters()) p->zero_grad();
    episode_backward(m, ep, caches, every);
    const auto loss = [&] { return episode_loss(m, ep, scratch, every); };
    // Every tensor of every part, a few coordinates each (every 4th tensor under the
    // sanitizers, whose 50x slower forward passes need the code paths, not the statistics).
    std::size_t index = 0;
    for (auto* p : m.parameters()) {
      CAPTURE(p->name);
      if (index++ % mae_probe_every != 0) continue;
      CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 6) < 1e-5);
    }
    CHECK(m.parameters(model::Part::sense)[0]->grad.cwiseAbs().maxCoeff() > 0);
  }
}

TEST_CASE("MaskedCompletionModel's eager decoder gradient equals the one backward_step computes",
          "[model][mae]") {
  Rng rng(7);
  MModel m({}, small_arch());
  m.reset_parameters(rng);
  m.set_training(true);
  const Episode ep = make_episode(2, 2, rng);
  std::vector<MModel::StepCache> caches;
  episode_loss(m, ep, caches);
  for (auto* p : m.parameters()) p->zero_grad();
  episode_backward(m, ep, caches);
  std::vector<nn::Tensor<double>> lazy;
  for (auto* p : m.parameters()) lazy.push_back(p->grad);
  for (auto* p : m.parameters()) p->zero_grad();
  nn::Tensor<double> dp, dh, dc;
  for (auto& c : caches) {
    nn::mse_loss(c.prediction, ep.target, dp, 1.0);
    m.backward_decoder(c, dp);
  }
  for (int t = 1; t >= 0; --t)  // d_prediction again: must not run the decoder twice
    m.backward_step(caches[t], &dp, &ep.r_logits[t], &ep.r_value[t], dh, dc);
  std::size_t k = 0;
  for (auto* p : m.parameters()) {
    CAPTURE(p->name);
    CHECK((p->grad - lazy[k++]).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("MaskedCompletionModel: Rollout's eager swaps of decode and prediction keep the gradient",
          "[model][mae]") {
  // Rollout's eager reconstruction hands glimpse t the previous glimpse's decoder cache and
  // prediction buffers (std::swap) before its step, and runs backward_decoder right after it.
  Rng rng(9);
  MModel m({}, small_arch());
  m.reset_parameters(rng);
  m.set_training(true);
  const Episode ep = make_episode(3, 2, rng);
  std::vector<MModel::StepCache> caches;
  episode_loss(m, ep, caches);
  for (auto* p : m.parameters()) p->zero_grad();
  episode_backward(m, ep, caches);
  std::vector<nn::Tensor<double>> lazy;
  for (auto* p : m.parameters()) lazy.push_back(p->grad);
  for (auto* p : m.parameters()) p->zero_grad();
  std::vector<MModel::StepCache> steps(3);
  const auto zero = m.zero_state(2);
  nn::Tensor<double> dp, dh, dc;
  for (std::size_t t = 0; t < 3; ++t) {
    auto& spare = steps[t == 0 ? 2 : t - 1];
    std::swap(steps[t].decode, spare.decode);
    std::swap(steps[t].prediction, spare.prediction);
    m.step(ep.views[t], ep.proprio[t], static_cast<int>(t), t == 0 ? zero : steps[t - 1].state,
           steps[t]);
    nn::mse_loss(steps[t].prediction, ep.target, dp, 1.0);
    m.backward_decoder(steps[t], dp);
  }
  for (int t = 2; t >= 0; --t)
    m.backward_step(steps[t], nullptr, &ep.r_logits[t], &ep.r_value[t], dh, dc);
  std::size_t k = 0;
  for (auto* p : m.parameters()) {
    CAPTURE(p->name);
    CHECK((p->grad - lazy[k++]).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("MaskedCompletionModel learns to reconstruct a small synthetic set", "[model][mae]") {
  // Eight viewgrids made of smooth patterns; Adam on the reconstruction loss alone.
  using FModel = model::MaskedCompletionModel<MG, MActions, float>;
  Rng rng(8);
  FModel m({}, small_arch());
  m.reset_parameters(rng);
  m.set_training(true);
  const int B = 8, T = 2;
  nn::Tensor<float> target(B, MG::grid_size);
  for (int b = 0; b < B; ++b) {
    const double phase = 0.7 * b, freq = 0.3 + 0.05 * b;
    for (int k = 0; k < MG::grid_size; ++k)
      target(b, k) = static_cast<float>(std::sin(freq * k + phase));
  }
  std::vector<nn::Tensor<float>> views, proprio;
  for (int t = 0; t < T; ++t) {
    nn::Tensor<float> p(B, 4), v(B, MG::view_size);
    for (int b = 0; b < B; ++b) {
      const int e = b % 2, a = t;  // one step right
      p.row(b) << 0, static_cast<float>(t > 0), static_cast<float>(e), static_cast<float>(a);
      v.row(b) = target.row(b).segment(MG::view_index(e, a) * MG::view_size, MG::view_size);
    }
    views.push_back(v);
    proprio.push_back(p);
  }
  optim::Adam<float> adam(m.parameters(), 2e-3);
  std::vector<FModel::StepCache> caches(T);
  const auto error = [&] {
    const auto zero = m.zero_state(B);
    for (int t = 0; t < T; ++t)
      m.step(views[t], proprio[t], t, t == 0 ? zero : caches[t - 1].state, caches[t],
             {true, false, false, true});
    return static_cast<double>(nn::mse_per_row(caches[T - 1].prediction, target).mean());
  };
  const double before = error();
  nn::Tensor<float> dp, dh, dc;
  for (int step = 0; step < 300; ++step) {
    error();
    for (auto* p : m.parameters()) p->zero_grad();
    dh.resize(0, 0);
    dc.resize(0, 0);
    for (int t = T - 1; t >= 0; --t) {
      nn::mse_loss(caches[t].prediction, target, dp, 1.0f);
      m.backward_step(caches[t], &dp, nullptr, nullptr, dh, dc);
    }
    adam.step();
  }
  const double after = error();
  INFO("reconstruction MSE before " << before << ", after 300 Adam steps " << after);
  CHECK(after < 0.5 * before);
  // And it beats predicting zeros (the patterns' mean square) by far, unseen views included.
  CHECK(after <
        0.5 * static_cast<double>(target.squaredNorm()) / static_cast<double>(target.size()));
}

// The rival plugs into every consumer the 2019 network does, with view scores for AME's policy.
static_assert(lookaround::model::CompletionModel<
              lookaround::model::MaskedCompletionModel<lookaround::Geometry<2, 4, 8, 8, 1>>>);
static_assert(lookaround::model::HasViewScores<
              lookaround::model::MaskedCompletionModel<lookaround::Geometry<2, 4, 8, 8, 1>>>);
static_assert(!lookaround::model::HasViewScores<
              lookaround::model::LookAroundModel<lookaround::Geometry<2, 4, 8, 8, 1>>>);
