// GCC 12 under the sanitizers reports -Wuninitialized inside its own AVX-512 intrinsics (the
// "__Y = __Y" of _mm512_undefined_*) as Eigen inlines them; the code is fine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <lookaround/nn/max_pool2d.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("MaxPool2d output size and a hand-checked case", "[nn][max_pool2d]") {
  CHECK(nn::MaxPool2d<float>(32, 3, 2, 32, 32).out_height() == 15);
  CHECK(nn::MaxPool2d<float>(32, 3, 2, 15, 15).out_width() == 7);
  CHECK(nn::MaxPool2d<float>(64, 3, 2, 7, 7).out_features() == 64 * 3 * 3);
  // 4x4 image, 2x2 windows, stride 2; the first window has a tie (5 at (0,1) and (1,0)).
  nn::MaxPool2d<double> pool(1, 2, 2, 4, 4);
  nn::Tensor<double> x(1, 16), y, dx;
  x << 1, 5, 2, 0,   //
      5, 3, 9, 1,    //
      -1, -2, 4, 4,  //
      -3, -4, 4, 8;
  nn::MaxPool2d<double>::Cache cache;
  pool.forward(x, y, cache);
  REQUIRE(y.cols() == 4);
  CHECK(y(0, 0) == 5);
  CHECK(y(0, 1) == 9);
  CHECK(y(0, 2) == -1);
  CHECK(y(0, 3) == 8);
  nn::Tensor<double> dy(1, 4);
  dy << 1, 2, 3, 4;
  pool.backward(dy, &dx, cache);
  CHECK(dx(0, 1) == 1);  // the first of the tied maxima takes the gradient
  CHECK(dx(0, 4) == 0);
  CHECK(dx(0, 6) == 2);
  CHECK(dx(0, 8) == 3);
  CHECK(dx(0, 15) == 4);
  CHECK(dx.sum() == 10);
}

TEST_CASE("MaxPool2d propagates NaN like PyTorch", "[nn][max_pool2d]") {
  nn::MaxPool2d<float> pool(1, 2, 1, 2, 3);
  nn::Tensor<float> x(1, 6), y;
  x << 1, std::numeric_limits<float>::quiet_NaN(), 2, 3, 4, 5;
  pool.forward(x, y);
  CHECK(std::isnan(y(0, 0)));
  CHECK(std::isnan(y(0, 1)));
}

TEST_CASE("MaxPool2d gradients match finite differences", "[nn][max_pool2d][gradcheck]") {
  Rng rng(7);
  nn::MaxPool2d<double> pool(3, 3, 2, 9, 8);
  auto x = random_tensor(3, pool.in_features(), rng);  // continuous values: no ties
  const auto r = random_tensor(3, pool.out_features(), rng);
  nn::Tensor<double> y, dx;
  nn::MaxPool2d<double>::Cache cache;
  pool.forward(x, y, cache);
  pool.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    pool.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss, 1e-7, 1000) < 1e-6);
}

TEST_CASE("MaxPool2d matches PyTorch, ties included", "[nn][max_pool2d][pytorch]") {
  struct Case {
    const char* name;
    int channels, kernel, stride, height, width;
  };
  const Case cases[] = {{"small", 3, 3, 2, 7, 6},
                        {"k2s1", 2, 2, 1, 4, 5},
                        {"published1", 32, 3, 2, 32, 32},
                        {"published2", 32, 3, 2, 15, 15},
                        {"published3", 64, 3, 2, 7, 7}};
  for (const auto& c : cases) {
    INFO(c.name);
    const Fixture f(fixture_path(std::string("nn/max_pool2d_") + c.name + ".lkfx"));
    nn::MaxPool2d<float> pool(c.channels, c.kernel, c.stride, c.height, c.width);
    nn::Tensor<float> y, dx;
    nn::MaxPool2d<float>::Cache cache;
    pool.forward(f["x"].as_batch<float>(), y, cache);
    pool.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(subsample(dx, f, "dx"), f["dx"].as_row<float>()));
  }
}

TEST_CASE("MaxPool2d rejects bad shapes", "[nn][max_pool2d]") {
  nn::MaxPool2d<float> pool(32, 3, 2, 32, 32, "sense.pool1");
  nn::Tensor<float> y;
  CHECK_THROWS_WITH(pool.forward(nn::Tensor<float>::Zero(1, 100), y),
                    Catch::Contains("sense.pool1: input has 100 features, expected 32768"));
  nn::MaxPool2d<float>::Cache cache;
  pool.forward(nn::Tensor<float>::Zero(2, 32 * 32 * 32), y, cache);
  nn::Tensor<float> dx;
  CHECK_THROWS_WITH(pool.backward(nn::Tensor<float>::Zero(1, y.cols()), &dx, cache),
                    Catch::Contains("sense.pool1: output gradient is 1x7200, expected 2x7200"));
  CHECK_THROWS_AS(nn::MaxPool2d<float>(1, 5, 1, 3, 3), std::invalid_argument);
}

TEST_CASE("MaxPool2d's float kernels agree with the portable path", "[nn][max_pool2d]") {
  // Float runs the AVX-512 kernels where the CPU has them (strides 1 and 2); double always runs
  // the portable one. Small integers make ties common; NaN must win wherever it lies.
  Rng rng(11);
  struct Shape {
    int kernel, stride, h, w;
  };
  for (const Shape s : {Shape{3, 2, 32, 32}, Shape{3, 2, 15, 15}, Shape{2, 2, 9, 40},
                        Shape{3, 1, 7, 21}, Shape{2, 1, 5, 17}, Shape{3, 3, 10, 11}}) {
    nn::MaxPool2d<float> fast(2, s.kernel, s.stride, s.h, s.w);
    nn::MaxPool2d<double> portable(2, s.kernel, s.stride, s.h, s.w);
    nn::Tensor<float> x(3, fast.in_features());
    for (Eigen::Index k = 0; k < x.size(); ++k)
      x.data()[k] = static_cast<float>(uniform_int(rng, 5)) - 2.0f;
    x(1, 7) = std::numeric_limits<float>::quiet_NaN();
    x(2, s.w + 3) = -std::numeric_limits<float>::infinity();
    const nn::Tensor<double> xd = x.cast<double>();
    nn::Tensor<float> y, dx;
    nn::Tensor<double> yd, dxd;
    nn::MaxPool2d<float>::Cache cache;
    nn::MaxPool2d<double>::Cache cached;
    fast.forward(x, y, cache);
    portable.forward(xd, yd, cached);
    INFO("kernel " << s.kernel << " stride " << s.stride << " " << s.h << "x" << s.w);
    REQUIRE(cache.argmax == cached.argmax);
    for (Eigen::Index k = 0; k < y.size(); ++k) {
      if (std::isnan(yd.data()[k]))
        CHECK(std::isnan(y.data()[k]));
      else
        CHECK(double(y.data()[k]) == yd.data()[k]);
    }
    nn::Tensor<float> inference;
    fast.forward(x, inference);
    CHECK(inference.cwiseEqual(y).count() + inference.array().isNaN().count() == y.size());
    const nn::Tensor<float> dy = nn::Tensor<float>::Random(3, fast.out_features());
    fast.backward(dy, &dx, cache);
    portable.backward(dy.cast<double>(), &dxd, cached);
    CHECK((dx.cast<double>() - dxd).cwiseAbs().maxCoeff() < 1e-6);
  }
}
