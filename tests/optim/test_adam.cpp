#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/optim/adam.hpp>
#include <support/fixture.hpp>
#include <vector>

using namespace lookaround;
using namespace lookaround::testing;

namespace {
// "p<k><suffix><step>": a fixture key. Built with += (GCC 12's -Wrestrict misfires on chains of
// operator+ with std::to_string).
std::string key(int k, const char* suffix, int step = -1) {
  std::string s = "p";
  s += std::to_string(k);
  s += suffix;
  if (step >= 0) s += std::to_string(step);
  return s;
}
}  // namespace

TEST_CASE("Adam: first steps by hand", "[optim][adam]") {
  nn::Parameter<double> p("w", 1, 2);
  p.value << 1.0, -2.0;
  optim::Adam<double> adam({&p}, 0.1, 0.9, 0.999, 1e-8, 0.5);
  p.grad << 0.2, 0.0;
  adam.step();
  // g = grad + 0.5 * value = (0.7, -1); m = 0.1 g, v = 0.001 g^2; corrected m/sqrt(v) = sign(g).
  CHECK(p.value(0, 0) == Approx(1.0 - 0.1 * 0.7 / (0.7 + 1e-8)).epsilon(1e-12));
  CHECK(p.value(0, 1) == Approx(-2.0 + 0.1 * 1 / (1 + 1e-8)).epsilon(1e-12));
  CHECK(p.grad(0, 0) == 0.2);  // weight decay does not touch the stored gradient
  CHECK(adam.state()[0].step == 1);
  CHECK(adam.state()[0].exp_avg(0, 0) == Approx(0.07));
  CHECK(adam.state()[0].exp_avg_sq(0, 1) == Approx(0.001));
  // Second step with zero gradient: the decay term alone, bias-corrected at t = 2.
  p.grad.setZero();
  const double w = p.value(0, 0), g2 = 0.5 * w;
  const double m = 0.9 * 0.07 + 0.1 * g2, v = 0.999 * 0.001 * 0.49 + 0.001 * g2 * g2;
  adam.step();
  const double expected =
      w - 0.1 / (1 - 0.81) * m / (std::sqrt(v) / std::sqrt(1 - 0.998001) + 1e-8);
  CHECK(p.value(0, 0) == Approx(expected).epsilon(1e-12));
  adam.zero_grad();
  CHECK(p.grad.isZero());
}

TEST_CASE("Adam: frozen parameters, learning-rate groups, bad arguments", "[optim][adam]") {
  nn::Parameter<float> a("act.fc.weight", 2, 2), b("sense.conv.weight", 2, 2);
  a.grad.setOnes();
  b.grad.setOnes();
  b.frozen = true;
  optim::Adam<float> adam({&a, &b}, 1e-3);
  CHECK(adam.set_lr("act.", 1e-2) == 1);
  CHECK(adam.lr(0) == 1e-2);
  CHECK(adam.lr(1) == 1e-3);
  adam.step();
  CHECK(a.value(0, 0) == Approx(-1e-2).epsilon(1e-5));  // first Adam step moves by lr
  CHECK(b.value.isZero());
  CHECK(adam.state()[1].step == 0);
  CHECK_THROWS_WITH(adam.set_lr("decode.", 1e-3), Catch::Contains("no parameter name starts"));
  CHECK_THROWS_WITH(adam.set_lr(-1.0), Catch::Contains("invalid learning rate"));
  CHECK_THROWS_WITH(optim::Adam<float>({&a, &a}), Catch::Contains("listed twice"));
  CHECK_THROWS_AS(optim::Adam<float>({&a}, 1e-3, 1.0), std::invalid_argument);
  CHECK_THROWS_WITH(optim::Adam<float>({nullptr}), Catch::Contains("null parameter"));
}

TEST_CASE("Adam: a restored state continues exactly", "[optim][adam]") {
  const auto make = [] {
    std::vector<nn::Parameter<float>> ps{{"x", 3, 2}, {"y", 1, 4}};
    ps[0].value.setConstant(0.5f);
    ps[1].value.setConstant(-0.25f);
    return ps;
  };
  const auto grads = [](std::vector<nn::Parameter<float>>& ps, int step) {
    for (auto& p : ps)
      for (Eigen::Index k = 0; k < p.grad.size(); ++k)
        p.grad.data()[k] = std::sin(0.7f * static_cast<float>(k + 3 * step)) + p.value.data()[k];
  };
  auto straight = make();
  optim::Adam<float> full({&straight[0], &straight[1]}, 1e-2, 0.9, 0.999, 1e-8, 1e-6);
  for (int s = 0; s < 10; ++s) {
    grads(straight, s);
    full.step();
  }
  auto first = make();
  optim::Adam<float> before({&first[0], &first[1]}, 1e-2, 0.9, 0.999, 1e-8, 1e-6);
  for (int s = 0; s < 5; ++s) {
    grads(first, s);
    before.step();
  }
  auto saved_values = first;  // what a checkpoint holds: parameter values and the Adam state
  const auto saved_state = before.state();
  optim::Adam<float> after({&saved_values[0], &saved_values[1]}, 1e-2, 0.9, 0.999, 1e-8, 1e-6);
  after.load_state(saved_state);
  for (int s = 5; s < 10; ++s) {
    grads(saved_values, s);
    after.step();
  }
  CHECK(saved_values[0].value == straight[0].value);
  CHECK(saved_values[1].value == straight[1].value);
  CHECK(after.state()[1].step == 10);

  auto bad = saved_state;
  bad[0].name = "z";
  CHECK_THROWS_WITH(after.load_state(bad), Catch::Contains("state 0 is for z, parameter is x"));
  bad = saved_state;
  bad[1].exp_avg.resize(2, 2);
  CHECK_THROWS_WITH(after.load_state(bad), Catch::Contains("state of y is 2x2, parameter is 1x4"));
  bad.pop_back();
  CHECK_THROWS_WITH(after.load_state(bad), Catch::Contains("state for 1 parameters"));
}

TEST_CASE("Adam matches torch.optim.Adam over 10 steps with weight decay",
          "[optim][adam][pytorch]") {
  const Fixture f(fixture_path("optim/adam.lkfx"));
  std::vector<nn::Parameter<float>> ps;
  for (int k = 0; k < 3; ++k) {
    const auto v = f[key(k, ".init")].as_batch<float>();
    ps.emplace_back(k == 2 ? "group1.p2" : key(k, "").insert(0, "group0."), v.rows(), v.cols());
    ps.back().value = v;
  }
  optim::Adam<float> adam({&ps[0], &ps[1], &ps[2]}, 1e-2, 0.9, 0.999, 1e-8, 0.1);
  adam.set_lr("group1.", 3e-2);
  for (int s = 0; s < 10; ++s) {
    INFO("step " << s);
    adam.zero_grad();
    for (int k = 0; k < 3; ++k)
      ps[static_cast<std::size_t>(k)].grad += f[key(k, ".grad", s)].as_batch<float>();
    adam.step();
    for (int k = 0; k < 3; ++k) {
      INFO("parameter " << k);
      CHECK(close(ps[static_cast<std::size_t>(k)].value, f[key(k, ".step", s)].as_batch<float>()));
    }
  }
  for (int k = 0; k < 3; ++k) {
    const auto& st = adam.state()[static_cast<std::size_t>(k)];
    CHECK(st.step == 10);
    CHECK(close(st.exp_avg, f[key(k, ".exp_avg")].as_batch<float>()));
    CHECK(close(st.exp_avg_sq, f[key(k, ".exp_avg_sq")].as_batch<float>(), 1e-12));
  }
}
