// The U-Net generator and the PatchGAN discriminator: shapes, gradients against finite
// differences (dropout masks replayed), refused shapes.
#include <catch2/catch.hpp>
#include <lookaround/refine/patch_discriminator.hpp>
#include <lookaround/refine/unet_generator.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace {
// Small enough for central differences, deep enough for every block kind: 8x8 halves three
// times (an innermost block without norm, a normed one, the outermost).
refine::UNetOptions small_unet() {
  refine::UNetOptions o;
  o.in_channels = 2;
  o.out_channels = 3;
  o.height = 8;
  o.width = 16;
  o.depth = 3;
  o.filters = 3;
  o.dropout_blocks = 1;
  o.seed = 4;
  return o;
}
}  // namespace

TEST_CASE("UNetGenerator: output shape, Tanh range, dropout only in training", "[refine][unet]") {
  refine::UNetGenerator<double> g(small_unet());
  CHECK(g.in_features() == 2 * 8 * 16);
  CHECK(g.out_features() == 3 * 8 * 16);
  CHECK(g.channels(0) == 3);
  CHECK(g.channels(2) == 12);
  CHECK(g.has_dropout(1));
  CHECK_FALSE(g.has_dropout(2));  // the innermost, as pix2pix
  CHECK_FALSE(g.has_dropout(0));
  Rng rng(1);
  const auto x = random_tensor(2, g.in_features(), rng, -3.0, 3.0);
  nn::Tensor<double> y1, y2, y3;
  g.set_training(false);
  g.forward(x, y1);
  g.forward(x, y2);
  CHECK(y1 == y2);
  CHECK(y1.cwiseAbs().maxCoeff() < 1.0);
  g.set_training(true);
  g.forward(x, y3);
  CHECK(y3 != y1);
}

TEST_CASE("UNetGenerator gradients match finite differences", "[refine][unet][gradcheck]") {
  for (bool training : {false, true}) {
    INFO("training " << training);
    refine::UNetGenerator<double> g(small_unet());
    g.set_training(training);
    Rng rng(2);
    // Larger weights than pix2pix's N(0, 0.02) so every path carries a gradient well above
    // the differences' noise.
    for (auto* p : g.parameters())
      p->value += random_tensor(p->value.rows(), p->value.cols(), rng, -0.3, 0.3);
    auto x = random_tensor(2, g.in_features(), rng);
    const auto r = random_tensor(2, g.out_features(), rng);
    nn::Tensor<double> y, dx;
    refine::UNetGenerator<double>::Cache cache;
    g.reseed_dropout(9);
    g.forward(x, y, cache);
    g.backward(r, &dx, cache);
    const auto loss = [&] {
      nn::Tensor<double> out;
      g.reseed_dropout(9);
      g.forward(x, out);
      return weighted_sum(out, r);
    };
    CHECK(gradient_error(x, dx, loss) < 1e-5);
    for (auto* p : g.parameters()) {
      INFO(p->name);
      if (p->frozen) {
        CHECK(p->grad.isZero());
        continue;
      }
      CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 40) < 1e-5);
    }
  }
}

TEST_CASE("PatchDiscriminator: patch grid and gradients", "[refine][patch][gradcheck]") {
  refine::PatchOptions o;
  o.in_channels = 4;
  o.height = 16;
  o.width = 24;
  o.layers = 2;
  o.filters = 3;
  o.seed = 5;
  refine::PatchDiscriminator<double> d(o);
  // 16x24 -> 8x12 -> 4x6 -> (stride 1, k4, p1) 3x5 -> 2x4.
  CHECK(d.out_height() == 2);
  CHECK(d.out_width() == 4);
  CHECK(d.out_features() == 8);
  Rng rng(3);
  for (auto* p : d.parameters())
    p->value += random_tensor(p->value.rows(), p->value.cols(), rng, -0.3, 0.3);
  auto x = random_tensor(3, d.in_features(), rng);
  const auto r = random_tensor(3, d.out_features(), rng);
  nn::Tensor<double> y, dx;
  refine::PatchDiscriminator<double>::Cache cache;
  d.forward(x, y, cache);
  REQUIRE(y.rows() == 3);
  REQUIRE(y.cols() == 8);
  d.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    d.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss) < 1e-5);
  for (auto* p : d.parameters()) {
    INFO(p->name);
    if (p->frozen) {  // a bias before a norm: no gradient, none kept
      CHECK(p->grad.isZero());
      continue;
    }
    CHECK(gradient_error(p->value, p->grad, loss, 1e-6, 40) < 1e-5);
  }
}

TEST_CASE("The refiner's networks refuse shapes they cannot take", "[refine]") {
  auto o = small_unet();
  o.height = 12;  // 12 does not halve three times
  CHECK_THROWS_WITH(refine::UNetGenerator<float>(o),
                    Catch::Contains("a 12x16 image does not halve 3 times (needs multiples of 8)"));
  o = small_unet();
  o.depth = 1;
  CHECK_THROWS_AS(refine::UNetGenerator<float>(o), std::invalid_argument);
  refine::UNetGenerator<float> g(small_unet());
  nn::Tensor<float> y;
  CHECK_THROWS_WITH(g.forward(nn::Tensor<float>::Zero(1, 10), y),
                    Catch::Contains("UNetGenerator: input has 10 features, expected 256 (2x8x16)"));
  refine::UNetGenerator<float>::Cache empty;
  CHECK_THROWS_WITH(g.backward(nn::Tensor<float>::Zero(1, 384), nullptr, empty),
                    Catch::Contains("backward without a training forward"));
  refine::PatchOptions p;
  p.height = 8;
  p.width = 8;
  p.layers = 3;  // 8 -> 4 -> 2 -> 1, then stride 1 leaves nothing
  CHECK_THROWS_WITH(refine::PatchDiscriminator<float>(p),
                    Catch::Contains("a 8x8 input is too small for 3 layers"));
}
