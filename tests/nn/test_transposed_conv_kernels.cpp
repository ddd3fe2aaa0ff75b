// The direct ConvTranspose2d kernels (kernels/transposed_conv.hpp) against the plain lowered
// path (im2col + GEMM, kernels/lowered_conv.hpp) on odd shapes, against finite differences,
// and for any thread count.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <catch2/catch.hpp>
#include <lookaround/nn/chain.hpp>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <lookaround/nn/conv_transpose2d_leaky_relu.hpp>
#include <lookaround/nn/kernels/lowered_conv.hpp>
#include <lookaround/nn/kernels/tap_conv.hpp>
#include <lookaround/nn/kernels/tap_conv_bf16.hpp>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/leaky_relu.hpp>
#include <support/gradcheck.hpp>
#include <support/thread_pass.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace transposed_conv_kernels_test {

struct Shape {
  int batch, cin, cout, kernel, stride, padding, output_padding, height, width;
};

template <class S>
nn::Tensor<S> random_of(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  return random_tensor(rows, cols, rng).template cast<S>();
}

template <class S>
double max_error(const nn::Tensor<S>& a, const nn::Tensor<S>& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

// The layer (which takes the direct kernels at these shapes) against LoweredConv run directly.
template <class S>
void check_against_lowered(const Shape& c, double tol) {
  Rng rng(21);
  nn::ConvTranspose2d<S> layer(c.cin, c.cout, c.kernel, c.stride, c.padding, c.output_padding,
                               c.height, c.width, "d");
  REQUIRE(nn::kernels::DirectTransposedConv<S>::suitable(layer.geometry(), c.cin));
  layer.reset_parameters(nn::Init::pytorch, rng);
  layer.bias().value = random_of<S>(1, c.cout, rng);
  const auto x = random_of<S>(c.batch, layer.in_features(), rng);
  const auto dy = random_of<S>(c.batch, layer.out_features(), rng);
  const nn::kernels::LoweredConv<S> lowered(layer.geometry(), c.cin);
  const S* w = layer.weight().value.data();

  nn::Tensor<S> y_ref(c.batch, layer.out_features()), dx_ref(c.batch, layer.in_features());
  nn::Tensor<S> dw_ref = nn::Tensor<S>::Zero(c.cin, layer.weight().value.cols());
  lowered.grid_side(x.data(), c.batch, w, layer.bias().value.data(), y_ref.data());
  lowered.image_side(dy.data(), c.batch, w, dx_ref.data(), nullptr, x.data(), dw_ref.data());

  nn::Tensor<S> y, dx;
  typename nn::ConvTranspose2d<S>::Cache cache;
  layer.forward(x, y, cache);
  layer.backward(dy, &dx, cache);
  CHECK(max_error(y, y_ref) < tol);
  CHECK(max_error(dx, dx_ref) < tol);
  CHECK(max_error(layer.weight().grad, dw_ref) < tol * c.batch);
}

// The fused layer against ConvTranspose2d -> LeakyReLU as a Chain with the same parameters.
template <class S>
void check_fused_against_chain(const Shape& c, double slope, double tol) {
  Rng rng(31);
  nn::ConvTranspose2d<S> conv(c.cin, c.cout, c.kernel, c.stride, c.padding, c.output_padding,
                              c.height, c.width, "d");
  conv.reset_parameters(nn::Init::pytorch, rng);
  conv.bias().value = random_of<S>(1, c.cout, rng);
  nn::ConvTranspose2dLeakyReLU<S> fused(conv, slope);
  nn::Chain<nn::ConvTranspose2d<S>, nn::LeakyReLU<S>> chain(conv, nn::LeakyReLU<S>(slope));
  const auto x = random_of<S>(c.batch, conv.in_features(), rng);
  const auto dy = random_of<S>(c.batch, conv.out_features(), rng);
  nn::Tensor<S> y1, y2, dx1, dx2, y_infer;
  typename nn::ConvTranspose2dLeakyReLU<S>::Cache c1;
  typename nn::Chain<nn::ConvTranspose2d<S>, nn::LeakyReLU<S>>::Cache c2;
  fused.forward(x, y1, c1);
  chain.forward(x, y2, c2);
  fused.forward(x, y_infer);
  fused.backward(dy, &dx1, c1);
  chain.backward(dy, &dx2, c2);
  CHECK(max_error(y1, y2) < tol);
  CHECK(y_infer == y1);
  CHECK(max_error(dx1, dx2) < tol);
  CHECK(max_error(fused.conv().weight().grad, chain.template layer<0>().weight().grad) <
        tol * c.batch);
  CHECK(max_error(fused.conv().bias().grad, chain.template layer<0>().bias().grad) <
        tol * c.batch * 100);
  fused.conv().weight().frozen = true;
  fused.conv().bias().frozen = true;
  const nn::Tensor<S> w = fused.conv().weight().grad, b = fused.conv().bias().grad;
  fused.backward(dy, nullptr, c1);
  CHECK(fused.conv().weight().grad == w);
  CHECK(fused.conv().bias().grad == b);
}

}  // namespace transposed_conv_kernels_test

using namespace transposed_conv_kernels_test;

TEST_CASE("ConvTranspose2d direct kernels match the lowered path on odd shapes",
          "[nn][conv_transpose2d][kernels]") {
  const Shape shapes[] = {
      {3, 17, 19, 5, 2, 2, 1, 5, 3},   // the published form, odd sizes and channels
      {11, 16, 20, 3, 2, 0, 0, 3, 7},  // more samples than backward items
      {2, 20, 16, 4, 2, 1, 1, 6, 5},   // even kernel
      {2, 16, 16, 2, 2, 0, 1, 3, 3},   // output_padding rows and columns only the bias reaches
      {2, 16, 17, 7, 2, 3, 1, 2, 19},  // long rows: several segments per phase
      {3, 16, 17, 3, 1, 1, 0, 4, 9},   // stride 1
      {2, 18, 16, 7, 1, 3, 0, 5, 12},  // stride 1, 7x7
      {2, 16, 16, 3, 1, 4, 0, 9, 10},  // padding beyond the kernel
      {1, 33, 40, 5, 2, 2, 1, 1, 1},   // a single input pixel, channels over one block
      {2, 16, 20, 5, 2, 2, 1, 4, 4},   // DECODE's first: two rows per register block
      {3, 40, 17, 5, 2, 2, 1, 2, 3},   // two rows per block, input channels in two chunks
      {2, 16, 17, 3, 1, 1, 0, 4, 2},   // stride 1, two rows per block
  };
  for (const Shape& s : shapes) {
    INFO("shape " << s.cin << "->" << s.cout << " k" << s.kernel << " s" << s.stride << " p"
                  << s.padding << " op" << s.output_padding << " " << s.height << "x" << s.width);
    check_against_lowered<float>(s, 1e-4);
    check_against_lowered<double>(s, 1e-12);
  }
}

TEST_CASE("ConvTranspose2d direct kernels: gradients match finite differences",
          "[nn][conv_transpose2d][kernels][gradcheck]") {
  // Double registers hold 8 lanes, so 8+ channels take the direct kernels.
  const Shape shapes[] = {{3, 8, 9, 5, 2, 2, 1, 4, 3}, {2, 9, 8, 3, 1, 1, 0, 3, 10}};
  for (const Shape& c : shapes) {
    Rng rng(12);
    nn::ConvTranspose2d<double> layer(c.cin, c.cout, c.kernel, c.stride, c.padding,
                                      c.output_padding, c.height, c.width, "d");
    REQUIRE(nn::kernels::DirectTransposedConv<double>::suitable(layer.geometry(), c.cin));
    layer.reset_parameters(nn::Init::pytorch, rng);
    for (double e : layer_gradient_errors(layer, c.batch, rng)) CHECK(e < 1e-6);
  }
}

TEST_CASE("ConvTranspose2d direct kernels: bit-identical for any thread count",
          "[nn][conv_transpose2d][kernels]") {
  Rng rng(6);
  nn::ConvTranspose2d<float> layer(32, 24, 5, 2, 2, 1, 5, 6, "d");
  layer.reset_parameters(nn::Init::pytorch, rng);
  const auto x = random_of<float>(11, layer.in_features(), rng);
  const auto r = random_of<float>(11, layer.out_features(), rng);
  nn::ConvTranspose2d<float>::Cache cache;
  const auto one = testing::pass_on_threads(layer, x, r, 1, cache);
  const auto two = testing::pass_on_threads(layer, x, r, 2, cache);
  CHECK(one.y == two.y);
  CHECK(one.dx == two.dx);
  CHECK(one.dw == two.dw);
  layer.weight().frozen = true;
  nn::Tensor<float> dx3;
  layer.backward(r, &dx3, cache);  // input gradient only
  CHECK(dx3 == one.dx);
  CHECK(one.dw == layer.weight().grad);
}

TEST_CASE("ConvTranspose2dLeakyReLU equals ConvTranspose2d then LeakyReLU",
          "[nn][conv_transpose2d][kernels]") {
  static_assert(nn::ConstForwardLayer<nn::ConvTranspose2dLeakyReLU<float>>);
  const Shape direct{3, 17, 19, 5, 2, 2, 1, 5, 3}, lowered{2, 3, 2, 5, 2, 2, 1, 4, 3};
  check_fused_against_chain<float>(direct, 0.2, 1e-4);
  check_fused_against_chain<double>(direct, 0.8, 1e-12);
  check_fused_against_chain<double>(lowered, 0.2, 1e-12);
  CHECK_THROWS_WITH(nn::ConvTranspose2dLeakyReLU<float>(
                        nn::ConvTranspose2d<float>(2, 2, 3, 2, 1, 1, 4, 4, "up"), 0.0),
                    Catch::Contains("up.weight: a fused LeakyReLU needs a positive finite slope"));
}

// Two rows per register block change which outputs share a block, not any output's sum: the
// same bits as one row per block, with and without the input-channel chunks' partial sums.
TEST_CASE("Tap passes: two rows per register block give one row's bits",
          "[nn][conv_transpose2d][kernels]") {
  namespace k = nn::kernels;
  for (const int in_c : {16, 48}) {  // 48 x 9 taps: the packed weights span two chunks
    for (const int step : {1, 2}) {
      INFO("in_c " << in_c << " step " << step);
      k::TapPass p;
      p.rows = 4;
      p.cols = 3;
      p.step = step;
      p.set_segments();
      REQUIRE(p.tile_rows == 2);
      const int wp = (p.wide - 1) * step + 3, hp = (p.rows - 1) * step + 3;
      for (int ki = 0; ki < 3; ++ki)
        for (int kj = 0; kj < 3; ++kj) {
          p.offsets.push_back(ki * wp + kj);
          p.weight_tap.push_back(ki * 3 + kj);
        }
      const k::TapShape<float> shape{in_c,   hp,    wp, 20, k::TapShape<float>::pad_channels(20),
                                     p.rows, p.cols};
      Rng rng(3);
      const auto xp = random_of<float>(1, shape.padded_size(), rng);
      const auto w = random_of<float>(in_c * 9, 20, rng);
      std::vector<float> packed(std::size_t(in_c) * 9 * shape.out_c_pad), bias(shape.out_c_pad);
      shape.pack(
          p, [&](int c, int o, int t) { return w(c * 9 + t, o); }, packed.data());
      for (int o = 0; o < 20; ++o) bias[o] = 0.01f * float(o);
      k::TapPass one = p;
      one.tile_rows = 1;
      std::vector<float> y2(20 * p.rows * p.cols), y1(y2.size());
      shape.run(p, xp.data(), packed.data(), bias.data(), y2.data(), 0.5f);
      shape.run(one, xp.data(), packed.data(), bias.data(), y1.data(), 0.5f);
      CHECK(y2 == y1);
      // The reference sum in the kernels' order (input channel, then tap, from the bias).
      double worst = 0;
      for (int o = 0; o < 20; ++o)
        for (int a = 0; a < p.rows; ++a)
          for (int b = 0; b < p.cols; ++b) {
            double v = bias[o];
            for (int c = 0; c < in_c; ++c)
              for (int t = 0; t < 9; ++t)
                v += double(w(c * 9 + t, o)) *
                     xp(0, c * shape.plane() + a * step * wp + b * step + p.offsets[t]);
            v = v > 0 ? v : 0.5 * v;
            worst = std::max(worst, std::abs(v - y2[(o * p.rows + a) * p.cols + b]));
          }
      CHECK(worst < 1e-4);
#if LOOKAROUND_BF16_KERNELS
      if (nn::bf16_hardware()) {
        const k::TapShapeBf16 bf(shape);
        std::vector<k::bf16> pairs(bf.padded_size()), packed_bf(bf.packed_size(p));
        k::interleave_pairs(xp.data(), in_c, shape.plane(), pairs.data());
        bf.pack(
            p, [&](int c, int o, int t) { return w(c * 9 + t, o); }, packed_bf.data());
        bf.run(p, pairs.data(), packed_bf.data(), bias.data(), y2.data(), 0.5f);
        bf.run(one, pairs.data(), packed_bf.data(), bias.data(), y1.data(), 0.5f);
        CHECK(y2 == y1);
      }
#endif
    }
  }
}
