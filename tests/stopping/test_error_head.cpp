// The error head: its gradients against central differences, and fitting lowers its loss, on a
// synthetic problem and on samples of a small agent's episodes.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/stopping/fit_error_head.hpp>

#include "support/gradcheck.hpp"

using namespace lookaround;

TEST_CASE("the error head's gradients match central differences", "[stopping]") {
  Rng rng(3);
  stopping::ErrorHead<double> head(7, 5);
  head.reset_parameters(rng, -4.0);
  auto x = testing::random_tensor(6, 7, rng);
  const auto target = testing::random_tensor(6, 1, rng, -6.0, -2.0);
  for (auto* p : head.parameters()) p->zero_grad();
  stopping::error_head_step(head, x, target);
  // dL/dx through the chain as well: the same loss, its input gradient from backward.
  typename stopping::ErrorHead<double>::Cache cache;
  nn::Tensor<double> y, dx;
  head.forward(x, y, cache);
  const nn::Tensor<double> dy = (y - target) * (2.0 / 6.0);
  std::vector<nn::Tensor<double>> grads;
  for (auto* p : head.parameters()) grads.push_back(p->grad);
  head.backward(dy, &dx, cache);
  const auto loss = [&] { return stopping::error_head_loss(head, {x, target}); };
  const auto params = head.parameters();
  REQUIRE(params.size() == 6);  // three Linear layers' weight and bias
  for (std::size_t k = 0; k < params.size(); ++k) {
    INFO(params[k]->name);
    CHECK(testing::gradient_error(params[k]->value, grads[k], loss) < 1e-6);
  }
  CHECK(testing::gradient_error(x, dx, loss) < 1e-6);
  // The loss is the mean square of the log-error residual.
  head.forward(x, y);
  CHECK(stopping::error_head_loss(head, {x, target}) ==
        Approx((y - target).array().square().mean()));
}

TEST_CASE("the error head starts at the given log error and refuses bad shapes", "[stopping]") {
  Rng rng(1);
  stopping::ErrorHead<float> head(4, 3);
  head.reset_parameters(rng, -5.0);
  CHECK(head.layer<4>().bias().value(0, 0) == -5.0f);
  CHECK_THROWS_WITH(head.reset_parameters(rng, std::nan("")), Catch::Contains("log error"));
  CHECK_THROWS_AS(stopping::ErrorHead<float>(0), std::invalid_argument);
  stopping::ErrorSamples<float> bad{nn::Tensor<float>::Zero(5, 3), nn::Tensor<float>::Zero(5, 1)};
  CHECK_THROWS_WITH(stopping::fit_error_head(head, bad, rng), Catch::Contains("(n, 4)"));
  stopping::ErrorSamples<float> nan{nn::Tensor<float>::Zero(5, 4), nn::Tensor<float>::Zero(5, 1)};
  nan.log_errors(2, 0) = std::nanf("");
  CHECK_THROWS_WITH(stopping::fit_error_head(head, nan, rng), Catch::Contains("not finite"));
}

TEST_CASE("fitting lowers the error head's loss on a small problem", "[stopping]") {
  // The log error is a fixed smooth function of the features, as it is of the agent's state.
  Rng rng(7);
  stopping::ErrorSamples<float> s;
  s.features = testing::random_tensor(512, 5, rng).cast<float>();
  s.log_errors.resize(512, 1);
  for (Eigen::Index r = 0; r < 512; ++r)
    s.log_errors(r, 0) = static_cast<float>(-4.0 + 0.8 * s.features(r, 0) -
                                            0.5 * s.features(r, 1) * s.features(r, 2) +
                                            0.3 * std::abs(s.features(r, 3)));
  stopping::ErrorHead<float> head(5, 32);
  stopping::FitOptions o;
  o.epochs = 60;
  o.batch_size = 64;
  o.lr = 3e-3;
  const auto report = stopping::fit_error_head(head, s, rng, o);
  CHECK(report.samples == 512);
  INFO("loss " << report.initial_loss << " -> " << report.final_loss);
  CHECK(report.final_loss < 0.1 * report.initial_loss);
  CHECK(report.final_loss == Approx(stopping::error_head_loss(head, s)));
  // Zero epochs change nothing beyond the reset.
  o.epochs = 0;
  const auto none = stopping::fit_error_head(head, s, rng, o);
  CHECK(none.final_loss == none.initial_loss);
}

namespace {
using HeadG = Geometry<2, 3, 8, 8, 1>;
using HeadModel = model::LookAroundModel<HeadG, paper_actions, float>;
ViewgridBatch<HeadG, std::uint8_t> head_grids(std::size_t n, std::uint64_t seed) {
  ViewgridBatch<HeadG, std::uint8_t> b(n);
  Rng rng(seed);
  for (std::size_t k = 0; k < n * HeadG::grid_size; ++k)
    b.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return b;
}
}  // namespace

TEST_CASE("the error head learns from a small agent's episodes", "[stopping]") {
  HeadModel m;
  Rng init(4);
  m.reset_parameters(init);
  const auto grids = head_grids(12, 2);
  constexpr std::array<double, 1> mean{128.0};
  Rng rng(11);
  const auto s =
      stopping::collect_error_samples(m, grids, mean, policies::RandomPolicy{}, 3, 2, rng, 5);
  REQUIRE(s.features.rows() == 12 * 2 * 3);
  CHECK(s.features.cols() == stopping::error_feature_width<HeadModel>);
  CHECK(s.log_errors.allFinite());
  // Glimpse-major within a batch: the t column of the features is the glimpse index.
  CHECK(s.features.col(s.features.cols() - 1).minCoeff() == 0.0f);
  CHECK(s.features.col(s.features.cols() - 1).maxCoeff() == 2.0f);
  stopping::ErrorHead<float> head(stopping::error_feature_width<HeadModel>);
  stopping::FitOptions o;
  o.epochs = 40;
  o.batch_size = 16;
  const auto report = stopping::fit_error_head(head, s, rng, o);
  INFO("loss " << report.initial_loss << " -> " << report.final_loss);
  CHECK(report.final_loss < 0.5 * report.initial_loss);
}
