// GCC 12 under the sanitizers reports -Wuninitialized inside its own AVX-512 intrinsics (the
// "__Y = __Y" of _mm512_undefined_*) as Eigen inlines them; the code is fine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <catch2/catch.hpp>
#include <lookaround/core/random.hpp>
#include <lookaround/nn/avg_pool2d.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("AvgPool2d output size and a hand-checked case", "[nn][avg_pool2d]") {
  CHECK(nn::AvgPool2d<float>(32, 3, 2, 15, 15).out_height() == 7);
  CHECK(nn::AvgPool2d<float>(64, 3, 2, 7, 7).out_features() == 576);
  // 3x5 image, 3x3 windows, stride 2: two windows (columns 0-2 and 2-4); the last row of a
  // larger input would be dropped by the floor rule.
  nn::AvgPool2d<double> pool(1, 3, 2, 3, 5);
  REQUIRE(pool.out_features() == 2);
  nn::Tensor<double> x(1, 15), y, dx;
  x << 0, 1, 2, 3, 4,  //
      5, 6, 7, 8, 9,   //
      10, 11, 12, 13, 14;
  nn::AvgPool2d<double>::Cache cache;
  pool.forward(x, y, cache);
  CHECK(y(0, 0) == Approx(6.0));
  CHECK(y(0, 1) == Approx(8.0));
  nn::Tensor<double> dy(1, 2);
  dy << 9, 18;
  pool.backward(dy, &dx, cache);
  CHECK(dx(0, 0) == Approx(1.0));
  CHECK(dx(0, 2) == Approx(3.0));  // shared column: both windows
  CHECK(dx(0, 4) == Approx(2.0));
  CHECK(dx.sum() == Approx(27.0));
}

TEST_CASE("AvgPool2d gradients match finite differences", "[nn][avg_pool2d][gradcheck]") {
  Rng rng(8);
  nn::AvgPool2d<double> pool(2, 3, 2, 8, 9);
  auto x = random_tensor(3, pool.in_features(), rng);
  const auto r = random_tensor(3, pool.out_features(), rng);
  nn::Tensor<double> y, dx;
  nn::AvgPool2d<double>::Cache cache;
  pool.forward(x, y, cache);
  pool.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    pool.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss, 1e-6, 1000) < 1e-6);
}

TEST_CASE("AvgPool2d matches PyTorch", "[nn][avg_pool2d][pytorch]") {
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
    const Fixture f(fixture_path(std::string("nn/avg_pool2d_") + c.name + ".lkfx"));
    nn::AvgPool2d<float> pool(c.channels, c.kernel, c.stride, c.height, c.width);
    nn::Tensor<float> y, dx;
    nn::AvgPool2d<float>::Cache cache;
    pool.forward(f["x"].as_batch<float>(), y, cache);
    pool.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(close(y, f["y"].as_batch<float>()));
    CHECK(close(subsample(dx, f, "dx"), f["dx"].as_row<float>()));
  }
}

TEST_CASE("AvgPool2d rejects bad shapes", "[nn][avg_pool2d]") {
  nn::AvgPool2d<float> pool(32, 3, 2, 15, 15, "sense.pool2");
  nn::Tensor<float> y;
  CHECK_THROWS_WITH(pool.forward(nn::Tensor<float>::Zero(1, 7), y),
                    Catch::Contains("sense.pool2: input has 7 features, expected 7200"));
  CHECK_THROWS_AS(nn::AvgPool2d<float>(0, 3, 2, 15, 15), std::invalid_argument);
  CHECK_THROWS_AS(nn::AvgPool2d<float>(1, 3, 0, 15, 15), std::invalid_argument);
}

TEST_CASE("AvgPool2d on large planes (separable sums) matches the window loops",
          "[nn][avg_pool2d]") {
  // Planes too large for the window matrix take the separable path; check it against the
  // definition, forward and backward, at strides below, at and above the kernel.
  Rng rng(5);
  struct Shape {
    int kernel, stride, h, w;
  };
  for (const Shape s : {Shape{3, 2, 40, 33}, Shape{4, 3, 37, 50}, Shape{2, 2, 64, 64}}) {
    nn::AvgPool2d<double> pool(2, s.kernel, s.stride, s.h, s.w);
    const int oh = pool.out_height(), ow = pool.out_width();
    nn::Tensor<double> x(2, pool.in_features()), dy(2, pool.out_features());
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = normal01(rng);
    for (Eigen::Index k = 0; k < dy.size(); ++k) dy.data()[k] = normal01(rng);
    nn::Tensor<double> y, dx;
    nn::AvgPool2d<double>::Cache cache;
    pool.forward(x, y, cache);
    pool.backward(dy, &dx, cache);
    nn::Tensor<double> y_ref = nn::Tensor<double>::Zero(2, pool.out_features());
    nn::Tensor<double> dx_ref = nn::Tensor<double>::Zero(2, pool.in_features());
    const double n = double(s.kernel) * s.kernel;
    for (int plane = 0; plane < 4; ++plane)
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox) {
          const Eigen::Index o = Eigen::Index{plane} * oh * ow + oy * ow + ox;
          for (int i = oy * s.stride; i < oy * s.stride + s.kernel; ++i)
            for (int j = ox * s.stride; j < ox * s.stride + s.kernel; ++j) {
              const Eigen::Index at = Eigen::Index{plane} * s.h * s.w + i * s.w + j;
              y_ref.data()[o] += x.data()[at] / n;
              dx_ref.data()[at] += dy.data()[o] / n;
            }
        }
    INFO("kernel " << s.kernel << " stride " << s.stride << " " << s.h << "x" << s.w);
    CHECK((y - y_ref).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((dx - dx_ref).cwiseAbs().maxCoeff() < 1e-12);
  }
}
