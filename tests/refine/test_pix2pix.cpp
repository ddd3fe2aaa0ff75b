// The pix2pix loss against PyTorch and by hand, a training run that learns a mapping, the
// viewgrid canvas and the sharpness measure.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/refine/canvas.hpp>
#include <lookaround/refine/pix2pix.hpp>
#include <lookaround/refine/sharpness.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("pix2pix loss pieces by hand and against PyTorch", "[refine][loss][pytorch]") {
  nn::Tensor<double> z(1, 2), g;
  z << 0.0, 2.0;
  // BCE(0, 1) = log 2; BCE(2, 1) = log(1 + e^-2).
  CHECK(refine::bce_with_logits(z, 1.0, &g) ==
        Approx((std::log(2.0) + std::log1p(std::exp(-2.0))) / 2));
  CHECK(g(0, 0) == Approx((0.5 - 1.0) / 2));
  CHECK(refine::bce_with_logits(z, 0.0) ==
        Approx((std::log(2.0) + 2 + std::log1p(std::exp(-2.0))) / 2));
  nn::Tensor<double> big(1, 1);
  big << 800.0;  // stable: no overflow in exp
  CHECK(refine::bce_with_logits(big, 0.0) == Approx(800.0));
  nn::Tensor<double> p(1, 3), t(1, 3), gl;
  p << 1.0, -2.0, 0.5;
  t << 0.0, 1.0, 0.5;
  CHECK(refine::l1_loss(p, t, &gl) == Approx(4.0 / 3));
  CHECK(gl(0, 0) == Approx(1.0 / 3));
  CHECK(gl(0, 1) == Approx(-1.0 / 3));
  CHECK(gl(0, 2) == 0.0);
  CHECK_THROWS_WITH(refine::l1_loss(p, nn::Tensor<double>(nn::Tensor<double>::Zero(1, 2))),
                    Catch::Contains("l1_loss: prediction is 1x3, target 1x2"));
  CHECK_THROWS_WITH(refine::bce_with_logits(z, 2.0), Catch::Contains("label 2"));
  big << std::nan("");
  CHECK_THROWS_WITH(refine::bce_with_logits(big, 1.0), Catch::Contains("non-finite logit"));

  const Fixture f(fixture_path("nn/pix2pix_loss.lkfx"));
  const auto logits = f["logits"].as_batch<float>();
  nn::Tensor<float> grad;
  CHECK(refine::bce_with_logits(logits, 1.0, &grad) ==
        Approx(f["bce_real"].as_row<float>()(0, 0)).epsilon(1e-5));
  CHECK(close(grad, f["dbce_real"].as_batch<float>()));
  CHECK(refine::bce_with_logits(logits, 0.0, &grad) ==
        Approx(f["bce_fake"].as_row<float>()(0, 0)).epsilon(1e-5));
  CHECK(close(grad, f["dbce_fake"].as_batch<float>()));
  CHECK(refine::l1_loss(f["pred"].as_batch<float>(), f["target"].as_batch<float>(), &grad) ==
        Approx(f["l1"].as_row<float>()(0, 0)).epsilon(1e-5));
  CHECK(close(grad, f["dl1"].as_batch<float>()));
}

namespace {
refine::Pix2PixOptions tiny() {
  refine::Pix2PixOptions o;
  o.channels = 1;
  o.height = 16;
  o.width = 16;
  o.generator_depth = 3;
  o.generator_filters = 8;
  o.discriminator_layers = 2;
  o.discriminator_filters = 4;
  o.batch = 1;  // as pix2pix
  o.seed = 11;
  return o;
}
// Smooth random images (a few sinusoids) in [-0.8, 0.8].
nn::Tensor<float> images(int n, Rng& rng) {
  nn::Tensor<float> out(n, 256);
  for (int b = 0; b < n; ++b) {
    const double fx = uniform(rng, 0.2, 1.0), fy = uniform(rng, 0.2, 1.0),
                 ph = uniform(rng, 0, 6.28);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        out(b, y * 16 + x) = static_cast<float>(0.8 * std::sin(fx * x + fy * y + ph));
  }
  return out;
}
}  // namespace

TEST_CASE("Pix2Pix learns a mapping: L1 on unseen images falls", "[refine][pix2pix][training]") {
  Rng rng(12);
  // The mapping: target = 1 - 2 |input|, a fold no single weight gives.
  const auto flip = [](const nn::Tensor<float>& in) {
    return nn::Tensor<float>((1.0f - 2.0f * in.array().abs()).matrix());
  };
  const auto train_x = images(48, rng), test_x = images(16, rng);
  const auto train_y = flip(train_x), test_y = flip(test_x);
  refine::Pix2Pix<float> model(tiny());
  const double before = refine::l1_loss(model.refine(test_x), test_y);
  refine::Pix2PixLosses last;
  for (int e = 0; e < 60; ++e) last = model.epoch(train_x, train_y);
  const double after = refine::l1_loss(model.refine(test_x), test_y);
  INFO("L1 before " << before << ", after " << after << ", last epoch D " << last.d << " G "
                    << last.g_gan);
  CHECK(after < 0.5 * before);
  CHECK(std::isfinite(last.d));
  CHECK(std::isfinite(last.g_gan));
  // The same seed trains to the same weights.
  refine::Pix2Pix<float> one(tiny()), two(tiny());
  one.epoch(train_x, train_y);
  two.epoch(train_x, train_y);
  CHECK(one.refine(test_x) == two.refine(test_x));
}

TEST_CASE("Pix2Pix refuses bad batches", "[refine][pix2pix]") {
  refine::Pix2Pix<float> model(tiny());
  CHECK_THROWS_WITH(
      model.step(nn::Tensor<float>::Zero(2, 255), nn::Tensor<float>::Zero(2, 256)),
      Catch::Contains("Pix2Pix input: input has 255 features, expected 256 (1x16x16)"));
  CHECK_THROWS_WITH(model.step(nn::Tensor<float>::Zero(2, 256), nn::Tensor<float>::Zero(3, 256)),
                    Catch::Contains("2 inputs but 3 targets"));
  nn::Tensor<float> bad = nn::Tensor<float>::Zero(1, 256);
  bad(0, 7) = std::nanf("");
  CHECK_THROWS_WITH(model.refine(bad), Catch::Contains("non-finite input"));
  auto o = tiny();
  o.batch = 0;
  CHECK_THROWS_WITH(refine::Pix2Pix<float>(o), Catch::Contains("batch must be >= 1"));
}

TEST_CASE("Viewgrid canvas: layout, round trip, depth", "[refine][canvas]") {
  using G = Geometry<2, 3, 8, 8, 2>;
  ViewgridBatch<G, std::uint8_t> v(2);
  Rng rng(13);
  for (std::size_t k = 0; k < 2 * G::grid_size; ++k)
    v.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  const auto c = refine::to_canvas<float>(v);
  REQUIRE(c.rows() == 2);
  REQUIRE(c.cols() == 2 * 16 * 24);
  // The top-left pixel is the highest elevation's first view; channel 1 starts a plane later.
  CHECK(c(1, 0) == Approx(v(1, 1, 0, 0, 0, 0) / 127.5 - 1));
  CHECK(c(0, 384 + 8 * 24 + 9) == Approx(v(0, 0, 1, 1, 0, 1) / 127.5 - 1));
  CHECK(refine::from_canvas<G>(c).storage() == v.storage());
  CHECK_THROWS_WITH(refine::from_canvas<G>(nn::Tensor<float>(nn::Tensor<float>::Zero(1, 5))),
                    Catch::Contains("from_canvas: rows of 5 values"));
  CHECK(refine::canvas_depth<sun360>() == 5);
  CHECK(refine::canvas_depth<G>() == 3);  // 16 x 24: 24 halves three times
}

TEST_CASE("Sharpness: 1 for the truth, below 1 for a blurred copy", "[refine][sharpness]") {
  using G = Geometry<1, 2, 8, 8, 1>;
  ViewgridBatch<G, std::uint8_t> truth(1), blurred(1), flat(1, 100);
  for (int a = 0; a < 2; ++a)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        truth(0, 0, a, 0, y, x) = ((x + y) % 2) ? 200 : 40;  // a checkerboard
        blurred(0, 0, a, 0, y, x) = ((x + y) % 2) ? 140 : 100;
      }
  CHECK(refine::sharpness(truth, truth, 0) == Approx(1.0));
  CHECK(refine::sharpness(blurred, truth, 0) == Approx(40.0 / 160.0));
  CHECK(refine::sharpness(flat, truth, 0) == 0.0);
  CHECK_THROWS_WITH(refine::sharpness(truth, flat, 0), Catch::Contains("truth is flat"));
  CHECK(refine::viewgrid_mse(truth, truth, 0) == 0.0);
  CHECK(refine::viewgrid_mse(flat, blurred, 0) == Approx((40.0 * 40 / 2) / 255 / 255));
}
