// GCC 12 under the sanitizers reports -Wuninitialized inside its own AVX-512 intrinsics (the
// "__Y = __Y" of _mm512_undefined_*) as Eigen inlines them; the code is fine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <catch2/catch.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace {

struct DeconvCase {
  int batch, cin, cout, kernel, stride, padding, output_padding, height, width;
};

// Checks dL/dx, dL/dW and dL/db of L = sum(y .* r) against central differences.
void check_deconv_gradients(const DeconvCase& c) {
  Rng rng(12);
  nn::ConvTranspose2d<double> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.output_padding,
                                    c.height, c.width, "d");
  layer.reset_parameters(nn::Init::pytorch, rng);
  for (double e : layer_gradient_errors(layer, c.batch, rng)) CHECK(e < 1e-6);
}

}  // namespace

TEST_CASE("ConvTranspose2d output size follows PyTorch", "[nn][conv_transpose2d]") {
  const nn::ConvTranspose2d<float> up(64, 256, 5, 2, 2, 1, 4, 4);  // (4-1)*2 - 4 + 5 + 1
  CHECK(up.out_height() == 8);
  CHECK(up.out_width() == 8);
  CHECK(up.out_features() == 256 * 64);
  const nn::ConvTranspose2d<float> odd(2, 3, 5, 2, 2, 1, 4, 3);
  CHECK(odd.out_height() == 8);
  CHECK(odd.out_width() == 6);
  const nn::ConvTranspose2d<float> plain(1, 1, 3, 1, 0, 0, 4, 5);
  CHECK(plain.out_height() == 6);
  CHECK(plain.out_width() == 7);
}

TEST_CASE("ConvTranspose2d computes a hand-checked transposed convolution",
          "[nn][conv_transpose2d]") {
  // Stride 2 = kernel 2: every input pixel paints value * kernel into its own 2x2 block;
  // output_padding 1 adds a last row and column that only the bias reaches.
  nn::ConvTranspose2d<double> layer(1, 1, 2, 2, 0, 1, 2, 2);
  REQUIRE(layer.out_height() == 5);
  layer.weight().value << 1, 2, 3, 4;
  layer.bias().value << 0.5;
  nn::Tensor<double> x(1, 4), y, dx;
  x << 1, 2, 3, 4;
  nn::ConvTranspose2d<double>::Cache cache;
  layer.forward(x, y, cache);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const double expected =
          i < 4 && j < 4 ? x(0, (i / 2) * 2 + j / 2) * layer.weight().value(0, (i % 2) * 2 + j % 2)
                         : 0.0;
      CHECK(y(0, i * 5 + j) == expected + 0.5);
    }
  nn::Tensor<double> dy = nn::Tensor<double>::Zero(1, 25);
  dy(0, 6) = 1.0;   // output (1,1): input (0,0) through tap (1,1)
  dy(0, 24) = 7.0;  // output (4,4): reached by no input
  layer.backward(dy, &dx, cache);
  CHECK(dx(0, 0) == 4.0);
  CHECK(dx.rightCols(3).isZero());
  CHECK(layer.weight().grad(0, 3) == 1.0);
  CHECK(layer.weight().grad.leftCols(3).isZero());
  CHECK(layer.bias().grad(0, 0) == 8.0);
}

TEST_CASE("ConvTranspose2d is the adjoint of Conv2d", "[nn][conv_transpose2d]") {
  // <conv(u), v> = <u, deconv(v)> when both share the weight (no bias).
  Rng rng(3);
  nn::Conv2d<double> conv(3, 4, 5, 2, 2, 8, 6);
  nn::ConvTranspose2d<double> deconv(4, 3, 5, 2, 2, 1, conv.out_height(), conv.out_width());
  REQUIRE(deconv.out_height() == 8);
  REQUIRE(deconv.out_width() == 6);
  conv.reset_parameters(nn::Init::pytorch, rng);
  conv.bias().value.setZero();
  deconv.weight().value = conv.weight().value;
  const auto u = random_tensor(3, conv.in_features(), rng);
  const auto v = random_tensor(3, conv.out_features(), rng);
  nn::Tensor<double> cu, dv;
  conv.forward(u, cu);
  deconv.forward(v, dv);
  CHECK(std::abs((cu.array() * v.array()).sum() - (u.array() * dv.array()).sum()) < 1e-10);
}

TEST_CASE("ConvTranspose2d gradients match finite differences",
          "[nn][conv_transpose2d][gradcheck]") {
  SECTION("stride 1, padding 1, non-square") {
    check_deconv_gradients({4, 2, 3, 3, 1, 1, 0, 4, 5});
  }
  SECTION("stride 2, no padding") {
    check_deconv_gradients({3, 3, 2, 3, 2, 0, 0, 3, 4});
  }
  SECTION("published form: 5x5, stride 2, padding 2, output_padding 1") {
    check_deconv_gradients({5, 2, 3, 5, 2, 2, 1, 4, 3});
  }
  SECTION("stride 3, output_padding 2") {
    check_deconv_gradients({2, 2, 2, 3, 3, 1, 2, 3, 2});
  }
}

TEST_CASE("ConvTranspose2d matches PyTorch", "[nn][conv_transpose2d][pytorch]") {
  SECTION("small shapes, PyTorch's weights") {
    const DeconvCase cases[] = {
        {3, 2, 3, 3, 1, 1, 0, 4, 5}, {2, 3, 2, 3, 2, 0, 0, 3, 4}, {2, 2, 3, 5, 2, 2, 1, 4, 3}};
    const char* names[] = {"small", "stride2", "stride2_pad2_op1"};
    for (int i = 0; i < 3; ++i) {
      const auto& c = cases[i];
      INFO(names[i]);
      const Fixture f(fixture_path(std::string("nn/conv_transpose2d_") + names[i] + ".lkfx"));
      nn::ConvTranspose2d<float> layer(c.cin, c.cout, c.kernel, c.stride, c.padding,
                                       c.output_padding, c.height, c.width);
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
  SECTION("published shapes (decoder 4->8->16->32), formula weights") {
    const DeconvCase cases[] = {{2, 64, 256, 5, 2, 2, 1, 4, 4},
                                {2, 256, 128, 5, 2, 2, 1, 8, 8},
                                {2, 128, 96, 5, 2, 2, 1, 16, 16}};
    const char* names[] = {"deconv1", "deconv2", "deconv3"};
    for (int i = 0; i < 3; ++i) {
      const auto& c = cases[i];
      INFO(names[i]);
      const Fixture f(fixture_path(std::string("nn/conv_transpose2d_") + names[i] + ".lkfx"));
      nn::ConvTranspose2d<float> layer(c.cin, c.cout, c.kernel, c.stride, c.padding,
                                       c.output_padding, c.height, c.width);
      layer.weight().value = formula_tensor<float>(c.cin, c.cout * c.kernel * c.kernel, 0.0, 0.05);
      layer.bias().value = formula_tensor<float>(1, c.cout, 1.0, 0.1);
      const auto x = formula_tensor<float>(c.batch, layer.in_features(), 2.0, 1.0);
      const auto dy = formula_tensor<float>(c.batch, layer.out_features(), 3.0, 1.0);
      nn::Tensor<float> y, dx;
      nn::ConvTranspose2d<float>::Cache cache;
      layer.forward(x, y, cache);
      layer.backward(dy, &dx, cache);
      CHECK(close(subsample(y, f, "y"), f["y"].as_row<float>()));
      CHECK(close(subsample(dx, f, "dx"), f["dx"].as_row<float>()));
      CHECK(close(subsample(layer.weight().grad, f, "dweight"), f["dweight"].as_row<float>()));
      CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
    }
  }
}

TEST_CASE("ConvTranspose2d: thread counts agree, frozen parameters, null dx",
          "[nn][conv_transpose2d]") {
  Rng rng(6);
  nn::ConvTranspose2d<double> layer(3, 2, 5, 2, 2, 1, 4, 3, "decode.up1");
  layer.reset_parameters(nn::Init::xavier, rng);
  const auto x = random_tensor(9, layer.in_features(), rng);
  const auto r = random_tensor(9, layer.out_features(), rng);
  nn::Tensor<double> y1, y2, dx1, dx2;
  nn::ConvTranspose2d<double>::Cache cache;
  const int saved = thread_count();
  set_thread_count(1);
  layer.forward(x, y1, cache);
  layer.backward(r, &dx1, cache);
  const nn::Tensor<double> g1 = layer.weight().grad;
  set_thread_count(2);
  layer.weight().zero_grad();
  layer.forward(x, y2, cache);
  layer.backward(r, &dx2, cache);
  set_thread_count(saved);
  CHECK((y1 - y2).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((dx1 - dx2).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((g1 - layer.weight().grad).cwiseAbs().maxCoeff() < 1e-12);
  layer.weight().frozen = true;
  layer.bias().frozen = true;
  const nn::Tensor<double> w = layer.weight().grad, b = layer.bias().grad;
  layer.backward(r, nullptr, cache);
  CHECK(layer.weight().grad == w);
  CHECK(layer.bias().grad == b);
  CHECK(layer.parameters()[0]->name == "decode.up1.weight");
  CHECK(layer.parameters()[0]->value.rows() == 3);
  CHECK(layer.parameters()[0]->value.cols() == 2 * 25);
}

TEST_CASE("ConvTranspose2d rejects bad shapes with clear errors", "[nn][conv_transpose2d]") {
  nn::ConvTranspose2d<float> layer(64, 256, 5, 2, 2, 1, 4, 4, "decode.up1");
  nn::Tensor<float> y;
  CHECK_THROWS_WITH(layer.forward(nn::Tensor<float>::Zero(2, 1000), y),
                    Catch::Contains("decode.up1.weight: input has 1000 features, expected 1024"));
  CHECK_THROWS_WITH(nn::ConvTranspose2d<float>(1, 1, 5, 2, 2, 2, 4, 4, "d"),
                    Catch::Contains("output_padding 2 must be smaller than the stride 2"));
  CHECK_THROWS_WITH(nn::ConvTranspose2d<float>(1, 1, 3, 1, 0, 1, 4, 4, "d"),
                    Catch::Contains("output_padding 1 must be smaller than the stride 1"));
  CHECK_THROWS_AS(nn::ConvTranspose2d<float>(1, 1, 1, 1, 3, 0, 2, 2), std::invalid_argument);
}
