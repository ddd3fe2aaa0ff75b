// GCC 12 under the sanitizers reports -Wuninitialized inside its own AVX-512 intrinsics (the
// "__Y = __Y" of _mm512_undefined_*) as Eigen inlines them; the code is fine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <catch2/catch.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>
#include <support/thread_pass.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace {

struct ConvCase {
  int batch, cin, cout, kernel, stride, padding, height, width;
};

// Checks dL/dx, dL/dW and dL/db of L = sum(y .* r) against central differences.
void check_conv_gradients(const ConvCase& c) {
  Rng rng(11);
  nn::Conv2d<double> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.height, c.width, "c");
  layer.reset_parameters(nn::Init::pytorch, rng);
  for (double e : layer_gradient_errors(layer, c.batch, rng)) CHECK(e < 1e-6);
}

}  // namespace

TEST_CASE("Conv2d output size follows PyTorch", "[nn][conv2d]") {
  const nn::Conv2d<float> same(3, 32, 5, 1, 2, 32, 32);
  CHECK(same.out_height() == 32);
  CHECK(same.out_width() == 32);
  CHECK(same.out_features() == 32 * 32 * 32);
  const nn::Conv2d<float> strided(2, 4, 5, 2, 2, 9, 6);  // floor((9+4-5)/2)+1, floor((6+4-5)/2)+1
  CHECK(strided.out_height() == 5);
  CHECK(strided.out_width() == 3);
  const nn::Conv2d<float> valid(1, 1, 3, 2, 0, 8, 7);
  CHECK(valid.out_height() == 3);
  CHECK(valid.out_width() == 3);
}

TEST_CASE("Conv2d computes a hand-checked convolution", "[nn][conv2d]") {
  // One 3x3 image 1..9, a 2x2 kernel [[1,0],[0,2]], bias 0.5, padding 1, stride 2 -> 2x2:
  // positions (-1,-1), (-1,1), (1,-1), (1,1) of the top-left tap.
  nn::Conv2d<double> layer(1, 1, 2, 2, 1, 3, 3);
  layer.weight().value << 1, 0, 0, 2;
  layer.bias().value << 0.5;
  nn::Tensor<double> x(1, 9), y, dx;
  x << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  nn::Conv2d<double>::Cache cache;
  layer.forward(x, y, cache);
  REQUIRE(y.cols() == 4);
  // (0,0): 2*x[0,0]=2; (0,1): 2*x[0,2]=6; (1,0): x[0,0]... top-left tap at (1,-1) is outside,
  // bottom-right at (2,0) = 7 -> 14; (1,1): x[1,1]=5 + 2*x[2,2]=18 -> 23.
  CHECK(y(0, 0) == 2.5);
  CHECK(y(0, 1) == 6.5);
  CHECK(y(0, 2) == 14.5);
  CHECK(y(0, 3) == 23.5);
  layer.backward(nn::Tensor<double>::Ones(1, 4), &dx, cache);
  CHECK(layer.bias().grad(0, 0) == 4.0);
  // dW[0] (top-left tap) sees x at (1,1) only; dW[3] (bottom-right) sees (0,0),(0,2),(2,0),(2,2).
  CHECK(layer.weight().grad(0, 0) == 5.0);
  CHECK(layer.weight().grad(0, 3) == 1 + 3 + 7 + 9);
  CHECK(layer.weight().grad(0, 1) == 4 + 6);  // top-right tap at (-1,0),(-1,2),(1,0),(1,2)
  CHECK(dx(0, 4) == 1.0);                     // (1,1): top-left tap of output (1,1)
  CHECK(dx(0, 0) == 2.0);
  CHECK(dx(0, 1) == 0.0);
}

TEST_CASE("Conv2d gradients match finite differences", "[nn][conv2d][gradcheck]") {
  SECTION("3x3, padding 1, non-square") {
    check_conv_gradients({4, 2, 3, 3, 1, 1, 5, 6});
  }
  SECTION("stride 2, no padding") {
    check_conv_gradients({3, 3, 2, 3, 2, 0, 7, 8});
  }
  SECTION("5x5, stride 2, padding 2") {
    check_conv_gradients({4, 2, 4, 5, 2, 2, 9, 6});
  }
  SECTION("1x1 kernel") {
    check_conv_gradients({2, 3, 2, 1, 1, 0, 3, 4});
  }
  SECTION("published 5x5 pad 2 at 7x7, batch large enough for grouped GEMMs") {
    check_conv_gradients({9, 3, 4, 5, 1, 2, 7, 7});
  }
  // Enough channels for the direct kernels (direct_conv.hpp), with rows longer than one
  // register segment, output channels that do not fill whole blocks, and every kernel size
  // path of the weight gradient (two kernel rows at a time, then one).
  SECTION("direct: 5x5 pad 2, 11 wide, 20 -> 18 channels") {
    check_conv_gradients({3, 20, 18, 5, 1, 2, 6, 11});
  }
  SECTION("direct: 3x3 pad 0, 16 -> 16 channels") {
    check_conv_gradients({2, 16, 16, 3, 1, 0, 5, 9});
  }
  SECTION("direct forward, lowered input gradient: 3 -> 16 channels") {
    check_conv_gradients({3, 3, 16, 5, 1, 2, 6, 11});
  }
  // Few input channels and rows of at least two packets: the forward along rows (run_rows),
  // with a partial last packet, a packet wholly past the row, and a partial channel block.
  SECTION("direct forward along rows: 3 -> 10 channels, 21 wide; 1 -> 16, 16 wide") {
    check_conv_gradients({2, 3, 10, 5, 1, 2, 4, 21});
    check_conv_gradients({2, 1, 16, 3, 1, 1, 3, 16});
  }
  SECTION("direct: 7x7 pad 3 and 2x2 pad 1") {
    check_conv_gradients({2, 16, 17, 7, 1, 3, 4, 5});
    check_conv_gradients({2, 17, 16, 2, 1, 1, 3, 4});
  }
}

TEST_CASE("Conv2d matches PyTorch", "[nn][conv2d][pytorch]") {
  SECTION("small shapes, PyTorch's weights") {
    const ConvCase cases[] = {
        {3, 2, 3, 3, 1, 1, 5, 6}, {2, 3, 2, 3, 2, 0, 7, 8}, {2, 2, 4, 5, 2, 2, 9, 6}};
    const char* names[] = {"small", "stride2", "stride2_pad2"};
    for (int i = 0; i < 3; ++i) {
      const auto& c = cases[i];
      INFO(names[i]);
      const Fixture f(fixture_path(std::string("nn/conv2d_") + names[i] + ".lkfx"));
      nn::Conv2d<float> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.height, c.width);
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
  }
  SECTION("published shapes (sense.conv1-3), formula weights") {
    const ConvCase cases[] = {
        {2, 3, 32, 5, 1, 2, 32, 32}, {2, 32, 32, 5, 1, 2, 15, 15}, {8, 32, 64, 5, 1, 2, 7, 7}};
    const char* names[] = {"conv1", "conv2", "conv3"};
    for (int i = 0; i < 3; ++i) {
      const auto& c = cases[i];
      INFO(names[i]);
      const Fixture f(fixture_path(std::string("nn/conv2d_") + names[i] + ".lkfx"));
      nn::Conv2d<float> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.height, c.width);
      layer.weight().value = formula_tensor<float>(c.cout, c.cin * c.kernel * c.kernel, 0.0, 0.05);
      layer.bias().value = formula_tensor<float>(1, c.cout, 1.0, 0.1);
      const auto x = formula_tensor<float>(c.batch, layer.in_features(), 2.0, 1.0);
      const auto dy = formula_tensor<float>(c.batch, layer.out_features(), 3.0, 1.0);
      nn::Tensor<float> y, dx;
      nn::Conv2d<float>::Cache cache;
      layer.forward(x, y, cache);
      layer.backward(dy, &dx, cache);
      CHECK(close(subsample(y, f, "y"), f["y"].as_row<float>()));
      CHECK(close(subsample(dx, f, "dx"), f["dx"].as_row<float>()));
      // dW sums batch * 49..1024 products of size ~1 that cancel to ~0.02 in places: PyTorch's
      // own float result is 2.5e-5 from the exact (double) one there, so a different summation
      // order, even an exact one, cannot meet 1e-5 everywhere.
      CHECK(
          close(subsample(layer.weight().grad, f, "dweight"), f["dweight"].as_row<float>(), 1e-4));
      CHECK(close(layer.bias().grad, f["dbias"].as_row<float>()));
    }
  }
}

TEST_CASE("Conv2d: thread counts agree, gradients accumulate, frozen and null dx", "[nn][conv2d]") {
  Rng rng(5);
  nn::Conv2d<double> layer(3, 4, 3, 1, 1, 6, 5, "c");
  layer.reset_parameters(nn::Init::xavier, rng);
  CHECK(layer.bias().value.isZero());
  const auto x = random_tensor(7, layer.in_features(), rng);
  const auto r = random_tensor(7, layer.out_features(), rng);
  nn::Tensor<double> y1, y2, dx1, dx2;
  nn::Conv2d<double>::Cache cache;
  const int saved = thread_count();
  set_thread_count(1);
  layer.forward(x, y1, cache);
  layer.backward(r, &dx1, cache);
  const nn::Tensor<double> g1 = layer.weight().grad, b1 = layer.bias().grad;
  set_thread_count(2);
  layer.weight().zero_grad();
  layer.forward(x, y2, cache);
  layer.backward(r, &dx2, cache);
  set_thread_count(saved);
  CHECK((y1 - y2).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((dx1 - dx2).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((g1 - layer.weight().grad).cwiseAbs().maxCoeff() < 1e-12);
  layer.backward(r, nullptr, cache);  // accumulates, no input gradient wanted
  CHECK((layer.weight().grad - 2 * g1).cwiseAbs().maxCoeff() < 1e-12);
  layer.weight().frozen = true;
  const nn::Tensor<double> before = layer.weight().grad;
  layer.backward(r, &dx2, cache);
  CHECK(layer.weight().grad == before);
  CHECK((layer.bias().grad - 4 * b1).cwiseAbs().maxCoeff() < 1e-12);  // bias never zeroed
  CHECK(layer.parameters().size() == 2);
  CHECK(layer.parameters()[0]->name == "c.weight");
  CHECK(layer.parameters()[1]->name == "c.bias");
}

TEST_CASE("Conv2d direct kernels: bit-identical for any thread count, frozen weight",
          "[nn][conv2d]") {
  // Enough channels for direct_conv.hpp; gradients are summed per fixed item of samples, so
  // not even the thread count changes the result.
  Rng rng(6);
  nn::Conv2d<float> layer(32, 32, 5, 1, 2, 9, 9, "c");
  layer.reset_parameters(nn::Init::pytorch, rng);
  nn::Tensor<float> x(11, layer.in_features()), r(11, layer.out_features());
  for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = static_cast<float>(normal01(rng));
  for (Eigen::Index k = 0; k < r.size(); ++k) r.data()[k] = static_cast<float>(normal01(rng));
  nn::Conv2d<float>::Cache cache;
  const auto one = testing::pass_on_threads(layer, x, r, 1, cache);
  const auto two = testing::pass_on_threads(layer, x, r, 2, cache);
  CHECK(one.y == two.y);
  CHECK(one.dx == two.dx);
  CHECK(one.dw == two.dw);
  CHECK(one.db == two.db);
  layer.weight().frozen = true;
  layer.backward(r, nullptr, cache);
  CHECK(one.dw == layer.weight().grad);
  CHECK((layer.bias().grad - 2 * one.db).cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("Conv2d direct forward at batches of 1 to 3: bit for bit the same rows of a large batch",
          "[nn][conv2d]") {
  // Small batches split over the threads by output-channel blocks (64 and 40 channels: two
  // blocks, the second of 40 half padding) or by rows (32 channels: one block), unlike a large
  // batch; every output must still be the one the large batch computes on one thread.
  for (int out_c : {64, 40, 32}) {
    Rng rng(static_cast<std::uint64_t>(out_c));
    nn::Conv2d<float> layer(32, out_c, 5, 1, 2, 7, 7, "c");
    layer.reset_parameters(nn::Init::pytorch, rng);
    layer.bias().value.setRandom();
    nn::Tensor<float> x(11, layer.in_features()), all, part;
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = static_cast<float>(normal01(rng));
    const int saved = thread_count();
    set_thread_count(1);
    layer.forward(x, all);
    set_thread_count(2);
    for (Eigen::Index batch : {1, 2, 3}) {
      layer.forward(x.middleRows(4, batch), part);
      CHECK(part == all.middleRows(4, batch));
    }
    set_thread_count(saved);
  }
}

TEST_CASE("Conv2d rejects bad shapes with clear errors", "[nn][conv2d]") {
  nn::Conv2d<float> layer(3, 8, 5, 1, 2, 32, 32, "sense.conv1");
  nn::Tensor<float> y;
  CHECK_THROWS_WITH(layer.forward(nn::Tensor<float>::Zero(2, 3 * 32 * 31), y),
                    Catch::Contains("sense.conv1.weight: input has 2976 features, expected 3072"));
  nn::Conv2d<float>::Cache cache;
  layer.forward(nn::Tensor<float>::Zero(2, 3 * 32 * 32), y, cache);
  CHECK_THROWS_WITH(layer.backward(nn::Tensor<float>::Zero(3, y.cols()), nullptr, cache),
                    Catch::Contains("output gradient"));
  CHECK_THROWS_WITH(nn::Conv2d<float>(1, 1, 7, 1, 1, 4, 4, "big"),
                    Catch::Contains("big: kernel 7 is larger than the padded input 6"));
  CHECK_THROWS_AS(nn::Conv2d<float>(1, 1, 3, 0, 1, 4, 4), std::invalid_argument);
  CHECK_THROWS_AS(nn::Conv2d<float>(0, 1, 3, 1, 1, 4, 4), std::invalid_argument);
}
