#include <catch2/catch.hpp>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/patch_embedding.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

static_assert(nn::ConstForwardLayer<nn::PatchEmbedding<float>>);

TEST_CASE("PatchEmbedding by hand: token layout, names, errors", "[nn][patch_embedding]") {
  // 2 channels of 4x6 cut into 2x2 patches: 2 x 3 tokens of 3 features.
  nn::PatchEmbedding<double> pe(2, 4, 6, 2, 3, "enc.patch_embed");
  CHECK(pe.tokens() == 6);
  CHECK(pe.out_features() == 18);
  REQUIRE(pe.parameters().size() == 2);
  CHECK(pe.parameters()[0]->name == "enc.patch_embed.proj.weight");
  CHECK(pe.parameters()[1]->name == "enc.patch_embed.proj.bias");
  CHECK(pe.weight().value.rows() == 3);
  CHECK(pe.weight().value.cols() == 8);
  // Feature f picks pixel f of the patch (channel, row, column order); the bias adds f.
  pe.weight().value.setZero();
  for (int f = 0; f < 3; ++f) pe.weight().value(f, f == 2 ? 5 : f) = 1;  // 5: channel 1, (0, 1)
  pe.bias().value << 0, 10, 20;
  nn::Tensor<double> x(1, 48), y;
  for (int k = 0; k < 48; ++k) x(0, k) = k;  // value = (c * 4 + row) * 6 + col
  pe.forward(x, y);
  REQUIRE(y.cols() == 18);
  for (int pr = 0; pr < 2; ++pr)
    for (int pc = 0; pc < 3; ++pc) {
      const int t = pr * 3 + pc, r0 = 2 * pr, c0 = 2 * pc;
      CHECK(y(0, t * 3 + 0) == r0 * 6 + c0);                 // channel 0, (0, 0)
      CHECK(y(0, t * 3 + 1) == r0 * 6 + c0 + 1 + 10);        // channel 0, (0, 1)
      CHECK(y(0, t * 3 + 2) == (4 + r0) * 6 + c0 + 1 + 20);  // channel 1, (0, 1)
    }
  CHECK_THROWS_WITH(pe.forward(nn::Tensor<double>::Ones(2, 47), y),
                    Catch::Contains("enc.patch_embed: input has 47 features, expected 48 (2x4x6)"));
  nn::PatchEmbedding<double>::Cache cache;
  pe.forward(x, y, cache);
  nn::Tensor<double> dx;
  CHECK_THROWS_WITH(pe.backward(nn::Tensor<double>::Ones(1, 17), &dx, cache),
                    Catch::Contains("enc.patch_embed: output gradient is 1x17, expected 1x18"));
  CHECK(pe.weight().grad.isZero());
  CHECK_THROWS_WITH(nn::PatchEmbedding<double>(1, 8, 8, 3, 4, "bad"),
                    Catch::Contains("bad: patch 3 must divide"));
}

TEST_CASE("PatchEmbedding gradients match finite differences", "[nn][patch_embedding][gradcheck]") {
  Rng rng(71);
  nn::PatchEmbedding<double> pe(3, 8, 8, 4, 5);
  pe.reset_parameters(nn::Init::pytorch, rng);
  const auto errors = layer_gradient_errors(pe, 3, rng);
  CHECK(errors[0] < 1e-8);
  CHECK(errors[1] < 1e-8);
  CHECK(errors[2] < 1e-8);
}

TEST_CASE("PatchEmbedding matches PyTorch", "[nn][patch_embedding][pytorch]") {
  struct Case {
    const char* file;
    int channels, size, patch, embed;
  };
  for (const Case& k : {Case{"nn/patch_embedding_small.lkfx", 2, 8, 4, 6},
                        Case{"nn/patch_embedding_view32.lkfx", 3, 32, 16, 32}}) {
    INFO(k.file);
    const Fixture f(fixture_path(k.file));
    nn::PatchEmbedding<float> pe(k.channels, k.size, k.size, k.patch, k.embed);
    pe.weight().value = f["proj.weight"].as_batch<float>();
    pe.bias().value = f["proj.bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::PatchEmbedding<float>::Cache cache;
    pe.forward(f["x"].as_batch<float>(), y, cache);
    pe.backward(f["dy"].as_batch<float>(), &dx, cache);
    const double errors[] = {
        max_relative_error(y, f["y"].as_batch<float>()),
        max_relative_error(dx, f["dx"].as_batch<float>()),
        max_relative_error(pe.weight().grad, f["dproj.weight"].as_batch<float>()),
        max_relative_error(pe.bias().grad, f["dproj.bias"].as_row<float>())};
    INFO("PatchEmbedding max relative error vs PyTorch: y "
         << errors[0] << ", dx " << errors[1] << ", dweight " << errors[2] << ", dbias "
         << errors[3]);
    for (double e : errors) CHECK(e <= 1e-5);
  }
}
