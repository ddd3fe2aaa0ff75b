#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/multi_head_attention.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

static_assert(nn::ConstForwardLayer<nn::MultiHeadAttention<float>>);

namespace {
nn::MultiHeadAttention<double> random_attention(int embed, int heads, Rng& rng) {
  nn::MultiHeadAttention<double> mha(embed, heads, "enc.attn");
  mha.reset_parameters(rng);
  mha.in_proj_bias().value = random_tensor(1, 3 * embed, rng, -0.3, 0.3);
  mha.out_proj_bias().value = random_tensor(1, embed, rng, -0.3, 0.3);
  return mha;
}
}  // namespace

TEST_CASE("MultiHeadAttention by hand: maps, permutation, lengths, errors",
          "[nn][multi_head_attention]") {
  Rng rng(41);
  auto mha = random_attention(6, 2, rng);
  CHECK(mha.head_dim() == 3);
  REQUIRE(mha.parameters().size() == 4);
  CHECK(mha.parameters()[0]->name == "enc.attn.in_proj_weight");
  CHECK(mha.parameters()[2]->name == "enc.attn.out_proj.weight");
  CHECK(mha.in_proj_bias().value.cwiseAbs().maxCoeff() > 0);  // the test's biases are set
  const Eigen::Index L = 4;
  const auto x = random_tensor(2, L * 6, rng, -2.0, 2.0);
  nn::Tensor<double> y;
  nn::MultiHeadAttention<double>::Cache cache;
  mha.forward(x, y, cache);
  REQUIRE(y.rows() == 2);
  REQUIRE(y.cols() == L * 6);
  REQUIRE(cache.attention.rows() == 2);
  REQUIRE(cache.attention.cols() == L * L);
  for (Eigen::Index b = 0; b < 2; ++b)
    for (Eigen::Index i = 0; i < L; ++i) {
      const auto row = cache.attention.row(b).segment(i * L, L);
      CHECK(row.sum() == Approx(1.0).epsilon(1e-12));
      CHECK(row.minCoeff() > 0);
    }

  SECTION("swapping two tokens swaps their outputs and the map's rows and columns") {
    nn::Tensor<double> xs = x, ys;
    xs.row(0).segment(0, 6).swap(xs.row(0).segment(2 * 6, 6));
    nn::MultiHeadAttention<double>::Cache cs;
    mha.forward(xs, ys, cs);
    const auto t = [](Eigen::Index i) { return i == 0 ? 2 : i == 2 ? 0 : i; };
    for (Eigen::Index i = 0; i < L; ++i) {
      CHECK((ys.row(0).segment(t(i) * 6, 6) - y.row(0).segment(i * 6, 6)).cwiseAbs().maxCoeff() <
            1e-12);
      for (Eigen::Index j = 0; j < L; ++j)
        CHECK(cs.attention(0, t(i) * L + t(j)) == Approx(cache.attention(0, i * L + j)));
    }
    CHECK((ys.row(1) - y.row(1)).cwiseAbs().maxCoeff() < 1e-12);  // sequences are independent
  }
  SECTION("one token attends only to itself; another length works in the same layer") {
    nn::Tensor<double> one = x.block(0, 0, 2, 6), y1;
    nn::MultiHeadAttention<double>::Cache c1;
    mha.forward(one, y1, c1);
    CHECK(c1.attention.isOnes());
    // Attention over one token returns its value projection, then out_proj.
    const nn::Tensor<double> v =
        (one * mha.in_proj_weight().value.bottomRows(6).transpose()).rowwise() +
        mha.in_proj_bias().value.rightCols(6).row(0);
    const nn::Tensor<double> expect =
        (v * mha.out_proj_weight().value.transpose()).rowwise() + mha.out_proj_bias().value.row(0);
    CHECK((y1 - expect).cwiseAbs().maxCoeff() < 1e-12);
  }
  SECTION("bad shapes name the layer") {
    CHECK_THROWS_WITH(mha.forward(nn::Tensor<double>::Ones(2, 13), y),
                      Catch::Contains("enc.attn: input is 2x13, expected rows of L tokens of "
                                      "embed_dim 6 features"));
    nn::Tensor<double> dx;
    CHECK_THROWS_WITH(mha.backward(nn::Tensor<double>::Ones(2, 18), &dx, cache),
                      Catch::Contains("enc.attn: output gradient is 2x18, expected 2x24 (4 "
                                      "tokens of 6)"));
    CHECK(mha.in_proj_weight().grad.isZero());
    CHECK_THROWS_WITH(nn::MultiHeadAttention<double>(6, 4, "bad"),
                      Catch::Contains("bad: embed_dim 6 must be a positive multiple of "
                                      "num_heads 4"));
  }
}

TEST_CASE("MultiHeadAttention gradients match finite differences",
          "[nn][multi_head_attention][gradcheck]") {
  Rng rng(42);
  for (const auto& [embed, heads] : {std::pair{6, 2}, std::pair{4, 1}}) {
    INFO("embed " << embed << ", heads " << heads);
    auto mha = random_attention(embed, heads, rng);
    const Eigen::Index L = 5;
    auto x = random_tensor(3, L * embed, rng, -1.5, 1.5);
    const auto r = random_tensor(3, L * embed, rng);
    nn::Tensor<double> y, dx;
    nn::MultiHeadAttention<double>::Cache cache;
    mha.forward(x, y, cache);
    mha.backward(r, &dx, cache);
    const auto loss = [&] {
      nn::Tensor<double> out;
      mha.forward(x, out);
      return weighted_sum(out, r);
    };
    CHECK(gradient_error(x, dx, loss) < 1e-7);
    for (auto* p : mha.parameters()) {
      INFO(p->name);
      CHECK(gradient_error(p->value, p->grad, loss) < 1e-7);
    }
    // Twice accumulates; frozen parameters keep their gradient; a null dx is allowed.
    const nn::Tensor<double> gin = mha.in_proj_weight().grad, gout = mha.out_proj_bias().grad;
    mha.out_proj_bias().frozen = true;
    mha.backward(r, nullptr, cache);
    CHECK((mha.in_proj_weight().grad - 2 * gin).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(mha.out_proj_bias().grad == gout);
  }
}

TEST_CASE("MultiHeadAttention matches PyTorch", "[nn][multi_head_attention][pytorch]") {
  for (const auto& [file, embed, heads] : {std::tuple{"nn/multi_head_attention_small.lkfx", 8, 2},
                                           std::tuple{"nn/multi_head_attention_64.lkfx", 64, 4}}) {
    INFO(file);
    const Fixture f(fixture_path(file));
    nn::MultiHeadAttention<float> mha(embed, heads);
    mha.in_proj_weight().value = f["in_proj_weight"].as_batch<float>();
    mha.in_proj_bias().value = f["in_proj_bias"].as_row<float>();
    mha.out_proj_weight().value = f["out_proj.weight"].as_batch<float>();
    mha.out_proj_bias().value = f["out_proj.bias"].as_row<float>();
    nn::Tensor<float> y, dx;
    nn::MultiHeadAttention<float>::Cache cache;
    mha.forward(f["x"].as_batch<float>(), y, cache);
    mha.backward(f["dy"].as_batch<float>(), &dx, cache);
    const double errors[] = {
        max_relative_error(y, f["y"].as_batch<float>()),
        max_relative_error(cache.attention, f["attention"].as_batch<float>()),
        max_relative_error(dx, f["dx"].as_batch<float>()),
        max_relative_error(mha.in_proj_weight().grad, f["din_proj_weight"].as_batch<float>()),
        max_relative_error(mha.in_proj_bias().grad, f["din_proj_bias"].as_row<float>()),
        max_relative_error(mha.out_proj_weight().grad, f["dout_proj.weight"].as_batch<float>()),
        max_relative_error(mha.out_proj_bias().grad, f["dout_proj.bias"].as_row<float>())};
    INFO("MultiHeadAttention " << embed << " max relative error vs PyTorch: y " << errors[0]
                               << ", attention " << errors[1] << ", dx " << errors[2]
                               << ", din_proj_weight " << errors[3] << ", din_proj_bias "
                               << errors[4] << ", dout_proj.weight " << errors[5]
                               << ", dout_proj.bias " << errors[6]);
    for (double e : errors) CHECK(e <= 1e-5);
  }
}
