#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/scenes/scene_dataset.hpp>
#include <lookaround/transfer/pose_estimation.hpp>
#include <numeric>
#include <vector>

using namespace lookaround;

namespace {

// Squared distance between the mean colours of two views: what they show at a glance.
template <class G>
double mean_colour_distance(const ViewgridBatch<G, std::uint8_t>& b, std::size_t i, int e1, int a1,
                            int e2, int a2) {
  double d = 0;
  for (int c = 0; c < G::channels; ++c) {
    const double m1 = b.channel(i, e1, a1, c).template cast<double>().mean();
    const double m2 = b.channel(i, e2, a2, c).template cast<double>().mean();
    d += (m1 - m2) * (m1 - m2);
  }
  return d;
}
// Variance of the pixel values within one view, per channel, summed over channels.
template <class G>
double view_variance(const ViewgridBatch<G, std::uint8_t>& b, std::size_t i, int e, int a) {
  double v = 0;
  for (int c = 0; c < G::channels; ++c) {
    const auto x = b.channel(i, e, a, c).template cast<double>().array();
    v += (x - x.mean()).square().mean();
  }
  return v;
}

}  // namespace

TEST_CASE("scenes: the same seed gives the same bytes, however the work is split", "[scenes]") {
  const std::vector<int> cats{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 3, 3};
  const auto all = generate_scene_viewgrids<sun360>(cats, 42);  // chunked over the threads
  // Item k depends on (seed, stream + k) only, not on the chunk it fell in: generating the items
  // one at a time (each call runs serially) reproduces the batch.
  for (std::size_t k = 0; k < cats.size(); ++k) {
    const auto single = generate_scene_viewgrids<sun360>({cats[k]}, 42, k);
    CHECK((single.grid(0) == all.grid(k)).all());
  }
  const auto again = generate_scene_viewgrids<sun360>(cats, 42);
  CHECK(again.storage() == all.storage());
  const int threads = thread_count();
  set_thread_count(3);
  const auto three = generate_scene_viewgrids<sun360>(cats, 42);
  set_thread_count(threads);
  CHECK(three.storage() == all.storage());
  const auto& one = all;
  // Another seed, or the same seed for another item, gives another scene.
  const auto other = generate_scene_viewgrids<sun360>(cats, 43);
  CHECK(other.storage() != one.storage());
  CHECK_FALSE((one.grid(10) == one.grid(11)).all());

  const auto a = make_scene_dataset<sun360_16>({40, 10, 10, 5, 10});
  const auto b = make_scene_dataset<sun360_16>({40, 10, 10, 5, 10});
  CHECK(a.train.viewgrids.storage() == b.train.viewgrids.storage());
  CHECK(a.test.viewgrids.storage() == b.test.viewgrids.storage());
  CHECK(a.train.label("category") == b.train.label("category"));
}

TEST_CASE("scenes: datasets are balanced, labelled and named", "[scenes]") {
  const auto d = make_scene_dataset<sun360_16>({25, 7, 10, 9, 5});
  CHECK(d.train.size() == 25);
  CHECK(d.val.size() == 7);
  CHECK(d.test.size() == 10);
  CHECK(d.category_names ==
        std::vector<std::string>{"beach", "forest", "mountains", "street", "desert"});
  std::vector<int> counts(5, 0);
  for (float c : d.train.label("category")) ++counts.at(static_cast<std::size_t>(c));
  CHECK(counts == std::vector<int>{5, 5, 5, 5, 5});
  CHECK_NOTHROW(d.validate());
  // The splits hold different scenes.
  CHECK_FALSE((d.train.viewgrids.grid(0) == d.val.viewgrids.grid(0)).all());
  // Gray geometries get luminance.
  const auto g = make_scene_dataset<modelnet_16>({3, 0, 0, 9, 3});
  CHECK(g.train.viewgrids.grid(0).cast<int>().maxCoeff() > 0);

  CHECK_THROWS_WITH(make_scene_dataset<sun360_16>({1, 1, 1, 1, 1}),
                    Catch::Contains("categories must be in [2, 10], got 1"));
  Rng rng(1);
  CHECK_THROWS_WITH(describe_scene(10, rng), Catch::Contains("category 10 is not in [0, 10)"));
  CHECK_THROWS_AS(generate_scene_viewgrids<sun360_16>({-1}, 1), std::out_of_range);
  CHECK_THROWS_AS(render_panorama(describe_scene(0, rng), 4, 2), std::invalid_argument);
}

TEST_CASE("scenes: a nearest-mean classifier on raw pixels beats chance by far", "[scenes]") {
  const auto d = make_scene_dataset<sun360>({300, 0, 200, 11, scene_category_count});
  const int k = scene_category_count;
  std::vector<Eigen::ArrayXd> means(static_cast<std::size_t>(k),
                                    Eigen::ArrayXd::Zero(sun360::grid_size));
  std::vector<int> n(static_cast<std::size_t>(k), 0);
  for (std::size_t i = 0; i < d.train.size(); ++i) {
    const auto c = static_cast<std::size_t>(d.train.label("category")[i]);
    means[c] += d.train.viewgrids.grid(i).cast<double>();
    ++n[c];
  }
  for (int c = 0; c < k; ++c) means[static_cast<std::size_t>(c)] /= n[static_cast<std::size_t>(c)];
  int correct = 0;
  for (std::size_t i = 0; i < d.test.size(); ++i) {
    const Eigen::ArrayXd x = d.test.viewgrids.grid(i).cast<double>();
    int best = 0;
    double best_d = 1e300;
    for (int c = 0; c < k; ++c) {
      // A plain loop: GCC 12 with AVX-512 warns falsely on Eigen's vectorised reduction here.
      double dist = 0;
      for (Eigen::Index p = 0; p < x.size(); ++p) {
        const double diff = x(p) - means[static_cast<std::size_t>(c)](p);
        dist += diff * diff;
      }
      if (dist < best_d) best_d = dist, best = c;
    }
    correct += best == static_cast<int>(d.test.label("category")[i]);
  }
  const double accuracy = static_cast<double>(correct) / d.test.size();
  INFO("nearest-mean accuracy " << accuracy << " (chance " << 1.0 / k << ")");
  CHECK(accuracy > 0.4);  // 4x chance (single views score lower: benchmarks/scene_generation)
}

TEST_CASE("scenes: poles are plain, neighbours alike, layouts not tied to an azimuth", "[scenes]") {
  std::vector<int> cats;
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < scene_category_count; ++c) cats.push_back(c);
  const auto b = generate_scene_viewgrids<sun360>(cats, 5);
  double pole = 0, horizon = 0, adjacent = 0, opposite = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int a = 0; a < sun360::azimuths; ++a) {
      pole += view_variance(b, i, 0, a) + view_variance(b, i, 3, a);
      horizon += view_variance(b, i, 1, a) + view_variance(b, i, 2, a);
      for (int e : {1, 2}) {
        adjacent += mean_colour_distance(b, i, e, a, e, (a + 1) % sun360::azimuths);
        opposite += mean_colour_distance(b, i, e, a, e, (a + 4) % sun360::azimuths);
      }
    }
  INFO("within-view variance: poles " << pole << ", horizon " << horizon);
  CHECK(pole < 0.5 * horizon);
  INFO("mean-colour differences: adjacent " << adjacent << ", opposite " << opposite);
  CHECK(adjacent < 0.7 * opposite);

  // Over many scenes of one category, every azimuth sees the same thing on average: the layout
  // turns with the scene, so an absolute azimuth tells nothing.
  const auto beach = generate_scene_viewgrids<sun360>(std::vector<int>(200, 0), 9);
  std::vector<double> water_blue(sun360::azimuths, 0.0);
  for (std::size_t i = 0; i < beach.size(); ++i)
    for (int a = 0; a < sun360::azimuths; ++a)
      water_blue[static_cast<std::size_t>(a)] += beach.channel(i, 1, a, 2).cast<double>().mean() -
                                                 beach.channel(i, 1, a, 0).cast<double>().mean();
  const auto [lo, hi] = std::minmax_element(water_blue.begin(), water_blue.end());
  const double spread = (*hi - *lo) / beach.size();
  // One scene's views differ by about 100 levels (sea against sand); the average by far less.
  INFO("blue minus red spread over azimuths, averaged over scenes: " << spread);
  CHECK(spread < 20);
}

TEST_CASE("scenes: a sun glow tells the views of one row apart and leaves the rest", "[scenes]") {
  // Lit from a known sun, without shapes, the sky is whiter towards the sun and the ground
  // darker away from it.
  Rng rng = derived_rng(4, 0);
  SceneDescription s = describe_scene(5, rng);
  s.shapes.clear();
  const Image plain = render_panorama(s, 360, 180);
  s.sun_glow = 0.5, s.sun_azimuth = 90, s.sun_elevation = 20;
  const Image lit = render_panorama(s, 360, 180);
  const auto red = [](const Image& im, int az, int el) {  // the pixel nearest (az, el)
    return static_cast<int>(im.pixels[(static_cast<std::size_t>(90 - el) * 360 + az) * 3]);
  };
  CHECK(red(lit, 90, 20) > red(plain, 90, 20) + 40);
  CHECK(red(lit, 90, 20) > red(lit, 270, 20) + 40);
  CHECK(red(lit, 270, -30) < red(plain, 270, -30));
  CHECK(red(lit, 90, -30) == red(plain, 90, -30));  // no darkening facing the sun

  // add_sun_glow draws after describe_scene, so a glowing scene is the plain one, lit; rooms
  // and strength 0 stay unlit, and a strength outside [0, 1] is refused.
  Rng a = derived_rng(4, 1), b = derived_rng(4, 1);
  SceneDescription unlit = describe_scene(2, a), glowing = describe_scene(2, b);
  add_sun_glow(unlit, a, 0);
  add_sun_glow(glowing, b, 0.5);
  CHECK(unlit.sun_glow == 0);
  CHECK(glowing.sun_glow == 0.5);
  REQUIRE(glowing.shapes.size() == unlit.shapes.size());
  CHECK(glowing.shapes.back().azimuth == unlit.shapes.back().azimuth);
  Rng c = derived_rng(4, 2);
  SceneDescription room = describe_scene(scene_category_count - 1, c);
  add_sun_glow(room, c, 0.5);
  CHECK(room.sun_glow == 0);
  CHECK_THROWS_WITH(add_sun_glow(unlit, a, 1.5), Catch::Contains("strength 1.5"));
  glowing.sun_glow = std::nan("");  // set by hand: refused when drawn, not rendered as garbage
  CHECK_THROWS_WITH(render_panorama(glowing, 64, 32), Catch::Contains("sun_glow nan"));

  // The pose floor (the true viewgrid as its own reconstruction) errs only between views that
  // look alike, such as plain sky: the glow makes them differ.
  std::vector<int> cats;
  for (int k = 0; k < 40; ++k) cats.push_back(k % scene_category_count);
  SceneRenderOptions o;
  const auto before = transfer::pose_floor<sun360>(generate_scene_viewgrids<sun360>(cats, 7, 0, o));
  o.sun_glow = 0.5;
  const auto after = transfer::pose_floor<sun360>(generate_scene_viewgrids<sun360>(cats, 7, 0, o));
  INFO("pose floor, azimuth: " << before.azimuth_deg << " deg without, " << after.azimuth_deg
                               << " with a glow of 0.5");
  CHECK(before.azimuth_deg > 20);
  CHECK(after.azimuth_deg < 0.3 * before.azimuth_deg);
}
