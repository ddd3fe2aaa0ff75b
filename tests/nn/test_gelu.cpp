#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/gelu.hpp>
#include <lookaround/nn/layer.hpp>
#include <numbers>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

static_assert(nn::ConstForwardLayer<nn::Gelu<float>>);

TEST_CASE("Gelu by hand: the exact erf form, not the tanh one", "[nn][gelu]") {
  nn::Gelu<double> act("mlp.act");
  nn::Tensor<double> x(1, 4), y;
  x << -3.0, 0.0, 1.0, 2.0;
  act.forward(x, y);
  CHECK(y(0, 1) == 0.0);
  // x Phi(x) with Phi from the normal table: Phi(1) = 0.8413447460685429, Phi(-3) = 0.0013499.
  CHECK(y(0, 2) == Approx(0.8413447460685429).epsilon(1e-14));
  CHECK(y(0, 0) == Approx(-3 * 0.0013498980316301).epsilon(1e-12));
  // The tanh approximation differs at x = 2 by ~2e-4: far above this tolerance.
  const double tanh_form =
      0.5 * 2 * (1 + std::tanh(std::sqrt(2 / std::numbers::pi) * (2 + 0.044715 * 8)));
  CHECK(y(0, 3) == Approx(2 * 0.9772498680518208).epsilon(1e-14));
  CHECK(std::abs(y(0, 3) - tanh_form) > 1e-5);
  nn::Gelu<double>::Cache cache;
  act.forward(x, y, cache);
  nn::Tensor<double> dx;
  act.backward(nn::Tensor<double>::Ones(1, 4), &dx, cache);
  CHECK(dx(0, 1) == Approx(0.5).epsilon(1e-15));  // Phi(0) + 0
  CHECK_THROWS_WITH(act.backward(nn::Tensor<double>::Ones(2, 4), &dx, cache),
                    Catch::Contains("mlp.act: gradient is 2x4, input was 1x4"));
  act.forward(x, x, cache);  // in place keeps the input for backward
  CHECK(x(0, 2) == Approx(0.8413447460685429).epsilon(1e-14));
  CHECK(cache.x(0, 2) == 1.0);
}

TEST_CASE("Gelu gradient matches finite differences", "[nn][gelu][gradcheck]") {
  Rng rng(33);
  nn::Gelu<double> act;
  auto x = random_tensor(4, 8, rng, -4.0, 4.0);
  const auto r = random_tensor(4, 8, rng);
  nn::Tensor<double> y, dx;
  nn::Gelu<double>::Cache cache;
  act.forward(x, y, cache);
  act.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    act.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss) < 1e-8);
}

TEST_CASE("Gelu matches PyTorch", "[nn][gelu][pytorch]") {
  const Fixture f(fixture_path("nn/gelu.lkfx"));
  nn::Gelu<float> act;
  nn::Tensor<float> y, dx;
  nn::Gelu<float>::Cache cache;
  act.forward(f["x"].as_batch<float>(), y, cache);
  act.backward(f["dy"].as_batch<float>(), &dx, cache);
  const double ey = max_relative_error(y, f["y"].as_batch<float>());
  const double edx = max_relative_error(dx, f["dx"].as_batch<float>());
  INFO("Gelu max relative error vs PyTorch: y " << ey << ", dx " << edx);
  CHECK(ey <= 1e-5);
  CHECK(edx <= 1e-5);
}
