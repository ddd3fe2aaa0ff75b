// The GAN refinement picture (Fig. 5): which unseen views it enlarges, its layout's size, and
// inputs it refuses.
#include <catch2/catch.hpp>
#include <lookaround/evaluation/gan_picture.hpp>

using namespace lookaround;

namespace {
using GanGrid = Geometry<2, 4, 8, 8, 3>;
evaluation::GanPanel<GanGrid> panel(const std::string& name, std::vector<GridPosition> seen) {
  evaluation::GanPanel<GanGrid> p;
  p.method = name;
  p.raw = ViewgridBatch<GanGrid, std::uint8_t>(1, 60);
  p.refined = ViewgridBatch<GanGrid, std::uint8_t>(1, 200);
  p.raw_error = 12.5;
  p.refined_error = 9.25;
  p.seen = std::move(seen);
  return p;
}
}  // namespace

TEST_CASE("unseen_views: views no episode saw, spread evenly", "[evaluation][gan]") {
  const std::vector<evaluation::GanPanel<GanGrid>> panels{panel("a", {{0, 0}, {0, 1}, {1, 3}}),
                                                          panel("b", {{0, 1}, {1, 0}})};
  // Unseen in view order: (0,2) (0,3) (1,1) (1,2); two spread evenly: the middle
  // of each half, the 2nd and the 4th.
  const auto two = evaluation::unseen_views(panels, 2);
  REQUIRE(two.size() == 2);
  CHECK(two[0] == GridPosition{0, 3});
  CHECK(two[1] == GridPosition{1, 2});
  const auto all = evaluation::unseen_views(panels, 10);
  CHECK(all.size() == 4);
  for (const auto& u : all)
    for (const auto& p : panels) CHECK(std::find(p.seen.begin(), p.seen.end(), u) == p.seen.end());
}

TEST_CASE("gan_picture: columns for the truth, each method and the unseen views",
          "[evaluation][gan]") {
  ViewgridBatch<GanGrid, std::uint8_t> truth(1, 120);
  const std::vector<evaluation::GanPanel<GanGrid>> panels{panel("lookaround", {{0, 0}}),
                                                          panel("rnd-actions", {{1, 1}})};
  const Image one = evaluation::gan_picture(truth, {panels[0]}, "caption", 2);
  const Image two = evaluation::gan_picture(truth, panels, "caption", 2);
  CHECK(two.channels == 3);
  // A second method adds a column of two viewgrids (8 x 4 views at scale 2, with separators),
  // and a view to each unseen row.
  CHECK(two.width > one.width + 4 * (GanGrid::width * 2 + 2));
  // The refined viewgrid is drawn: some pixel takes its value 200.
  bool refined_drawn = false;
  for (int y = 0; y < two.height && !refined_drawn; ++y)
    for (int x = 0; x < two.width && !refined_drawn; ++x) refined_drawn = two.at(x, y, 0) == 200;
  CHECK(refined_drawn);
  auto bad = panels;
  bad[1].refined = ViewgridBatch<GanGrid, std::uint8_t>(2);
  CHECK_THROWS_WITH(evaluation::gan_picture(truth, bad, "c"),
                    Catch::Contains("rnd-actions needs one viewgrid each"));
  CHECK_THROWS_WITH(evaluation::gan_picture(ViewgridBatch<GanGrid, std::uint8_t>(2), panels, "c"),
                    Catch::Contains("one truth viewgrid"));
}
