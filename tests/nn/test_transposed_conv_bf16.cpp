// bf16 precision of the direct ConvTranspose2d kernels (kernels/tap_conv_bf16.hpp): the
// emulated path is fp32 on rounded operands exactly, the vdpbf16ps path matches it up to the
// order of fp32 additions, and the error against fp32 is bf16's.
// (Test cases inside the namespace: the test files of a folder are built as one unit.)
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <lookaround/nn/conv_transpose2d_leaky_relu.hpp>
#include <lookaround/nn/kernels/bf16.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace transposed_conv_bf16_test {

struct Shape {
  int batch, cin, cout, kernel, stride, padding, output_padding, height, width;
};

nn::Tensor<float> random_of(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  return random_tensor(rows, cols, rng).cast<float>();
}
nn::Tensor<float> rounded(nn::Tensor<float> t) {
  nn::kernels::round_to_bf16(t.data(), t.size());
  return t;
}
double max_error(const nn::Tensor<float>& a, const nn::Tensor<float>& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

struct Pass {
  nn::Tensor<float> y, dx, dw;
};

// One forward and backward of the direct kernels at the given precision.
Pass run(const nn::kernels::DirectTransposedConv<float>& k, const nn::ConvTranspose2d<float>& l,
         const nn::Tensor<float>& w, const nn::Tensor<float>& b, const nn::Tensor<float>& x,
         const nn::Tensor<float>& dy) {
  Pass p;
  p.y.resize(x.rows(), l.out_features());
  p.dx.resize(x.rows(), l.in_features());
  p.dw = nn::Tensor<float>::Zero(w.rows(), w.cols());
  k.run_forward(w.data(), b.data(), x.data(), x.rows(), p.y.data());
  k.run_backward(w.data(), x.data(), dy.data(), x.rows(), p.dw.data(), p.dx.data());
  return p;
}

void check_shape(const Shape& c) {
  Rng rng(41);
  nn::ConvTranspose2d<float> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.output_padding,
                                   c.height, c.width, "d");
  REQUIRE(nn::kernels::DirectTransposedConv<float>::suitable(layer.geometry(), c.cin));
  layer.reset_parameters(nn::Init::pytorch, rng);
  const nn::Tensor<float> w = layer.weight().value, b = random_of(1, c.cout, rng);
  const auto x = random_of(c.batch, layer.in_features(), rng);
  const auto dy = random_of(c.batch, layer.out_features(), rng);

  nn::kernels::DirectTransposedConv<float> fp32(layer.geometry(), c.cin), emulated = fp32,
                                                                          hardware = fp32;
  emulated.set_precision(nn::Precision::bf16, true);
  hardware.set_precision(nn::Precision::bf16, false);
  const Pass full = run(fp32, layer, w, b, x, dy);
  const Pass em = run(emulated, layer, w, b, x, dy);
  const Pass hw = run(hardware, layer, w, b, x, dy);

  // Emulated bf16 is fp32 on rounded weights, inputs and output gradients, bit for bit.
  const Pass on_rounded = run(fp32, layer, rounded(w), b, rounded(x), rounded(dy));
  CHECK(em.y == on_rounded.y);
  CHECK(em.dx == on_rounded.dx);
  CHECK(em.dw == on_rounded.dw);

  // vdpbf16ps adds two products before the sum: only the order of fp32 additions differs.
  const double y_scale = full.y.cwiseAbs().maxCoeff(), dx_scale = full.dx.cwiseAbs().maxCoeff();
  const double dw_scale = full.dw.cwiseAbs().maxCoeff();
  CHECK(max_error(hw.y, em.y) <= 1e-5 * y_scale);
  CHECK(max_error(hw.dx, em.dx) <= 1e-5 * dx_scale);
  CHECK(max_error(hw.dw, em.dw) <= 1e-5 * dw_scale);

  // Against fp32: each operand carries a relative error of at most 2^-9; the sums of many
  // such products stay within 1 % of the largest output.
  const double y_err = max_error(hw.y, full.y) / y_scale,
               dx_err = max_error(hw.dx, full.dx) / dx_scale;
  INFO("relative error of bf16: forward " << y_err << ", input gradient " << dx_err);
  CHECK(y_err < 1e-2);
  CHECK(dx_err < 1e-2);
  CHECK(y_err > 0);  // the operands were rounded: the results differ from fp32's
}

TEST_CASE("bf16 rounding is to nearest even and keeps NaN and infinities", "[nn][bf16]") {
  using nn::kernels::from_bf16;
  using nn::kernels::to_bf16;
  CHECK(from_bf16(to_bf16(1.0f)) == 1.0f);
  // 1 + 2^-8 lies halfway between 1 and 1 + 2^-7: ties go to the even mantissa (1).
  CHECK(from_bf16(to_bf16(1.0f + std::ldexp(1.0f, -8))) == 1.0f);
  CHECK(from_bf16(to_bf16(1.0f + 3 * std::ldexp(1.0f, -8))) == 1.0f + std::ldexp(1.0f, -6));
  CHECK(from_bf16(to_bf16(1.0f + std::ldexp(1.0f, -8) + std::ldexp(1.0f, -20))) ==
        1.0f + std::ldexp(1.0f, -7));
  CHECK(from_bf16(to_bf16(-2.5f)) == -2.5f);
  CHECK(std::isnan(from_bf16(to_bf16(std::numeric_limits<float>::quiet_NaN()))));
  CHECK(std::isinf(from_bf16(to_bf16(std::numeric_limits<float>::infinity()))));
  // The largest float rounds up to infinity, as fp32 -> bf16 conversion does.
  CHECK(std::isinf(from_bf16(to_bf16(std::numeric_limits<float>::max()))));
}

TEST_CASE("bf16 channel pairs interleave planes, zero past the last channel", "[nn][bf16]") {
  const int channels = 3;
  const Eigen::Index plane = 37;  // not a whole number of registers
  std::vector<float> src(channels * plane);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<float>(i) * 0.37f - 5.0f;
  std::vector<nn::kernels::bf16> pairs(2 * plane * 2, 0xffff);
  nn::kernels::interleave_pairs(src.data(), channels, plane, pairs.data());
  for (int q = 0; q < 2; ++q)
    for (Eigen::Index i = 0; i < plane; ++i)
      for (int k = 0; k < 2; ++k) {
        const int c = 2 * q + k;
        const float want = c < channels ? nn::kernels::round_to_bf16(src[c * plane + i]) : 0.0f;
        CHECK(nn::kernels::from_bf16(pairs[(q * plane + i) * 2 + k]) == want);
      }
}

TEST_CASE("ConvTranspose2d in bf16: rounded operands and fp32 sums, in all three products",
          "[nn][conv_transpose2d][kernels][bf16]") {
  const Shape shapes[] = {
      {3, 17, 19, 5, 2, 2, 1, 5, 3},   // odd channels: a half-empty last pair
      {2, 64, 48, 5, 2, 2, 1, 4, 4},   // DECODE's first step, fewer outputs
      {2, 128, 96, 5, 2, 2, 1, 8, 8},  // DECODE's last step (sun360), channel chunks
      {3, 16, 17, 3, 1, 1, 0, 4, 9},   // stride 1
      {2, 16, 17, 7, 2, 3, 1, 2, 19},  // long rows: several segments per phase
  };
  for (const Shape& s : shapes) {
    INFO("shape " << s.cin << "->" << s.cout << " k" << s.kernel << " s" << s.stride << " "
                  << s.height << "x" << s.width);
    check_shape(s);
  }
}

TEST_CASE("ConvTranspose2dLeakyReLU in bf16: within bf16's rounding of fp32, bias gradient fp32",
          "[nn][conv_transpose2d][kernels][bf16]") {
  Rng rng(8);
  nn::ConvTranspose2d<float> conv(64, 48, 5, 2, 2, 1, 4, 4, "up");
  conv.reset_parameters(nn::Init::pytorch, rng);
  conv.bias().value = random_of(1, 48, rng);
  nn::ConvTranspose2dLeakyReLU<float> full(conv, 0.2), half(conv, 0.2);
  half.conv().set_precision(nn::Precision::bf16);
  const auto x = random_of(5, conv.in_features(), rng);
  const auto dy = random_of(5, conv.out_features(), rng);
  nn::Tensor<float> y1, y2, dx1, dx2;
  nn::ConvTranspose2dLeakyReLU<float>::Cache c1, c2;
  full.forward(x, y1, c1);
  half.forward(x, y2, c2);
  full.backward(dy, &dx1, c1);
  half.backward(dy, &dx2, c2);
  const auto relative = [](const nn::Tensor<float>& a, const nn::Tensor<float>& b) {
    return max_error(a, b) / static_cast<double>(a.cwiseAbs().maxCoeff());
  };
  CHECK(relative(y1, y2) < 1e-2);
  CHECK(relative(dx1, dx2) < 1e-2);
  CHECK(relative(full.conv().weight().grad, half.conv().weight().grad) < 1e-2);
  // The LeakyReLU's sign comes from each one's own output, which bf16 may flip near 0: the
  // bias gradients (sums of the masked fp32 gradient) agree to the few entries that flipped.
  CHECK(relative(full.conv().bias().grad, half.conv().bias().grad) < 1e-2);
}

TEST_CASE("bf16 precision is refused for double layers and reported by the layer",
          "[nn][conv_transpose2d][bf16]") {
  nn::ConvTranspose2d<double> d(16, 16, 5, 2, 2, 1, 4, 4, "up");
  CHECK_THROWS_WITH(d.set_precision(nn::Precision::bf16),
                    Catch::Contains("up.weight: bf16 precision needs float layers"));
  nn::ConvTranspose2d<float> f(16, 16, 5, 2, 2, 1, 4, 4, "up");
  f.set_precision(nn::Precision::bf16);
  CHECK(f.precision() == nn::Precision::bf16);
  CHECK(std::string(nn::to_string(f.precision())) == "bf16");
}

}  // namespace transposed_conv_bf16_test
