#include <catch2/catch.hpp>
#include <lookaround/nn/linear.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("Linear gradients match finite differences", "[nn][linear][gradcheck]") {
  Rng rng(1);
  nn::Linear<double> layer(7, 5, "fc");
  layer.reset_parameters(nn::Init::pytorch, rng);
  for (double e : layer_gradient_errors(layer, 4, rng)) CHECK(e < 1e-6);
}

TEST_CASE("Linear matches PyTorch", "[nn][linear][pytorch]") {
  SECTION("small shape, PyTorch's weights") {
    const Fixture f(fixture_path("nn/linear_small.lkfx"));
    nn::Linear<float> layer(5, 4);
    layer.weight().value = f["weight"].as_batch<float>();
    layer.bias().value = f["bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::Linear<float>::Cache cache;
    layer.forward(f["x"].as_batch<float>(), y, cache);
    layer.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
    CHECK(close(layer.weight().grad, f["dweight"].as_batch<float>()));
    CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
  }
  SECTION("published shape 576 -> 256, batch 32") {
    const Fixture f(fixture_path("nn/linear_published.lkfx"));
    nn::Linear<float> layer(576, 256);
    layer.weight().value = formula_tensor<float>(256, 576, 0.0, 0.05);
    layer.bias().value = formula_tensor<float>(1, 256, 1.0, 0.1);
    nn::Tensor<float> y, dx;
    nn::Linear<float>::Cache cache;
    layer.forward(f["x"].as_batch<float>(), y, cache);
    layer.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
    CHECK(close(subsample(layer.weight().grad, f, "dweight"), f["dweight"].as_row<float>()));
    CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
  }
}

TEST_CASE("Linear: frozen parameters keep their gradient, wrong width is an error",
          "[nn][linear]") {
  Rng rng(2);
  nn::Linear<float> layer(3, 2, "fc");
  layer.reset_parameters(nn::Init::xavier, rng);
  CHECK(layer.bias().value.isZero());
  layer.weight().frozen = true;
  nn::Tensor<float> x = nn::Tensor<float>::Ones(2, 3), y, dx;
  nn::Linear<float>::Cache cache;
  layer.forward(x, y, cache);
  layer.backward(nn::Tensor<float>::Ones(2, 2), &dx, cache);
  CHECK(layer.weight().grad.isZero());
  CHECK(layer.bias().grad(0, 0) == 2.0f);
  CHECK_THROWS_WITH(layer.forward(nn::Tensor<float>::Ones(2, 4), y),
                    Catch::Contains("fc.weight: input has 4 features, expected 3"));
  // An output gradient of another shape is refused before any gradient is touched.
  const nn::Tensor<float> bias_grad = layer.bias().grad;
  CHECK_THROWS_WITH(layer.backward(nn::Tensor<float>::Ones(3, 2), &dx, cache),
                    Catch::Contains("fc.weight: output gradient is 3x2, expected 2x2"));
  CHECK(layer.bias().grad == bias_grad);
  CHECK(layer.parameters().size() == 2);
  CHECK(layer.parameters()[0]->name == "fc.weight");
}
