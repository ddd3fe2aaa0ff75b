#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <lookaround/optim/clip_grad_norm.hpp>
#include <support/fixture.hpp>
#include <vector>

using namespace lookaround;
using namespace lookaround::testing;

namespace {
// "<c><suffix><k>", built with += (GCC 12's -Wrestrict misfires on operator+ chains).
std::string key(const std::string& c, const char* suffix, int k = -1) {
  std::string s = c;
  s += suffix;
  if (k >= 0) s += std::to_string(k);
  return s;
}
}  // namespace

TEST_CASE("clip_grad_norm by hand", "[optim][clip]") {
  nn::Parameter<double> a("a", 1, 2), b("b", 1, 1), frozen("f", 1, 1);
  a.grad << 3.0, 0.0;
  b.grad << 4.0;  // total norm 5
  frozen.grad << 100.0;
  frozen.frozen = true;
  nn::ParameterList<double> ps{&a, &b, &frozen};
  CHECK(optim::clip_grad_norm(ps, 10.0) == Approx(5.0));
  CHECK(a.grad(0, 0) == 3.0);  // below max_norm: unchanged
  CHECK(optim::clip_grad_norm(ps, 1.0) == Approx(5.0));
  CHECK(a.grad(0, 0) == Approx(3.0 / (5.0 + 1e-6)).epsilon(1e-14));
  CHECK(b.grad(0, 0) == Approx(4.0 / (5.0 + 1e-6)).epsilon(1e-14));
  CHECK(frozen.grad(0, 0) == 100.0);
  CHECK(optim::grad_norm(ps) == Approx(1.0).epsilon(1e-6));

  b.grad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(optim::clip_grad_norm(ps, 1.0),
                    Catch::Contains("the gradient of b is not finite"));
  b.grad(0, 0) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(optim::clip_grad_norm(ps, 1.0), std::domain_error);
  b.grad(0, 0) = 1.0;
  CHECK_THROWS_WITH(optim::clip_grad_norm(ps, 0.0), Catch::Contains("max_norm must be positive"));
  nn::Parameter<float> big("big", 1, 2);
  big.grad.setConstant(3e38f);  // each square overflows float, not the double sum
  CHECK(optim::clip_grad_norm(nn::ParameterList<float>{&big}, 1.0) ==
        Approx(3e38 * std::sqrt(2.0)).epsilon(1e-6));
}

TEST_CASE("clip_grad_norm matches clip_grad_norm_", "[optim][clip][pytorch]") {
  const Fixture f(fixture_path("optim/clip_grad_norm.lkfx"));
  for (const std::string c : {"above", "below"}) {
    INFO(c);
    std::vector<nn::Parameter<float>> ps;
    for (int k = 0; k < 3; ++k) {
      const auto g = f[key(c, ".grad", k)].as_batch<float>();
      ps.emplace_back(key("p", "", k), g.rows(), g.cols());
      ps.back().grad = g;
    }
    const double total = optim::clip_grad_norm(nn::ParameterList<float>{&ps[0], &ps[1], &ps[2]},
                                               f[key(c, ".max_norm")].values.at(0));
    CHECK(total == Approx(f[key(c, ".total")].values.at(0)).epsilon(1e-6));
    for (int k = 0; k < 3; ++k)
      CHECK(
          close(ps[static_cast<std::size_t>(k)].grad, f[key(c, ".clipped", k)].as_batch<float>()));
  }
}
