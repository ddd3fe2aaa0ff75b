#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/nn/batch_norm1d.hpp>
#include <support/fixture.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

TEST_CASE("BatchNorm1d by hand: statistics, running averages, modes", "[nn][batch_norm]") {
  nn::BatchNorm1d<double> bn(2, "fuse.bn");
  CHECK(bn.training());
  CHECK(bn.weight().value.isOnes());
  CHECK(bn.bias().value.isZero());
  CHECK(bn.running_var().value.isOnes());
  nn::Tensor<double> x(4, 2), y;
  x << 1, 10, 2, 10, 3, 10, 6, 10;  // feature 0: mean 3, biased var 3.5, unbiased 14/3
  bn.weight().value << 2.0, 1.0;
  bn.bias().value << 0.5, -1.0;
  bn.forward(x, y);
  const double s = 1 / std::sqrt(3.5 + 1e-5);
  CHECK(y(0, 0) == Approx(2 * (1 - 3) * s + 0.5).epsilon(1e-12));
  CHECK(y(3, 0) == Approx(2 * (6 - 3) * s + 0.5).epsilon(1e-12));
  CHECK(y(2, 1) == Approx(-1.0));  // a constant feature normalises to 0
  CHECK(bn.running_mean().value(0, 0) == Approx(0.3).epsilon(1e-12));
  CHECK(bn.running_var().value(0, 0) == Approx(0.9 + 0.1 * 14.0 / 3.0).epsilon(1e-12));
  CHECK(bn.running_mean().value(0, 1) == Approx(1.0).epsilon(1e-12));
  CHECK(bn.running_var().value(0, 1) == Approx(0.9).epsilon(1e-12));
  CHECK(bn.num_batches_tracked().value(0, 0) == 1.0);

  bn.set_training(false);
  nn::Tensor<double> one(1, 2), ye;
  one << 0.3, 1.0;
  bn.forward(one, ye);  // a batch of 1 is fine in evaluation mode
  CHECK(ye(0, 0) == Approx(0.5).margin(1e-12));
  CHECK(ye(0, 1) == Approx(-1.0).margin(1e-12));
  CHECK(bn.num_batches_tracked().value(0, 0) == 1.0);  // evaluation leaves the statistics alone

  bn.set_training(true);
  CHECK_THROWS_WITH(bn.forward(one, ye),
                    Catch::Contains("fuse.bn: expected more than 1 value per channel when "
                                    "training, got a batch of 1"));
  CHECK_THROWS_WITH(bn.forward(nn::Tensor<double>::Ones(3, 5), ye),
                    Catch::Contains("fuse.bn.weight: input has 5 features, expected 2"));
  auto params = bn.parameters();
  auto buffers = bn.buffers();
  REQUIRE(params.size() == 2);
  REQUIRE(buffers.size() == 3);
  CHECK(params[0]->name == "fuse.bn.weight");
  CHECK(buffers[0]->name == "fuse.bn.running_mean");
  CHECK(buffers[1]->name == "fuse.bn.running_var");
  CHECK(buffers[2]->name == "fuse.bn.num_batches_tracked");
  bn.reset_running_stats();
  CHECK(bn.running_mean().value.isZero());
  CHECK(bn.num_batches_tracked().value(0, 0) == 0.0);
}

TEST_CASE("BatchNorm1d gradients match finite differences", "[nn][batch_norm][gradcheck]") {
  Rng rng(21);
  for (bool training : {true, false}) {
    INFO("training " << training);
    nn::BatchNorm1d<double> bn(5, "bn");
    bn.weight().value = random_tensor(1, 5, rng, 0.5, 1.5);
    bn.bias().value = random_tensor(1, 5, rng);
    bn.running_mean().value = random_tensor(1, 5, rng);
    bn.running_var().value = random_tensor(1, 5, rng, 0.5, 2.0);
    bn.set_training(training);
    auto x = random_tensor(6, 5, rng, -2.0, 2.0);
    const auto r = random_tensor(6, 5, rng);
    nn::Tensor<double> y, dx;
    nn::BatchNorm1d<double>::Cache cache;
    bn.forward(x, y, cache);
    bn.backward(r, &dx, cache);
    const auto loss = [&] {
      nn::Tensor<double> out;
      bn.forward(x, out);  // training mode: batch statistics, whatever the running ones are
      return weighted_sum(out, r);
    };
    CHECK(gradient_error(x, dx, loss) < 1e-6);
    CHECK(gradient_error(bn.weight().value, bn.weight().grad, loss) < 1e-6);
    CHECK(gradient_error(bn.bias().value, bn.bias().grad, loss) < 1e-6);
  }
}

TEST_CASE("BatchNorm1d: backward in place and frozen parameters", "[nn][batch_norm]") {
  Rng rng(22);
  nn::BatchNorm1d<double> bn(3);
  auto x = random_tensor(4, 3, rng);
  auto r = random_tensor(4, 3, rng);
  nn::Tensor<double> y, dx;
  nn::BatchNorm1d<double>::Cache cache;
  bn.forward(x, y, cache);
  bn.backward(r, &dx, cache);
  bn.weight().frozen = true;
  const nn::Tensor<double> wgrad = bn.weight().grad;
  bn.backward(r, &r, cache);  // dx aliasing dy
  CHECK((r - dx).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(bn.weight().grad == wgrad);
  CHECK_THROWS_WITH(bn.backward(nn::Tensor<double>::Ones(5, 3), &dx, cache),
                    Catch::Contains("bn.weight: gradient is 5x3, output was 4x3"));
}

namespace {
void check_fixture(const std::string& file, int features, bool formula) {
  INFO(file);
  const Fixture f(fixture_path(file));
  nn::BatchNorm1d<float> bn(features);
  if (formula) {
    bn.weight().value = formula_tensor<float>(1, features, 0.3, 1.0);
    bn.bias().value = formula_tensor<float>(1, features, 1.7, 0.5);
  } else {
    bn.weight().value = f["weight"].as_row<float>();
    bn.bias().value = f["bias"].as_row<float>();
  }
  nn::Tensor<float> y, dx;
  bn.forward(f["x0"].as_batch<float>(), y);
  nn::BatchNorm1d<float>::Cache cache;
  bn.forward(f["x"].as_batch<float>(), y, cache);
  bn.backward(f["dy"].as_batch<float>(), &dx, cache);
  CHECK(close(y, f["y"].as_batch<float>()));
  CHECK(close(dx, f["dx"].as_batch<float>()));
  CHECK(close(bn.weight().grad, f["dweight"].as_row<float>()));
  CHECK(close(bn.bias().grad, f["dbias"].as_row<float>()));
  CHECK(close(bn.running_mean().value, f["running_mean"].as_row<float>()));
  CHECK(close(bn.running_var().value, f["running_var"].as_row<float>()));
  CHECK(close(bn.num_batches_tracked().value, f["num_batches_tracked"].as_row<float>()));

  bn.set_training(false);
  bn.weight().zero_grad();
  bn.bias().zero_grad();
  bn.forward(f["xe"].as_batch<float>(), y, cache);
  bn.backward(f["dye"].as_batch<float>(), &dx, cache);
  CHECK(close(y, f["ye"].as_batch<float>()));
  CHECK(close(dx, f["dxe"].as_batch<float>()));
  CHECK(close(bn.weight().grad, f["dweight_e"].as_row<float>()));
  CHECK(close(bn.bias().grad, f["dbias_e"].as_row<float>()));
}
}  // namespace

TEST_CASE("BatchNorm1d matches PyTorch", "[nn][batch_norm][pytorch]") {
  SECTION("small shape") {
    check_fixture("nn/batch_norm1d_small.lkfx", 3, false);
  }
  SECTION("published 256 features, batch 32") {
    check_fixture("nn/batch_norm1d_256.lkfx", 256, true);
  }
  SECTION("published 128 features, batch 32") {
    check_fixture("nn/batch_norm1d_128.lkfx", 128, true);
  }
}
