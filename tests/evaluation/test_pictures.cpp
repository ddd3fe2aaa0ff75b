// The error plot and the episode pictures: lines where the values say, the current glimpse in
// red, predictions rolled back to absolute azimuths (pasted views land on the truth's views).
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/evaluation/episode_picture.hpp>
#include <lookaround/evaluation/error_plot.hpp>
#include <lookaround/policies/horizon_sweep_policy.hpp>
#include <lookaround/policies/large_action_policy.hpp>

using namespace lookaround;

namespace {
bool is(const Image& img, int x, int y, const std::vector<std::uint8_t>& c) {
  for (int k = 0; k < 3; ++k)
    if (img.at(x, y, k) != c[static_cast<std::size_t>(k)]) return false;
  return true;
}
// Mean row of the pixels of one colour inside [x0, x1).
double mean_row(const Image& img, const std::vector<std::uint8_t>& c, int x0, int x1) {
  double sum = 0, n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x)
      if (is(img, x, y, c)) sum += y, ++n;
  return n ? sum / n : -1;
}
std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() / "lookaround_test_evaluation";
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("the error plot draws each method in its colour, higher errors higher up",
          "[evaluation][pictures]") {
  evaluation::Results r;
  r.set("one-view", {40.0, 60.0, {40.0}});
  r.set("high", {30.0, 50.0, {35.0, 32.0, 30.0, 29.0}});
  r.set("low", {12.0, 20.0, {35.0, 20.0, 15.0, 12.0}});
  const Image img = evaluation::error_plot(r);
  CHECK(img.width == 720);
  CHECK(img.height == 450);
  CHECK(img.channels == 3);
  // Colours: one-view (dashed), high and low; the plot area is the left part, legend right.
  const auto c0 = evaluation::detail::method_colour(0), c1 = evaluation::detail::method_colour(1),
             c2 = evaluation::detail::method_colour(2);
  const int plot_x1 = img.width / 2;
  const double y0 = mean_row(img, c0, 100, plot_x1), y1 = mean_row(img, c1, 100, plot_x1),
               y2 = mean_row(img, c2, 100, plot_x1);
  REQUIRE(y0 > 0);
  REQUIRE(y1 > 0);
  REQUIRE(y2 > 0);
  CHECK(y0 < y1);  // image rows grow downward: larger errors are drawn higher
  CHECK(y1 < y2);
  // Every method has a legend entry on the right.
  for (const auto& c : {c0, c1, c2}) CHECK(mean_row(img, c, img.width - 200, img.width) > 0);
  const auto path = temp_dir() / "errors.png";
  evaluation::write_error_plot(path, r);
  const Image back = read_image(path);
  CHECK(back.width == img.width);
  CHECK(back.pixels == img.pixels);
  evaluation::PlotOptions tiny;
  tiny.width = 100;
  CHECK_THROWS_WITH(evaluation::error_plot(r, tiny), Catch::Contains("at least"));
  CHECK_NOTHROW(evaluation::error_plot(evaluation::Results()));
}

TEST_CASE("recorded episodes are in absolute azimuths: pasted views match the truth",
          "[evaluation][pictures]") {
  using G = Geometry<4, 5, 8, 8, 1>;
  model::LookAroundModel<G, paper_actions, float> m;
  Rng rng(3);
  m.reset_parameters(rng);
  ViewgridBatch<G, std::uint8_t> data(2);
  for (std::size_t k = 0; k < data.size() * G::grid_size; ++k)
    data.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  const std::array<double, 1> mean{100.0};
  const std::vector<std::size_t> items{1, 0};
  const std::vector<GridPosition> starts{{0, 3}, {3, 1}};
  evaluation::EvaluationOptions o;
  o.episode_length = 3;
  const auto recs =
      evaluation::record_episodes(m, data, items, starts, mean, policies::HorizonSweepPolicy{}, o);
  REQUIRE(recs.size() == 2);
  // Horizon sweep: (0, 3) -> (1, 0) -> (1, 2); (3, 1) -> (2, 3) -> (2, 0).
  CHECK(recs[0].positions == std::vector<GridPosition>{{0, 3}, {1, 0}, {1, 2}});
  CHECK(recs[1].positions == std::vector<GridPosition>{{3, 1}, {2, 3}, {2, 0}});
  for (std::size_t b = 0; b < 2; ++b) {
    const auto& r = recs[b];
    CHECK(r.truth.grid(0).isApprox(data.grid(items[b])));
    REQUIRE(r.predictions.size() == 3);
    for (int t = 0; t < 3; ++t)
      for (int k = 0; k <= t; ++k) {
        const GridPosition p = r.positions[static_cast<std::size_t>(k)];
        INFO("episode " << b << " glimpse " << t << " view " << p.elevation << "," << p.azimuth);
        CHECK((r.predictions[static_cast<std::size_t>(t)].view(0, p.elevation, p.azimuth) ==
               r.truth.view(0, p.elevation, p.azimuth))
                  .all());
      }
  }
  // The picture: truth row, then one row per glimpse, the current glimpse outlined in red.
  evaluation::EpisodePictureOptions po;
  po.labels = false;
  const Image pic = evaluation::episode_picture(recs[0], po);
  const auto row = viewgrid_image(recs[0].truth, 0, {po.scale, po.separator, {0}});
  CHECK(pic.width == row.width);
  CHECK(pic.height == 4 * row.height + 3 * po.row_gap);
  const int vw = G::width * po.scale + po.separator;
  for (int t = 0; t < 3; ++t) {
    const int y0 = (t + 1) * (row.height + po.row_gap);
    for (int k = 0; k <= t; ++k) {
      const GridPosition p = recs[0].positions[static_cast<std::size_t>(k)];
      const int x = p.azimuth * vw, y = y0 + (G::elevations - 1 - p.elevation) * vw;
      CHECK(is(
          pic, x, y + 3,
          k == t ? std::vector<std::uint8_t>{255, 0, 0} : std::vector<std::uint8_t>{255, 220, 0}));
    }
  }
  const auto path = temp_dir() / "episode.png";
  evaluation::write_episode_png(path, recs[1]);
  CHECK(read_image(path).width == evaluation::episode_picture(recs[1]).width);
  CHECK_THROWS_WITH(evaluation::record_episodes(m, data, items, std::vector<GridPosition>{{0, 0}},
                                                mean, policies::LargeActionPolicy{}, o),
                    Catch::Contains("start views"));
}
