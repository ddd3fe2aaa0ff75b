#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/layer_norm.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

static_assert(nn::ConstForwardLayer<nn::LayerNorm<float>>);

TEST_CASE("LayerNorm by hand: per-row statistics, affine, errors", "[nn][layer_norm]") {
  nn::LayerNorm<double> ln(4, "enc.norm1");
  CHECK(ln.weight().value.isOnes());
  CHECK(ln.bias().value.isZero());
  nn::Tensor<double> x(2, 4), y;
  x << 1, 2, 3, 6, 5, 5, 5, 5;  // row 0: mean 3, biased var 3.5; row 1 constant
  ln.weight().value << 2, 1, 1, 0.5;
  ln.bias().value << 0.5, 0, 0, -1;
  ln.forward(x, y);
  const double s = 1 / std::sqrt(3.5 + 1e-5);
  CHECK(y(0, 0) == Approx(2 * (1 - 3) * s + 0.5).epsilon(1e-12));
  CHECK(y(0, 3) == Approx(0.5 * (6 - 3) * s - 1).epsilon(1e-12));
  CHECK(y(1, 0) == Approx(0.5).margin(1e-12));  // a constant row normalises to the bias
  CHECK(y(1, 3) == Approx(-1.0).margin(1e-12));
  CHECK_THROWS_WITH(ln.forward(nn::Tensor<double>::Ones(3, 5), y),
                    Catch::Contains("enc.norm1: input has 5 features, expected 4"));
  nn::LayerNorm<double>::Cache cache;
  ln.forward(x, y, cache);
  nn::Tensor<double> dx;
  CHECK_THROWS_WITH(ln.backward(nn::Tensor<double>::Ones(3, 4), &dx, cache),
                    Catch::Contains("enc.norm1: output gradient is 3x4, expected 2x4"));
  CHECK(ln.weight().grad.isZero());  // refused before touching a gradient
  CHECK_THROWS_WITH(nn::LayerNorm<double>(0, "bad"), Catch::Contains("bad: features must be"));
  REQUIRE(ln.parameters().size() == 2);
  CHECK(ln.parameters()[0]->name == "enc.norm1.weight");
  CHECK(ln.parameters()[1]->name == "enc.norm1.bias");
}

TEST_CASE("LayerNorm gradients match finite differences", "[nn][layer_norm][gradcheck]") {
  Rng rng(31);
  nn::LayerNorm<double> ln(9, "ln");
  ln.weight().value = random_tensor(1, 9, rng, 0.5, 1.5);
  ln.bias().value = random_tensor(1, 9, rng);
  for (double e : layer_gradient_errors(ln, 5, rng)) CHECK(e < 1e-7);
}

TEST_CASE("LayerNorm: backward in place, twice, frozen weight", "[nn][layer_norm]") {
  Rng rng(32);
  nn::LayerNorm<double> ln(6);
  ln.weight().value = random_tensor(1, 6, rng, 0.5, 1.5);
  const auto x = random_tensor(3, 6, rng);
  auto r = random_tensor(3, 6, rng);
  nn::Tensor<double> y, dx;
  nn::LayerNorm<double>::Cache cache;
  ln.forward(x, y, cache);
  ln.backward(r, &dx, cache);
  const nn::Tensor<double> bgrad = ln.bias().grad;
  ln.weight().frozen = true;
  const nn::Tensor<double> wgrad = ln.weight().grad;
  ln.backward(r, &r, cache);  // dx aliasing dy
  CHECK((r - dx).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(ln.weight().grad == wgrad);
  CHECK((ln.bias().grad - 2 * bgrad).cwiseAbs().maxCoeff() < 1e-14);  // accumulated
  CHECK(!bgrad.isZero());
  nn::Tensor<double> in_place = x;
  ln.forward(in_place, in_place, cache);  // y == x
  CHECK((in_place - y).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("LayerNorm matches PyTorch", "[nn][layer_norm][pytorch]") {
  for (const auto& [file, features] :
       {std::pair{"nn/layer_norm_small.lkfx", 7}, std::pair{"nn/layer_norm_192.lkfx", 192}}) {
    INFO(file);
    const Fixture f(fixture_path(file));
    nn::LayerNorm<float> ln(features);
    ln.weight().value = f["weight"].as_row<float>();
    ln.bias().value = f["bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::LayerNorm<float>::Cache cache;
    ln.forward(f["x"].as_batch<float>(), y, cache);
    ln.backward(f["dy"].as_batch<float>(), &dx, cache);
    const double ey = max_relative_error(y, f["y"].as_batch<float>());
    const double edx = max_relative_error(dx, f["dx"].as_batch<float>());
    const double ew = max_relative_error(ln.weight().grad, f["dweight"].as_row<float>());
    const double eb = max_relative_error(ln.bias().grad, f["dbias"].as_row<float>());
    INFO("LayerNorm " << features << " max relative error vs PyTorch: y " << ey << ", dx " << edx
                      << ", dweight " << ew << ", dbias " << eb);
    CHECK(ey <= 1e-5);
    CHECK(edx <= 1e-5);
    CHECK(ew <= 1e-5);
    CHECK(eb <= 1e-5);
  }
}
