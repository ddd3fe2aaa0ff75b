// The convergence plot (Fig. S3) and the epochs-to-target count the sidekick target is read from.
#include <catch2/catch.hpp>
#include <lookaround/evaluation/convergence_plot.hpp>

using namespace lookaround;

TEST_CASE("first_epoch_at_or_below counts epochs from 1 and says 0 for never") {
  const std::vector<double> v{9.0, 7.5, 6.0, 6.5};
  CHECK(evaluation::first_epoch_at_or_below(v, 9.0) == 1);
  CHECK(evaluation::first_epoch_at_or_below(v, 7.0) == 3);
  CHECK(evaluation::first_epoch_at_or_below(v, 6.0) == 3);
  CHECK(evaluation::first_epoch_at_or_below(v, 5.9) == 0);
  CHECK(evaluation::first_epoch_at_or_below({}, 1.0) == 0);
}

TEST_CASE("convergence_plot draws a falling curve from the top left to the bottom right") {
  const std::vector<evaluation::Curve> curves{{"a", {10.0, 8.0, 6.0, 4.0}}};
  const Image img = evaluation::convergence_plot(curves);
  // The first line colour (tab10 blue): its pixels in the left quarter of the plot sit higher
  // (smaller y) than those in the right quarter.
  const std::uint8_t c[3] = {31, 119, 180};
  auto mean_y = [&](int x0, int x1) {
    double sum = 0, n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = x0; x < x1; ++x)
        if (img.at(x, y, 0) == c[0] && img.at(x, y, 1) == c[1] && img.at(x, y, 2) == c[2])
          sum += y, ++n;
    return n ? sum / n : -1.0;
  };
  const double left = mean_y(60, 200), right = mean_y(350, 480);
  REQUIRE(left > 0);
  REQUIRE(right > 0);
  CHECK(left < right);
}

TEST_CASE("convergence_plot rejects a curve without epochs") {
  CHECK_THROWS_WITH(evaluation::convergence_plot({{"empty", {}}}), Catch::Contains("empty"));
}
