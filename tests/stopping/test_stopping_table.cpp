// The stopping table and plot: per-threshold means over viewgrids, the interpolated fixed-T
// error at the same mean budget, the verdict both ways, and a drawn PNG.
#include <catch2/catch.hpp>
#include <limits>
#include <lookaround/stopping/stopping_plot.hpp>

using namespace lookaround;

namespace {
stopping::StoppingReport table_report(double error_at_stop) {
  stopping::StoppingReport r;
  r.budget = 4;
  r.fixed = {{"lookaround", evaluation::MethodResult(6, 7, {12, 9, 7, 6})},
             {"rnd-actions", evaluation::MethodResult(8, 9, {12, 10, 9, 8})}};
  r.points = {{5, 2.5, 0.1, error_at_stop, 0.2},
              {1, 3.9, 0.05, 6.5, 0.2},
              {std::numeric_limits<double>::infinity(), 1, 0, 12, 0.3}};
  r.thresholds_from = "given";
  return r;
}
}  // namespace

TEST_CASE("summarize_stopping averages each viewgrid's starts, then the viewgrids", "[stopping]") {
  stopping::StoppingEpisodes s;
  s.viewgrids = 2;
  s.starts = 2;
  s.budget = 3;
  s.thresholds = {0.004};
  s.episodes = {{{0, 1, 0.010, {}, {}},
                 {1, 3, 0.006, {2, 0}, {}},
                 {0, 2, 0.008, {1}, {}},
                 {1, 2, 0.004, {3}, {}}}};
  const auto p = stopping::summarize_stopping(s);
  REQUIRE(p.size() == 1);
  CHECK(p[0].threshold == Approx(4));
  CHECK(p[0].glimpses == Approx(2.0));  // viewgrids' means 2 and 2
  CHECK(p[0].error == Approx(7.0));     // viewgrids' means 8 and 6
  CHECK(p[0].error_sem == Approx(1.0));
}

TEST_CASE("the fixed-T error at a fractional budget interpolates its per-glimpse errors",
          "[stopping]") {
  const evaluation::MethodResult r(6, 7, {12, 9, 7, 6});
  CHECK(stopping::error_at(r, 1) == Approx(12));
  CHECK(stopping::error_at(r, 2.5) == Approx(8));
  CHECK(stopping::error_at(r, 4) == Approx(6));
  CHECK(stopping::error_at(r, 9) == Approx(6));
  CHECK(std::isnan(stopping::error_at(r, 0.5)));
}

TEST_CASE("the stopping table states whether a threshold beats the fixed budget", "[stopping]") {
  const auto yes = table_report(5.9);
  REQUIRE(yes.winners() == std::vector<std::size_t>{0});
  const std::string md = stopping::stopping_markdown(yes);
  CHECK_THAT(md, Catch::Contains("Yes: stopping at threshold 5 reaches 5.90 x1000 with 2.50"));
  CHECK_THAT(md, Catch::Contains("| 5 | 2.50 | 0.10 | 5.90 | 0.20 | 8.00 | 9.50 |"));
  CHECK_THAT(md, Catch::Contains("| 4 | 6.00 |"));
  CHECK_THAT(md, Catch::Contains("| inf | 1.00 |"));
  const auto no = table_report(6.2);
  CHECK(no.winners().empty());
  CHECK_THAT(stopping::stopping_markdown(no),
             Catch::Contains("No: no threshold reaches it") && Catch::Contains("6.20 x1000"));
  const std::string json = stopping::stopping_json(no);
  CHECK_THAT(json, Catch::Contains("\"reaches_fixed\": false"));
  CHECK_THAT(json, Catch::Contains("\"lookaround\": [12, 9, 7, 6]"));
  CHECK_THAT(json, Catch::Contains("{\"threshold\": \"inf\", \"mean_glimpses\": 1,"));
  const Image img = stopping::stopping_plot(yes);
  CHECK(img.width == 760);
  CHECK(img.height == 460);
  // Something besides white was drawn: the lines and the markers.
  std::size_t red = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y, 0) == 214 && img.at(x, y, 1) == 39 && img.at(x, y, 2) == 40) ++red;
  CHECK(red > 50);
}
