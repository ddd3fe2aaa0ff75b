// Chain with a BatchNorm1d: running statistics, modes, buffers, gradients by finite differences.
#include <catch2/catch.hpp>
#include <lookaround/nn/batch_norm1d.hpp>
#include <lookaround/nn/chain.hpp>
#include <lookaround/nn/linear.hpp>
#include <lookaround/nn/relu.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::testing;

namespace {

using NormChain =
    nn::Chain<nn::Linear<double>, nn::ReLU<double>, nn::BatchNorm1d<double>, nn::Linear<double>>;
// BatchNorm1d's training forward changes the layer, so the chain's forwards are not const.
static_assert(nn::Layer<NormChain> && !nn::ConstForwardLayer<NormChain>);
static_assert(nn::Layer<nn::Chain<nn::BatchNorm1d<float>>>);

NormChain norm_chain(Rng& rng) {
  NormChain chain(nn::Linear<double>(5, 6, "s.0"), nn::ReLU<double>(),
                  nn::BatchNorm1d<double>(6, "s.2"), nn::Linear<double>(6, 3, "s.3"));
  chain.layer<0>().reset_parameters(nn::Init::pytorch, rng);
  chain.layer<3>().reset_parameters(nn::Init::pytorch, rng);
  auto& bn = chain.layer<2>();
  bn.weight().value = random_tensor(1, 6, rng, 0.5, 1.5);
  bn.bias().value = random_tensor(1, 6, rng);
  bn.running_mean().value = random_tensor(1, 6, rng);
  bn.running_var().value = random_tensor(1, 6, rng, 0.5, 2.0);
  return chain;
}

}  // namespace

TEST_CASE("A chain's BatchNorm1d tracks statistics in training mode only", "[nn][layer]") {
  Rng rng(5);
  NormChain chain = norm_chain(rng);
  auto& bn = chain.layer<2>();
  const auto x = random_tensor(4, 5, rng, -2.0, 2.0);
  nn::Tensor<double> y, infer;
  NormChain::Cache cache;

  const auto buffers = chain.buffers();
  REQUIRE(buffers.size() == 3);
  CHECK(buffers[0]->name == "s.2.running_mean");
  CHECK(buffers[1]->name == "s.2.running_var");
  CHECK(buffers[2]->name == "s.2.num_batches_tracked");
  const auto params = chain.parameters();
  REQUIRE(params.size() == 6);
  CHECK(params[2]->name == "s.2.weight");
  CHECK(params[5]->name == "s.3.bias");

  const nn::Tensor<double> mean0 = bn.running_mean().value, var0 = bn.running_var().value;
  chain.forward(x, y, cache);  // training mode: new chains, like new layers, train
  CHECK(bn.num_batches_tracked().value(0, 0) == 1.0);
  CHECK((bn.running_mean().value - mean0).cwiseAbs().maxCoeff() > 1e-6);
  CHECK((bn.running_var().value - var0).cwiseAbs().maxCoeff() > 1e-6);
  chain.forward(x, infer);  // the inference forward of a training chain updates them too
  CHECK(bn.num_batches_tracked().value(0, 0) == 2.0);
  CHECK(infer == y);

  chain.set_training(false);
  CHECK(!bn.training());
  const nn::Tensor<double> mean1 = bn.running_mean().value, var1 = bn.running_var().value;
  chain.forward(x, y, cache);
  chain.forward(x.topRows(1), infer);  // a batch of 1 normalises in evaluation mode
  CHECK(bn.num_batches_tracked().value(0, 0) == 2.0);
  CHECK(bn.running_mean().value == mean1);
  CHECK(bn.running_var().value == var1);
  CHECK((infer.row(0) - y.row(0)).cwiseAbs().maxCoeff() < 1e-12);
  chain.set_training(true);
  CHECK(bn.training());
  CHECK_THROWS_WITH(chain.forward(x.topRows(1), infer),
                    Catch::Contains("s.2: expected more than 1 value per channel"));
}

TEST_CASE("A chain with BatchNorm1d: gradients match finite differences",
          "[nn][layer][gradcheck]") {
  for (bool training : {true, false}) {
    INFO("training " << training);
    Rng rng(17);
    NormChain chain = norm_chain(rng);
    chain.set_training(training);
    auto x = random_tensor(6, 5, rng, -2.0, 2.0);
    const auto r = random_tensor(6, 3, rng);
    nn::Tensor<double> y, dx;
    NormChain::Cache cache;
    chain.forward(x, y, cache);
    for (auto* p : chain.parameters()) p->zero_grad();
    chain.backward(r, &dx, cache);
    const auto loss = [&] {
      nn::Tensor<double> out;
      chain.forward(x, out);  // training mode: batch statistics, whatever the running ones are
      return weighted_sum(out, r);
    };
    CHECK(gradient_error(x, dx, loss) < 1e-6);
    for (auto* p : chain.parameters()) {
      INFO(p->name);
      // s.0.bias feeds the training-mode BatchNorm through a ReLU, so its gradient is not 0.
      CHECK(gradient_error(p->value, p->grad, loss) < 1e-6);
    }
  }
}
