#include <catch2/catch.hpp>
#include <lookaround/data/dataset.hpp>

using namespace lookaround;
using G = Geometry<1, 2, 8, 8, 1>;

TEST_CASE("dataset splits, labels and the training mean", "[dataset]") {
  Dataset<G> d;
  d.train.viewgrids = ViewgridBatch<G, std::uint8_t>(2, std::uint8_t{100});
  d.train.viewgrids.view(1, 0, 0).setConstant(0);
  d.train.labels["category"] = {0.0f, 1.0f};
  d.test.viewgrids = ViewgridBatch<G, std::uint8_t>(1, std::uint8_t{255});
  CHECK(d.mean()[0] == Approx(75.0));
  CHECK(d.split("train").size() == 2);
  CHECK_THROWS_AS(d.split("training"), std::out_of_range);
  CHECK_NOTHROW(d.validate());
  d.train.labels["light"] = {1.0f};
  CHECK_THROWS_WITH(d.validate(), Catch::Contains("label 'light' has 1 values for 2"));
  d.train.labels.erase("light");
  const auto s = d.train.select({1});
  CHECK(s.label("category") == std::vector<float>{1.0f});
  CHECK(s.viewgrids(0, 0, 0, 0, 0, 0) == 0);
  CHECK_THROWS_AS(s.label("pose"), std::out_of_range);
}
