#include <catch2/catch.hpp>
#include <lookaround/nn/leaky_relu.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("LeakyReLU forward and backward by hand", "[nn][leaky_relu]") {
  nn::LeakyReLU<double> act(0.2, "dec.act");
  CHECK(act.negative_slope() == 0.2);
  nn::Tensor<double> x(1, 4), y, dx;
  x << -2.0, 0.0, 1.0, 3.0;
  nn::LeakyReLU<double>::Cache cache;
  act.forward(x, y, cache);
  nn::Tensor<double> expected(1, 4);
  expected << -0.4, 0.0, 1.0, 3.0;
  CHECK((y - expected).cwiseAbs().maxCoeff() < 1e-15);
  nn::Tensor<double> dy(1, 4);
  dy << 1.0, 1.0, 2.0, -1.0;
  act.backward(dy, &dx, cache);
  nn::Tensor<double> dexp(1, 4);
  dexp << 0.2, 0.2, 2.0, -1.0;  // x = 0 takes the slope, as in PyTorch
  CHECK((dx - dexp).cwiseAbs().maxCoeff() < 1e-15);
  CHECK_THROWS_WITH(act.backward(nn::Tensor<double>::Ones(1, 5), &dx, cache),
                    Catch::Contains("dec.act: gradient is 1x5, input was 1x4"));
  CHECK_THROWS_AS(nn::LeakyReLU<double>(std::nan("")), std::invalid_argument);
}

TEST_CASE("LeakyReLU gradient matches finite differences", "[nn][leaky_relu][gradcheck]") {
  Rng rng(12);
  for (double slope : {0.2, 0.8}) {
    nn::LeakyReLU<double> act(slope);
    auto x = random_tensor(4, 6, rng);
    const auto r = random_tensor(4, 6, rng);
    nn::Tensor<double> y, dx;
    nn::LeakyReLU<double>::Cache cache;
    act.forward(x, y, cache);
    act.backward(r, &dx, cache);
    const auto loss = [&] {
      nn::Tensor<double> out;
      act.forward(x, out);
      return weighted_sum(out, r);
    };
    CHECK(gradient_error(x, dx, loss) < 1e-6);
  }
}

TEST_CASE("LeakyReLU matches PyTorch", "[nn][leaky_relu][pytorch]") {
  for (const auto& [file, slope] :
       {std::pair{"nn/leaky_relu_0.2.lkfx", 0.2}, std::pair{"nn/leaky_relu_0.8.lkfx", 0.8}}) {
    INFO(file);
    const Fixture f(fixture_path(file));
    nn::LeakyReLU<float> act(slope);
    nn::Tensor<float> y, dx;
    nn::LeakyReLU<float>::Cache cache;
    act.forward(f["x"].as_batch<float>(), y, cache);
    act.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
  }
}
