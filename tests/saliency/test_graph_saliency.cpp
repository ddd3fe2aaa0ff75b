// Graph-based visual saliency: the closed-form stationary distributions equal the Markov chains'
// ones, uniform views have none, a conspicuous spot is where the map peaks, colour counts.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/core/random.hpp>
#include <lookaround/saliency/graph_saliency.hpp>
#include <vector>

using namespace lookaround;
using saliency::GraphSaliency;

TEST_CASE("activation and normalisation are the stationary distributions of their chains",
          "[saliency]") {
  const GraphSaliency gbvs;
  const int side = 4, n = side * side;
  Rng rng(7);
  std::vector<double> map(n);
  for (double& v : map) v = uniform01(rng);
  const auto& F = gbvs.proximity(side);
  const double offset = gbvs.options().offset;
  // Activation chain: P(i -> j) = w(i, j) / sum_k w(i, k), w = |log ratio| * proximity.
  std::vector<double> P(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    double row = 0;
    for (int j = 0; j < n; ++j) {
      const auto ij = static_cast<std::size_t>(i) * n + j;
      P[ij] = std::abs(std::log(offset + map[i]) - std::log(offset + map[j])) * F[ij];
      row += P[ij];
    }
    for (int j = 0; j < n; ++j) P[static_cast<std::size_t>(i) * n + j] /= row;
  }
  const auto pi = saliency::stationary_distribution(P, n);
  const auto act = gbvs.activation(map, side);
  double mass = 0;
  for (double a : act) mass += a;
  REQUIRE(mass > 0);
  for (int i = 0; i < n; ++i) CHECK(act[i] / mass == Approx(pi[i]).epsilon(1e-6));
  // Normalisation chain: P(i -> j) = A_j F(i, j) / sum_k A_k F(i, k).
  for (int i = 0; i < n; ++i) {
    double row = 0;
    for (int j = 0; j < n; ++j) row += act[j] * F[static_cast<std::size_t>(i) * n + j];
    for (int j = 0; j < n; ++j)
      P[static_cast<std::size_t>(i) * n + j] =
          act[j] * F[static_cast<std::size_t>(i) * n + j] / row;
  }
  const auto pi2 = saliency::stationary_distribution(P, n);
  const auto norm = gbvs.normalise(act, side);
  double norm_mass = 0;
  for (double v : norm) norm_mass += v;
  CHECK(norm_mass == Approx(mass));  // the normalisation keeps the activation's mass
  for (int i = 0; i < n; ++i) CHECK(norm[i] / mass == Approx(pi2[i]).epsilon(1e-6));
}

TEST_CASE("a uniform view has no saliency, a spot is where the map peaks", "[saliency]") {
  const GraphSaliency gbvs;
  const int H = 32, W = 32;
  std::vector<double> view(H * W, 0.3);
  const auto flat = gbvs(view.data(), 1, H, W);
  CHECK(flat.side == 8);
  CHECK(flat.score == 0);
  for (double v : flat.values) CHECK(v == 0);
  // A bright 4 x 4 spot covering coarse cell (row 5, col 2).
  for (int y = 20; y < 24; ++y)
    for (int x = 8; x < 12; ++x) view[y * W + x] = 0.9;
  const auto spot = gbvs(view.data(), 1, H, W);
  const auto peak = std::max_element(spot.values.begin(), spot.values.end()) - spot.values.begin();
  CHECK(peak == 5 * 8 + 2);
  CHECK(spot.score == Approx(spot.values[static_cast<std::size_t>(peak)]));
  // A stronger contrast scores higher, under both scores.
  for (const auto score : {saliency::ViewScore::peak, saliency::ViewScore::mean}) {
    saliency::SaliencyOptions o;
    o.score = score;
    const GraphSaliency g(o);
    std::vector<double> weak(view), strong(view);
    for (int y = 20; y < 24; ++y)
      for (int x = 8; x < 12; ++x) weak[y * W + x] = 0.5, strong[y * W + x] = 1.0;
    const double sw = g(weak.data(), 1, H, W).score, ss = g(strong.data(), 1, H, W).score;
    CHECK(sw > 0);
    CHECK(ss > sw);
  }
}

TEST_CASE("colour opponency makes an iso-luminant patch salient", "[saliency]") {
  saliency::SaliencyOptions o;
  o.orientation = false;
  const GraphSaliency gbvs(o);
  const int H = 16, W = 16, hw = H * W;
  std::vector<double> view(3 * hw, 0.4);
  // Red-ish patch with the background's intensity (0.6 + 0.3 + 0.3) / 3 = 0.4.
  for (int y = 4; y < 8; ++y)
    for (int x = 4; x < 8; ++x) {
      view[y * W + x] = 0.6;
      view[hw + y * W + x] = 0.3;
      view[2 * hw + y * W + x] = 0.3;
    }
  const auto groups = gbvs.features(view.data(), 3, H, W);
  REQUIRE(groups.size() == 2);  // intensity, colour
  for (double v : groups[0][0]) CHECK(v == Approx(0.4));
  CHECK(gbvs(view.data(), 3, H, W).score > 0);
  // Gray views have no colour group; orientation adds one group of four maps.
  const GraphSaliency full;
  const auto gray = full.features(view.data(), 1, H, W);
  REQUIRE(gray.size() == 2);
  CHECK(gray[1].size() == 4);
}

TEST_CASE("small views keep their own side, bad input is refused", "[saliency]") {
  const GraphSaliency gbvs;
  std::vector<double> view(4 * 4, 0.5);
  view[5] = 1.0;
  CHECK(gbvs(view.data(), 1, 4, 4).side == 4);
  view[3] = std::nan("");
  CHECK_THROWS_WITH(gbvs(view.data(), 1, 4, 4), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(gbvs(view.data(), 0, 4, 4), Catch::Contains("bad view"));
  saliency::SaliencyOptions o;
  o.sigma = 0;
  CHECK_THROWS_WITH(GraphSaliency(o), Catch::Contains("sigma"));
  CHECK_THROWS(saliency::stationary_distribution({1.0, 0.0}, 2));
}
