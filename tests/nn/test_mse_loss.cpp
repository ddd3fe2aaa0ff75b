#include <catch2/catch.hpp>
#include <lookaround/nn/mse_loss.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("MSE by hand", "[nn][mse]") {
  nn::Tensor<double> p(2, 2), t(2, 2), g;
  p << 1, 2, 3, 4;
  t << 1, 0, 0, 4;  // squared errors 0, 4, 9, 0
  CHECK(nn::mse_loss(p, t) == Approx(13.0 / 4));
  CHECK(nn::mse_loss(p, t, g, 2.0) == Approx(13.0 / 4));
  nn::Tensor<double> expected(2, 2);
  expected << 0, 2 * 2 * 2.0 / 4, 2 * 2 * 3.0 / 4, 0;
  CHECK((g - expected).cwiseAbs().maxCoeff() < 1e-15);
  const auto rows = nn::mse_per_row(p, t);
  CHECK(rows(0, 0) == Approx(2.0));
  CHECK(rows(1, 0) == Approx(4.5));
  CHECK_THROWS_WITH(nn::mse_loss(p, nn::Tensor<double>(nn::Tensor<double>::Zero(2, 3))),
                    Catch::Contains("mse_loss: prediction is 2x2, target is 2x3"));
  CHECK_THROWS_WITH(
      nn::mse_per_row_gradient(p, t, nn::Tensor<double>(nn::Tensor<double>::Ones(3, 1)), g),
      Catch::Contains("weights are 3x1, expected 2x1"));
  CHECK_THROWS_WITH(nn::mse_loss(nn::Tensor<double>(), nn::Tensor<double>()),
                    Catch::Contains("empty"));
}

TEST_CASE("MSE gradients match finite differences", "[nn][mse][gradcheck]") {
  Rng rng(51);
  auto p = random_tensor(3, 7, rng);
  const auto t = random_tensor(3, 7, rng), w = random_tensor(3, 1, rng);
  nn::Tensor<double> g;
  nn::mse_loss(p, t, g, 3.0);
  CHECK(gradient_error(p, g, [&] { return 3.0 * nn::mse_loss(p, t); }) < 1e-6);
  nn::mse_per_row_gradient(p, t, w, g);
  CHECK(gradient_error(p, g, [&] { return weighted_sum(nn::mse_per_row(p, t), w); }) < 1e-6);
}

TEST_CASE("MSE matches PyTorch", "[nn][mse][pytorch]") {
  for (const char* file : {"nn/mse_small.lkfx", "nn/mse_wide.lkfx"}) {
    INFO(file);
    const Fixture f(fixture_path(file));
    const auto p = f["pred"].as_batch<float>(), t = f["target"].as_batch<float>();
    nn::Tensor<float> g;
    const float loss = nn::mse_loss(p, t, g);
    CHECK(close(nn::Tensor<float>(nn::Tensor<float>::Constant(1, 1, loss)),
                f["loss"].as_row<float>()));
    CHECK(close(g, f["dpred"].as_batch<float>()));
    CHECK(close(nn::mse_per_row(p, t), f["rows"].as<float>(p.rows(), 1)));
    nn::mse_per_row_gradient(p, t, f["weights"].as<float>(p.rows(), 1), g);
    CHECK(close(g, f["dpred_rows"].as_batch<float>()));
  }
}
