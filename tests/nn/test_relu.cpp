#include <catch2/catch.hpp>
#include <lookaround/nn/batch_norm1d.hpp>
#include <lookaround/nn/leaky_relu.hpp>
#include <lookaround/nn/lstm.hpp>
#include <lookaround/nn/relu.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

// Every layer of this half of the nn folder is a Module an updater or checkpoint can walk.
static_assert(nn::Module<nn::ReLU<float>> && nn::Module<nn::LeakyReLU<double>>);
static_assert(nn::Module<nn::BatchNorm1d<float>> && nn::Module<nn::LSTM<double>>);

TEST_CASE("ReLU forward and backward by hand", "[nn][relu]") {
  nn::ReLU<double> relu;
  nn::Tensor<double> x(2, 3), y, dx;
  x << -1.5, 0.0, 2.0, 3.0, -0.25, 0.5;
  nn::ReLU<double>::Cache cache;
  relu.forward(x, y, cache);
  nn::Tensor<double> expected(2, 3);
  expected << 0, 0, 2, 3, 0, 0.5;
  CHECK(y == expected);
  nn::Tensor<double> dy = nn::Tensor<double>::Constant(2, 3, 7.0);
  relu.backward(dy, &dx, cache);
  nn::Tensor<double> dexp(2, 3);
  dexp << 0, 0, 7, 7, 0, 7;  // zero gradient at x = 0, as PyTorch
  CHECK(dx == dexp);
  // In place: y and dx may be the input tensors.
  relu.forward(x, x);
  CHECK(x == expected);
  relu.backward(dy, &dy, cache);
  CHECK(dy == dexp);
  CHECK_THROWS_WITH(relu.backward(nn::Tensor<double>::Ones(3, 3), &dx, cache),
                    Catch::Contains("relu: gradient is 3x3, output was 2x3"));
  CHECK(relu.parameters().empty());
}

TEST_CASE("ReLU gradient matches finite differences", "[nn][relu][gradcheck]") {
  Rng rng(11);
  nn::ReLU<double> relu;
  auto x = random_tensor(5, 8, rng);
  const auto r = random_tensor(5, 8, rng);
  nn::Tensor<double> y, dx;
  nn::ReLU<double>::Cache cache;
  relu.forward(x, y, cache);
  relu.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    relu.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss) < 1e-6);
}

TEST_CASE("ReLU matches PyTorch", "[nn][relu][pytorch]") {
  const Fixture f(fixture_path("nn/relu_small.lkfx"));
  nn::ReLU<float> relu;
  nn::Tensor<float> y, dx;
  nn::ReLU<float>::Cache cache;
  relu.forward(f["x"].as_batch<float>(), y, cache);
  relu.backward(f["dy"].as_batch<float>(), &dx, cache);
  CHECK(close(y, f["y"].as_batch<float>()));
  CHECK(close(dx, f["dx"].as_batch<float>()));
}
