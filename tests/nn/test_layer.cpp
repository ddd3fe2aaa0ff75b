#include <catch2/catch.hpp>
#include <lookaround/nn/avg_pool2d.hpp>
#include <lookaround/nn/batch_norm1d.hpp>
#include <lookaround/nn/chain.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <lookaround/nn/layer.hpp>
#include <lookaround/nn/leaky_relu.hpp>
#include <lookaround/nn/linear.hpp>
#include <lookaround/nn/max_pool2d.hpp>
#include <lookaround/nn/relu.hpp>
#include <vector>

using namespace lookaround;

// Every feed-forward layer satisfies the contract of nn/layer.hpp, in both scalar types.
template <template <class> class L>
constexpr bool layer_in_both = nn::Layer<L<float>>&& nn::Layer<L<double>>;
template <template <class> class L>
constexpr bool const_forward_in_both =
    nn::ConstForwardLayer<L<float>>&& nn::ConstForwardLayer<L<double>>;
static_assert(const_forward_in_both<nn::Conv2d> && const_forward_in_both<nn::ConvTranspose2d>);
static_assert(const_forward_in_both<nn::Linear> && const_forward_in_both<nn::MaxPool2d>);
static_assert(const_forward_in_both<nn::AvgPool2d> && const_forward_in_both<nn::ReLU>);
static_assert(const_forward_in_both<nn::LeakyReLU>);
// BatchNorm1d updates its running statistics in training mode's forward.
static_assert(layer_in_both<nn::BatchNorm1d> && !nn::ConstForwardLayer<nn::BatchNorm1d<float>>);
// A chain of layers is a layer; with a BatchNorm1d, its forward is not const (test_chain.cpp).
static_assert(nn::ConstForwardLayer<nn::Chain<nn::Conv2d<float>, nn::ReLU<float>>>);
static_assert(nn::ConstForwardLayer<nn::Chain<nn::ConvTranspose2d<double>>>);

namespace {

nn::Tensor<double> contract_random(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  nn::Tensor<double> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = normal01(rng);
  return t;
}

// The contract at run time: backward accumulates parameter gradients and overwrites dx; a null
// dx changes no parameter gradient; frozen parameters stay untouched.
template <class L>
void check_contract(L& layer, Eigen::Index in, Eigen::Index out) {
  Rng rng(7);
  const auto x = contract_random(3, in, rng);
  const auto dy = contract_random(3, out, rng);
  nn::Tensor<double> y, dx, dx_again;
  typename L::Cache cache;
  layer.forward(x, y, cache);
  REQUIRE(y.rows() == 3);
  REQUIRE(y.cols() == out);
  for (auto* p : layer.parameters()) p->zero_grad();
  dx = nn::Tensor<double>::Constant(3, in, 1e6);  // overwritten, not added to
  layer.backward(dy, &dx, cache);
  std::vector<nn::Tensor<double>> once;
  for (auto* p : layer.parameters()) once.push_back(p->grad);
  layer.backward(dy, &dx_again, cache);
  REQUIRE(dx.rows() == 3);
  REQUIRE(dx.cols() == in);
  CHECK((dx - dx_again).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(dx.cwiseAbs().maxCoeff() < 1e5);
  const auto params = layer.parameters();
  for (std::size_t k = 0; k < params.size(); ++k)
    CHECK((params[k]->grad - 2 * once[k]).cwiseAbs().maxCoeff() < 1e-9);
  for (auto* p : params) p->zero_grad();
  layer.backward(dy, nullptr, cache);
  for (std::size_t k = 0; k < params.size(); ++k)
    CHECK((params[k]->grad - once[k]).cwiseAbs().maxCoeff() < 1e-9);
  for (auto* p : params) {
    p->grad.setConstant(3.0);
    p->frozen = true;
  }
  layer.backward(dy, &dx, cache);
  for (auto* p : params) {
    CHECK((p->grad.array() == 3.0).all());
    p->frozen = false;
  }
}

template <class L>
void reset_for_contract(L& layer) {
  Rng rng(3);
  layer.reset_parameters(nn::Init::pytorch, rng);
}

}  // namespace

TEST_CASE("Every layer keeps the contract of layer.hpp", "[nn][layer]") {
  SECTION("Conv2d, direct and lowered") {
    nn::Conv2d<double> direct(8, 8, 3, 1, 1, 5, 5), lowered(2, 3, 3, 2, 1, 7, 6);
    reset_for_contract(direct);
    reset_for_contract(lowered);
    check_contract(direct, direct.in_features(), direct.out_features());
    check_contract(lowered, lowered.in_features(), lowered.out_features());
  }
  SECTION("ConvTranspose2d") {
    nn::ConvTranspose2d<double> layer(3, 2, 5, 2, 2, 1, 3, 4);
    reset_for_contract(layer);
    check_contract(layer, layer.in_features(), layer.out_features());
  }
  SECTION("Linear") {
    nn::Linear<double> layer(5, 4);
    reset_for_contract(layer);
    check_contract(layer, 5, 4);
  }
  SECTION("Pools") {
    nn::MaxPool2d<double> max_pool(2, 3, 2, 9, 8);
    nn::AvgPool2d<double> avg_pool(2, 3, 2, 9, 8);
    check_contract(max_pool, max_pool.in_features(), max_pool.out_features());
    check_contract(avg_pool, avg_pool.in_features(), avg_pool.out_features());
  }
  SECTION("Element-wise layers") {
    nn::ReLU<double> relu;
    nn::LeakyReLU<double> leaky(0.2);
    nn::BatchNorm1d<double> norm(6);
    check_contract(relu, 6, 6);
    check_contract(leaky, 6, 6);
    check_contract(norm, 6, 6);
  }
  SECTION("Chain") {
    nn::Chain<nn::Conv2d<double>, nn::ReLU<double>, nn::AvgPool2d<double>> chain(
        nn::Conv2d<double>(2, 3, 3, 1, 1, 9, 8), nn::ReLU<double>(),
        nn::AvgPool2d<double>(3, 3, 2, 9, 8));
    reset_for_contract(chain.layer<0>());
    check_contract(chain, chain.layer<0>().in_features(), chain.layer<2>().out_features());
  }
  SECTION("Chain with BatchNorm1d, in both modes") {
    nn::Chain<nn::Linear<double>, nn::BatchNorm1d<double>, nn::ReLU<double>> chain(
        nn::Linear<double>(5, 4), nn::BatchNorm1d<double>(4), nn::ReLU<double>());
    reset_for_contract(chain.layer<0>());
    check_contract(chain, 5, 4);
    chain.set_training(false);
    check_contract(chain, 5, 4);
  }
}

TEST_CASE("A chain computes what its layers compute one after another", "[nn][layer]") {
  nn::Conv2d<double> conv(2, 3, 3, 1, 1, 9, 8);
  reset_for_contract(conv);
  nn::MaxPool2d<double> pool(3, 3, 2, 9, 8);
  nn::LeakyReLU<double> act(0.2);
  nn::Chain<nn::Conv2d<double>, nn::MaxPool2d<double>, nn::LeakyReLU<double>> chain(conv, pool,
                                                                                    act);
  REQUIRE(chain.parameters().size() == conv.parameters().size());
  Rng rng(11);
  const auto x = contract_random(4, conv.in_features(), rng);
  const auto dy = contract_random(4, pool.out_features(), rng);

  // By hand: forward through the three layers, backward in reverse.
  nn::Tensor<double> a, b, y, g1, g2, dx;
  nn::Conv2d<double>::Cache cc;
  nn::MaxPool2d<double>::Cache pc;
  nn::LeakyReLU<double>::Cache ac;
  conv.forward(x, a, cc);
  pool.forward(a, b, pc);
  act.forward(b, y, ac);
  for (auto* p : conv.parameters()) p->zero_grad();
  act.backward(dy, &g1, ac);
  pool.backward(g1, &g2, pc);
  conv.backward(g2, &dx, cc);

  decltype(chain)::Cache cache;
  nn::Tensor<double> chain_y, chain_infer, chain_dx;
  chain.forward(x, chain_y, cache);
  chain.forward(x, chain_infer);
  for (auto* p : chain.parameters()) p->zero_grad();
  chain.backward(dy, &chain_dx, cache);
  CHECK(chain_y == y);
  CHECK(chain_infer == y);
  CHECK(chain_dx == dx);
  const auto mine = chain.parameters(), theirs = conv.parameters();
  for (std::size_t k = 0; k < mine.size(); ++k) CHECK(mine[k]->grad == theirs[k]->grad);
}
