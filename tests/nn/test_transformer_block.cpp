#include <catch2/catch.hpp>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/transformer_block.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

static_assert(nn::ConstForwardLayer<nn::TransformerBlock<float>>);

namespace {
// A block whose norms and biases are not at their initial 1 and 0, so that their use shows.
nn::TransformerBlock<double> random_block(int embed, int heads, int ratio, Rng& rng) {
  nn::TransformerBlock<double> block(embed, heads, ratio, "enc.blocks.0");
  block.reset_parameters(nn::Init::pytorch, rng);
  for (auto* p : block.parameters())
    if (p->value.rows() == 1) p->value += random_tensor(1, p->value.cols(), rng, -0.3, 0.3);
  return block;
}
}  // namespace

TEST_CASE("TransformerBlock by hand: names, lengths, residual, errors", "[nn][transformer_block]") {
  Rng rng(81);
  auto block = random_block(8, 2, 2, rng);
  const auto params = block.parameters();
  REQUIRE(params.size() == 12);
  CHECK(params[0]->name == "enc.blocks.0.norm1.weight");
  CHECK(params[2]->name == "enc.blocks.0.attn.in_proj_weight");
  CHECK(params[8]->name == "enc.blocks.0.mlp.fc1.weight");
  CHECK(params[10]->name == "enc.blocks.0.mlp.fc2.weight");
  CHECK(params[8]->value.rows() == 16);
  for (const Eigen::Index L : {1, 3, 7}) {  // one block serves any length
    const auto x = random_tensor(2, L * 8, rng);
    nn::Tensor<double> y;
    nn::TransformerBlock<double>::Cache cache;
    block.forward(x, y, cache);
    REQUIRE(y.cols() == L * 8);
    REQUIRE(cache.attention().cols() == L * L);
    CHECK(cache.attention().row(0).segment(0, L).sum() == Approx(1.0));
  }
  SECTION("zero attention output and MLP leave the input unchanged (the residuals)") {
    block.attn().out_proj_weight().value.setZero();
    block.attn().out_proj_bias().value.setZero();
    block.fc2().weight().value.setZero();
    block.fc2().bias().value.setZero();
    const auto x = random_tensor(2, 4 * 8, rng);
    nn::Tensor<double> y;
    block.forward(x, y);
    CHECK((y - x).cwiseAbs().maxCoeff() == 0);
  }
  SECTION("bad shapes name the block") {
    nn::Tensor<double> y;
    CHECK_THROWS_WITH(
        block.forward(nn::Tensor<double>::Ones(2, 12), y),
        Catch::Contains("enc.blocks.0: input is 2x12, expected rows of L tokens of 8"));
    nn::TransformerBlock<double>::Cache cache;
    block.forward(nn::Tensor<double>::Ones(2, 16), y, cache);
    nn::Tensor<double> dx;
    CHECK_THROWS_WITH(block.backward(nn::Tensor<double>::Ones(2, 24), &dx, cache),
                      Catch::Contains("enc.blocks.0: output gradient is 2x24, expected 2x16"));
  }
}

TEST_CASE("TransformerBlock gradients match finite differences",
          "[nn][transformer_block][gradcheck]") {
  Rng rng(82);
  auto block = random_block(8, 2, 2, rng);
  const Eigen::Index L = 5;
  auto x = random_tensor(3, L * 8, rng, -1.5, 1.5);
  const auto r = random_tensor(3, L * 8, rng);
  nn::Tensor<double> y, dx;
  nn::TransformerBlock<double>::Cache cache;
  block.forward(x, y, cache);
  block.backward(r, &dx, cache);
  const auto loss = [&] {
    nn::Tensor<double> out;
    block.forward(x, out);
    return weighted_sum(out, r);
  };
  CHECK(gradient_error(x, dx, loss) < 1e-7);
  for (auto* p : block.parameters()) {
    INFO(p->name);
    CHECK(gradient_error(p->value, p->grad, loss) < 1e-7);
  }
  // A null dx still accumulates the parameters' gradients.
  const nn::Tensor<double> g = block.fc1().weight().grad;
  block.backward(r, nullptr, cache);
  CHECK((block.fc1().weight().grad - 2 * g).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("TransformerBlock matches PyTorch", "[nn][transformer_block][pytorch]") {
  for (const auto& [file, embed, heads, ratio] :
       {std::tuple{"nn/transformer_block_small.lkfx", 8, 2, 2},
        std::tuple{"nn/transformer_block_32.lkfx", 32, 4, 4}}) {
    INFO(file);
    const Fixture f(fixture_path(file));
    nn::TransformerBlock<float> block(embed, heads, ratio, "b");
    for (auto* p : block.parameters()) {
      const std::string key = p->name.substr(2);
      p->value = p->value.rows() == 1 ? f[key].as_row<float>() : f[key].as_batch<float>();
    }
    nn::Tensor<float> y, dx;
    nn::TransformerBlock<float>::Cache cache;
    block.forward(f["x"].as_batch<float>(), y, cache);
    block.backward(f["dy"].as_batch<float>(), &dx, cache);
    CHECK(max_relative_error(y, f["y"].as_batch<float>()) <= 1e-5);
    CHECK(max_relative_error(cache.attention(), f["attention"].as_batch<float>()) <= 1e-5);
    CHECK(max_relative_error(dx, f["dx"].as_batch<float>()) <= 1e-5);
    for (auto* p : block.parameters()) {
      std::string key = "d";  // appended: GCC 12 -O3 warns falsely on "d" + string
      key += p->name.substr(2);
      const auto expect = p->grad.rows() == 1 ? f[key].as_row<float>() : f[key].as_batch<float>();
      const double e = max_relative_error(p->grad, expect);
      INFO(p->name << " gradient max relative error vs PyTorch " << e);
      CHECK(e <= 1e-5);
    }
  }
}
