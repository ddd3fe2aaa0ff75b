#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/lstm.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>
#include <vector>

using namespace lookaround;
using namespace lookaround::testing;

namespace {

template <class S>
struct Unrolled {
  std::vector<typename nn::LSTM<S>::StepCache> caches;
  std::vector<nn::Tensor<S>> hs;
  typename nn::LSTM<S>::State last;
};

// Runs the LSTM over xs from `start`, keeping every step's cache and h.
template <class S>
Unrolled<S> unroll(const nn::LSTM<S>& lstm, const std::vector<nn::Tensor<S>>& xs,
                   const typename nn::LSTM<S>::State& start) {
  Unrolled<S> u;
  u.caches.resize(xs.size());
  u.last = start;
  for (std::size_t t = 0; t < xs.size(); ++t) {
    lstm.forward_step(xs[t], u.last, u.last, u.caches[t]);  // next aliasing prev
    u.hs.push_back(u.last.h);
  }
  return u;
}

// Backpropagation through time for the loss sum_t sum(h_t * r_t) + sum(c_T * rc): the caller's
// loop over steps, as the model will run it. Returns dL/dx_t; dh0, dc0 receive dL/dh_0, dL/dc_0.
template <class S>
std::vector<nn::Tensor<S>> bptt(nn::LSTM<S>& lstm, const Unrolled<S>& u,
                                const std::vector<nn::Tensor<S>>& r, const nn::Tensor<S>& rc,
                                nn::Tensor<S>& dh0, nn::Tensor<S>& dc0) {
  std::vector<nn::Tensor<S>> dxs(u.caches.size());
  nn::Tensor<S> dh_next, dc_next = rc, dh;
  for (std::size_t t = u.caches.size(); t-- > 0;) {
    dh = r[t];
    if (dh_next.size() != 0) dh += dh_next;
    lstm.backward_step(dh, dc_next, u.caches[t], &dxs[t], dh_next, dc_next);
  }
  dh0 = dh_next;
  dc0 = dc_next;
  return dxs;
}

}  // namespace

TEST_CASE("LSTM one step by hand (H = 1)", "[nn][lstm]") {
  nn::LSTM<double> lstm(1, 1, "agg");
  // Gates i, f, g, o: pre-activations w_ih * x + w_hh * h + b_ih + b_hh.
  lstm.weight_ih().value << 0.5, -1.0, 2.0, 0.25;
  lstm.weight_hh().value << 1.0, 0.5, -0.5, 2.0;
  lstm.bias_ih().value << 0.1, 0.2, 0.3, 0.4;
  lstm.bias_hh().value << -0.1, 0.0, 0.1, 0.0;
  const double x = 0.8, h = -0.3, c = 0.6;
  nn::LSTM<double>::State prev{nn::Tensor<double>::Constant(1, 1, h),
                               nn::Tensor<double>::Constant(1, 1, c)},
      next;
  lstm.forward_step(nn::Tensor<double>::Constant(1, 1, x), prev, next);
  const auto sig = [](double a) { return 1 / (1 + std::exp(-a)); };
  const double i = sig(0.5 * x + 1.0 * h + 0.0), f = sig(-1.0 * x + 0.5 * h + 0.2),
               g = std::tanh(2.0 * x - 0.5 * h + 0.4), o = sig(0.25 * x + 2.0 * h + 0.4);
  const double c1 = f * c + i * g;
  CHECK(next.c(0, 0) == Approx(c1).epsilon(1e-14));
  CHECK(next.h(0, 0) == Approx(o * std::tanh(c1)).epsilon(1e-14));
  const auto z = lstm.zero_state(3);
  CHECK(z.h.rows() == 3);
  CHECK(z.c.isZero());
}

TEST_CASE("LSTM BPTT over 4 steps matches finite differences", "[nn][lstm][gradcheck]") {
  Rng rng(31);
  const int I = 3, H = 4, B = 2, T = 4;
  nn::LSTM<double> lstm(I, H, "agg");
  lstm.reset_parameters(nn::Init::pytorch, rng);
  std::vector<nn::Tensor<double>> xs, r;
  for (int t = 0; t < T; ++t) {
    xs.push_back(random_tensor(B, I, rng));
    r.push_back(random_tensor(B, H, rng));
  }
  const auto rc = random_tensor(B, H, rng);
  nn::LSTM<double>::State start{random_tensor(B, H, rng, -0.5, 0.5),
                                random_tensor(B, H, rng, -0.5, 0.5)};
  const auto u = unroll(lstm, xs, start);
  nn::Tensor<double> dh0, dc0;
  const auto dxs = bptt(lstm, u, r, rc, dh0, dc0);
  const auto loss = [&] {
    const auto v = unroll(lstm, xs, start);
    double sum = weighted_sum(v.last.c, rc);
    for (int t = 0; t < T; ++t) sum += weighted_sum(v.hs[t], r[t]);
    return sum;
  };
  for (int t = 0; t < T; ++t) CHECK(gradient_error(xs[t], dxs[t], loss) < 1e-6);
  CHECK(gradient_error(start.h, dh0, loss) < 1e-6);
  CHECK(gradient_error(start.c, dc0, loss) < 1e-6);
  for (auto* p : lstm.parameters()) {
    INFO(p->name);
    CHECK(gradient_error(p->value, p->grad, loss) < 1e-6);
  }
}

TEST_CASE("LSTM: names, init, frozen parameters, bad shapes", "[nn][lstm]") {
  Rng rng(32);
  nn::LSTM<float> lstm(5, 3, "aggregate");
  auto params = lstm.parameters();
  REQUIRE(params.size() == 4);
  CHECK(params[0]->name == "aggregate.weight_ih_l0");
  CHECK(params[1]->name == "aggregate.weight_hh_l0");
  CHECK(params[2]->name == "aggregate.bias_ih_l0");
  CHECK(params[3]->name == "aggregate.bias_hh_l0");
  CHECK(lstm.weight_ih().value.rows() == 12);
  CHECK(lstm.weight_ih().value.cols() == 5);
  lstm.reset_parameters(nn::Init::pytorch, rng);
  const float bound = 1 / std::sqrt(3.0f);
  for (auto* p : params) {
    CHECK(p->value.cwiseAbs().maxCoeff() <= bound);
    CHECK(p->value.cwiseAbs().maxCoeff() > 0.5f * bound);
  }
  lstm.reset_parameters(nn::Init::xavier, rng);
  CHECK(lstm.bias_ih().value.isZero());
  CHECK(lstm.weight_ih().value.cwiseAbs().maxCoeff() <= std::sqrt(6.0f / (5 + 12)));
  CHECK(lstm.weight_hh().value.cwiseAbs().maxCoeff() <= std::sqrt(6.0f / (3 + 12)));

  nn::LSTM<float>::State s = lstm.zero_state(2), next;
  nn::LSTM<float>::StepCache cache;
  lstm.forward_step(nn::Tensor<float>::Ones(2, 5), s, next, cache);
  lstm.weight_hh().frozen = true;
  nn::Tensor<float> dh_prev, dc_prev;
  lstm.backward_step(nn::Tensor<float>::Ones(2, 3), nn::Tensor<float>(), cache, nullptr, dh_prev,
                     dc_prev);
  CHECK(lstm.weight_hh().grad.isZero());
  CHECK(!lstm.weight_ih().grad.isZero());
  CHECK(dh_prev.rows() == 2);

  CHECK_THROWS_WITH(lstm.forward_step(nn::Tensor<float>::Ones(2, 4), s, next),
                    Catch::Contains("aggregate: input has 4 features, expected 5"));
  CHECK_THROWS_WITH(lstm.forward_step(nn::Tensor<float>::Ones(3, 5), s, next),
                    Catch::Contains("aggregate: state is 2x3, expected 3x3"));
  CHECK_THROWS_WITH(lstm.backward_step(nn::Tensor<float>::Ones(2, 4), nn::Tensor<float>(), cache,
                                       nullptr, dh_prev, dc_prev),
                    Catch::Contains("aggregate: dh is 2x4, expected 2x3"));
  nn::LSTM<float>::StepCache empty;
  CHECK_THROWS_WITH(lstm.backward_step(nn::Tensor<float>(), nn::Tensor<float>(), empty, nullptr,
                                       dh_prev, dc_prev),
                    Catch::Contains("not filled by forward_step"));
}

namespace {
void check_fixture(const std::string& file, int B, int I, int H, bool formula) {
  INFO(file);
  const Fixture f(fixture_path(file));
  const int T = 4;
  nn::LSTM<float> lstm(I, H, "lstm");
  auto params = lstm.parameters();
  const char* names[] = {"weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"};
  for (int k = 0; k < 4; ++k) {
    auto& v = params[static_cast<std::size_t>(k)]->value;
    v = formula ? formula_tensor<float>(v.rows(), v.cols(), 0.5 * k, 0.05)
                : f[names[k]].as<float>(v.rows(), v.cols());
  }
  const auto x = f["x"].as<float>(T * B, I), r = f["r"].as<float>(T * B, H),
             out = f["out"].as<float>(T * B, H), dx = f["dx"].as<float>(T * B, I);
  std::vector<nn::Tensor<float>> xs, rs;
  for (int t = 0; t < T; ++t) {
    xs.push_back(x.middleRows(t * B, B));
    rs.push_back(r.middleRows(t * B, B));
  }
  const nn::LSTM<float>::State start{f["h0"].as<float>(B, H), f["c0"].as<float>(B, H)};
  const auto u = unroll(lstm, xs, start);
  for (int t = 0; t < T; ++t) {
    INFO("step " << t);
    CHECK(close(u.hs[static_cast<std::size_t>(t)], nn::Tensor<float>(out.middleRows(t * B, B))));
  }
  CHECK(close(u.last.h, f["hn"].as<float>(B, H)));
  CHECK(close(u.last.c, f["cn"].as<float>(B, H)));
  nn::Tensor<float> dh0, dc0;
  const auto dxs = bptt(lstm, u, rs, nn::Tensor<float>(), dh0, dc0);
  for (int t = 0; t < T; ++t) {
    INFO("step " << t);
    CHECK(close(dxs[static_cast<std::size_t>(t)], nn::Tensor<float>(dx.middleRows(t * B, B))));
  }
  CHECK(close(dh0, f["dh0"].as<float>(B, H)));
  CHECK(close(dc0, f["dc0"].as<float>(B, H)));
  for (int k = 0; k < 4; ++k) {
    INFO(names[k]);
    const auto& g = params[static_cast<std::size_t>(k)]->grad;
    const std::string dname = std::string("d") + names[k];
    if (formula && k < 2)
      CHECK(close(subsample(g, f, dname), f[dname].as_row<float>()));
    else
      CHECK(close(g, f[dname].as<float>(g.rows(), g.cols())));
  }
}
}  // namespace

TEST_CASE("LSTM matches PyTorch over a 4-step sequence", "[nn][lstm][pytorch]") {
  SECTION("small shape, PyTorch's weights") {
    check_fixture("nn/lstm_small.lkfx", 2, 3, 4, false);
  }
  SECTION("published 256 -> 256, batch 8") {
    check_fixture("nn/lstm_published.lkfx", 8, 256, 256, true);
  }
}

TEST_CASE("LSTM reset_memory re-draws the recurrence and the forget gate only", "[nn][lstm]") {
  Rng rng(7);
  const int I = 5, H = 3;
  nn::LSTM<double> lstm(I, H, "aggregate");
  lstm.reset_parameters(nn::Init::xavier, rng);
  lstm.weight_hh().value.setZero();  // what one-glimpse training under weight decay leaves
  const nn::Tensor<double> ih = lstm.weight_ih().value, b_ih = lstm.bias_ih().value;
  lstm.reset_memory(nn::Init::xavier, 1.0, rng);
  const auto& w = lstm.weight_ih().value;
  // Input, cell and output gates keep their input weights; the forget gate's are new.
  CHECK(w.topRows(H) == ih.topRows(H));
  CHECK(w.bottomRows(2 * H) == ih.bottomRows(2 * H));
  CHECK(w.middleRows(H, H) != ih.middleRows(H, H));
  CHECK(w.middleRows(H, H).cwiseAbs().maxCoeff() <= std::sqrt(6.0 / (I + 4 * H)));
  CHECK(lstm.weight_hh().value.cwiseAbs().maxCoeff() > 0);
  CHECK(lstm.weight_hh().value.cwiseAbs().maxCoeff() <= std::sqrt(6.0 / (H + 4 * H)));
  for (int j = 0; j < 4 * H; ++j) {
    const bool forget = j >= H && j < 2 * H;
    CHECK(lstm.bias_ih().value(0, j) == (forget ? 1.0 : b_ih(0, j)));
    CHECK(lstm.bias_hh().value(0, j) == 0.0);  // xavier biases are zero
  }
  // With zero input and h, the cell keeps sigmoid(1) of itself; i * g = 0.5 * tanh(0) adds 0.
  nn::LSTM<double>::State prev{nn::Tensor<double>::Zero(1, H), nn::Tensor<double>::Ones(1, H)};
  nn::LSTM<double>::State next;
  lstm.forward_step(nn::Tensor<double>::Zero(1, I), prev, next);
  for (int j = 0; j < H; ++j) CHECK(next.c(0, j) == Approx(1.0 / (1.0 + std::exp(-1.0))));
  CHECK_THROWS_WITH(lstm.reset_memory(nn::Init::xavier, std::nan(""), rng),
                    Catch::Contains("aggregate: the forget-gate bias must be finite"));
}
