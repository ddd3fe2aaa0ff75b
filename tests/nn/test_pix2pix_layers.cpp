// The layers pix2pix needs beyond the agent's: Tanh, Dropout, InstanceNorm2d, and the strided
// convolutions at its kernel 4 / stride 2 / padding 1: by hand, against finite differences and
// against PyTorch (tools/fixtures/pix2pix.py).
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <lookaround/nn/dropout.hpp>
#include <lookaround/nn/instance_norm2d.hpp>
#include <lookaround/nn/tanh.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("Tanh by hand, finite differences and PyTorch", "[nn][tanh]") {
  nn::Tanh<double> act("g.out");
  nn::Tensor<double> x(1, 3), y, dx;
  x << -1.0, 0.0, 2.0;
  nn::Tanh<double>::Cache cache;
  act.forward(x, y, cache);
  CHECK(y(0, 0) == Approx(std::tanh(-1.0)));
  CHECK(y(0, 1) == 0.0);
  nn::Tensor<double> dy = nn::Tensor<double>::Ones(1, 3);
  act.backward(dy, &dx, cache);
  CHECK(dx(0, 1) == Approx(1.0));
  CHECK(dx(0, 2) == Approx(1 - std::tanh(2.0) * std::tanh(2.0)));
  CHECK_THROWS_WITH(act.backward(nn::Tensor<double>::Ones(1, 4), &dx, cache),
                    Catch::Contains("g.out: gradient is 1x4, output was 1x3"));

  Rng rng(5);
  auto xr = random_tensor(3, 7, rng, -2.0, 2.0);
  const auto r = random_tensor(3, 7, rng);
  act.forward(xr, y, cache);
  act.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    act.forward(xr, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(xr, dx, loss) < 1e-7);

  const Fixture f(fixture_path("nn/tanh_small.lkfx"));
  nn::Tanh<float> tf;
  nn::Tanh<float>::Cache cf;
  nn::Tensor<float> yf, dxf;
  tf.forward(f["x"].as_batch<float>(), yf, cf);
  tf.backward(f["dy"].as_batch<float>(), &dxf, cf);
  CHECK(close(yf, f["y"].as_batch<float>()));
  CHECK(close(dxf, f["dx"].as_batch<float>()));
}

TEST_CASE("Dropout: evaluation is the identity, training zeroes p and scales the rest",
          "[nn][dropout]") {
  nn::Dropout<double> drop(0.5, 7, "g.drop");
  CHECK(drop.training());
  Rng rng(6);
  const auto x = random_tensor(8, 500, rng, 0.5, 1.5);  // never zero
  nn::Tensor<double> y, dx;
  nn::Dropout<double>::Cache cache;
  drop.forward(x, y, cache);
  Eigen::Index zeros = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    if (y.data()[k] == 0.0)
      ++zeros;
    else
      REQUIRE(y.data()[k] == Approx(2.0 * x.data()[k]));
  }
  // 4000 draws at p = 0.5: the count is within 5 standard deviations (~158) of 2000.
  CHECK(std::abs(static_cast<double>(zeros) - 2000.0) < 160.0);
  const auto r = random_tensor(8, 500, rng);
  drop.backward(r, &dx, cache);
  for (Eigen::Index k = 0; k < x.size(); ++k)
    REQUIRE(dx.data()[k] == (y.data()[k] == 0.0 ? 0.0 : 2.0 * r.data()[k]));

  // The same seed gives the same mask; another seed another.
  nn::Dropout<double> same(0.5, 7), other(0.5, 8);
  nn::Tensor<double> y2, y3;
  same.forward(x, y2);
  other.forward(x, y3);
  CHECK(y2 == y);
  CHECK(y3 != y);

  drop.set_training(false);
  drop.forward(x, y, cache);
  CHECK(y == x);
  drop.backward(r, &dx, cache);
  CHECK(dx == r);

  nn::Dropout<double> all(1.0);
  all.forward(x, y);
  CHECK(y.isZero());
  CHECK_THROWS_WITH(nn::Dropout<double>(1.5, 0, "d"), Catch::Contains("d: probability"));
  CHECK_THROWS_AS(nn::Dropout<double>(std::nan("")), std::invalid_argument);
  nn::Dropout<double> train(0.3);
  train.forward(x, y, cache);
  CHECK_THROWS_WITH(train.backward(nn::Tensor<double>::Ones(2, 2), &dx, cache),
                    Catch::Contains("dropout: gradient is 2x2, input was 8x500"));
}

TEST_CASE("Dropout follows PyTorch's scale and gradient rule", "[nn][dropout][pytorch]") {
  const Fixture f(fixture_path("nn/dropout_0.5.lkfx"));
  const auto x = f["x"].as_batch<float>(), y = f["y"].as_batch<float>();
  const auto dy = f["dy"].as_batch<float>(), dx = f["dx"].as_batch<float>();
  // PyTorch's output, kept or zeroed, and ours take the same two values per element.
  nn::Dropout<float> drop(0.5, 1);
  nn::Tensor<float> ours, our_dx;
  nn::Dropout<float>::Cache cache;
  drop.forward(x, ours, cache);
  drop.backward(dy, &our_dx, cache);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const float torch_keep = y.data()[k] != 0.0f ? 1.0f : 0.0f;
    REQUIRE(y.data()[k] == Approx(torch_keep * 2.0f * x.data()[k]));
    REQUIRE(dx.data()[k] == Approx(torch_keep * 2.0f * dy.data()[k]));
    const float our_keep = ours.data()[k] != 0.0f ? 1.0f : 0.0f;
    REQUIRE(ours.data()[k] == Approx(our_keep * 2.0f * x.data()[k]));
    REQUIRE(our_dx.data()[k] == Approx(our_keep * 2.0f * dy.data()[k]));
  }
}

TEST_CASE("InstanceNorm2d by hand and against finite differences", "[nn][instance_norm]") {
  nn::InstanceNorm2d<double> norm(2, 1, 3, "g.norm");
  nn::Tensor<double> x(1, 6), y;
  x << 1, 2, 3, 5, 5, 5;  // channel 0: mean 2, var 2/3; channel 1 constant
  norm.weight().value << 2.0, 1.0;
  norm.bias().value << 0.5, -1.0;
  norm.forward(x, y);
  const double s = 1 / std::sqrt(2.0 / 3.0 + 1e-5);
  CHECK(y(0, 0) == Approx(2 * (1 - 2) * s + 0.5).epsilon(1e-12));
  CHECK(y(0, 2) == Approx(2 * (3 - 2) * s + 0.5).epsilon(1e-12));
  CHECK(y(0, 4) == Approx(-1.0));
  CHECK_THROWS_WITH(norm.forward(nn::Tensor<double>::Ones(2, 5), y),
                    Catch::Contains("g.norm.weight: input has 5 features, expected 6 (2x1x3)"));
  CHECK_THROWS_WITH(nn::InstanceNorm2d<double>(4, 1, 1, "inner"),
                    Catch::Contains("inner: expected more than 1 spatial element, got 1x1"));
  CHECK_THROWS_AS(nn::InstanceNorm2d<double>(0, 2, 2), std::invalid_argument);

  Rng rng(31);
  nn::InstanceNorm2d<double> bn(3, 3, 4, "n");
  bn.weight().value = random_tensor(1, 3, rng, 0.5, 1.5);
  bn.bias().value = random_tensor(1, 3, rng);
  auto xr = random_tensor(2, 36, rng, -2.0, 2.0);
  const auto r = random_tensor(2, 36, rng);
  nn::Tensor<double> dx;
  nn::InstanceNorm2d<double>::Cache cache;
  bn.forward(xr, y, cache);
  bn.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    bn.forward(xr, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(xr, dx, loss) < 1e-6);
  CHECK(gradient_error(bn.weight().value, bn.weight().grad, loss) < 1e-6);
  CHECK(gradient_error(bn.bias().value, bn.bias().grad, loss) < 1e-6);
  // In place, and frozen parameters untouched.
  bn.weight().frozen = true;
  const nn::Tensor<double> wgrad = bn.weight().grad;
  nn::Tensor<double> r2 = r;
  bn.backward(r2, &r2, cache);
  CHECK((r2 - dx).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(bn.weight().grad == wgrad);
  CHECK_THROWS_WITH(bn.backward(nn::Tensor<double>::Ones(3, 36), &dx, cache),
                    Catch::Contains("n.weight: output gradient is 3x36, expected 2x36"));
}

TEST_CASE("InstanceNorm2d matches PyTorch", "[nn][instance_norm][pytorch]") {
  const struct {
    const char* file;
    int c, h, w;
  } cases[] = {{"nn/instance_norm2d_small.lkfx", 2, 4, 5},
               {"nn/instance_norm2d_2x2.lkfx", 4, 2, 2}};
  for (const auto& c : cases) {
    INFO(c.file);
    const Fixture f(fixture_path(c.file));
    nn::InstanceNorm2d<float> norm(c.c, c.h, c.w);
    norm.weight().value = f["weight"].as_row<float>();
    norm.bias().value = f["bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::InstanceNorm2d<float>::Cache cache;
    norm.forward(f["x"].as_batch<float>(), y, cache);
    norm.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
    CHECK(close(norm.weight().grad, f["dweight"].as_row<float>()));
    CHECK(close(norm.bias().grad, f["dbias"].as_row<float>()));
  }
}

TEST_CASE("pix2pix's kernel 4, stride 2, padding 1 convolutions: gradients and PyTorch",
          "[nn][conv2d][conv_transpose2d][gradcheck][pytorch]") {
  Rng rng(41);
  nn::Conv2d<double> down(3, 4, 4, 2, 1, 8, 6, "down");
  down.reset_parameters(nn::Init::pytorch, rng);
  CHECK(down.out_height() == 4);
  CHECK(down.out_width() == 3);
  for (double e : layer_gradient_errors(down, 2, rng)) CHECK(e < 1e-6);
  nn::ConvTranspose2d<double> up(4, 3, 4, 2, 1, 0, 4, 3, "up");
  up.reset_parameters(nn::Init::pytorch, rng);
  CHECK(up.out_height() == 8);
  CHECK(up.out_width() == 6);
  for (double e : layer_gradient_errors(up, 2, rng)) CHECK(e < 1e-6);
  // Enough channels for the direct transposed kernels at stride 2.
  nn::ConvTranspose2d<double> wide(32, 16, 4, 2, 1, 0, 4, 4, "wide");
  wide.reset_parameters(nn::Init::pytorch, rng);
  for (double e : layer_gradient_errors(wide, 2, rng)) CHECK(e < 1e-6);

  {
    const Fixture f(fixture_path("nn/conv2d_k4s2p1.lkfx"));
    nn::Conv2d<float> layer(3, 4, 4, 2, 1, 8, 6);
    layer.weight().value = f["weight"].as_batch<float>();
    layer.bias().value = f["bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::Conv2d<float>::Cache cache;
    layer.forward(f["x"].as_batch<float>(), y, cache);
    layer.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
    CHECK(close(layer.weight().grad, f["dweight"].as_batch<float>()));
    CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
  }
  {
    const Fixture f(fixture_path("nn/conv_transpose2d_k4s2p1.lkfx"));
    nn::ConvTranspose2d<float> layer(4, 3, 4, 2, 1, 0, 4, 3);
    layer.weight().value = f["weight"].as_batch<float>();
    layer.bias().value = f["bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::ConvTranspose2d<float>::Cache cache;
    layer.forward(f["x"].as_batch<float>(), y, cache);
    layer.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(dx, f["dx"].as_batch<float>()));
    CHECK(close(layer.weight().grad, f["dweight"].as_batch<float>()));
    CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
  }
}
