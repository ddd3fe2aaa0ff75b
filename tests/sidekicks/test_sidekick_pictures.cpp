// Fig. S1 pictures: score maps before and after suppression, the coverage grid of grids and a
// demonstration's cumulative coverage. The hidden [pictures] case trains a quick one-view model
// on procedural scenes and writes the PNGs to $LOOKAROUND_SIDEKICK_PICTURES (or a temp folder).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <lookaround/io/png.hpp>
#include <lookaround/scenes/scene_dataset.hpp>
#include <lookaround/sidekicks/one_view_tables.hpp>
#include <lookaround/sidekicks/sidekick_pictures.hpp>
#include <lookaround/sidekicks/view_scores.hpp>
#include <lookaround/training/trainer.hpp>

using namespace lookaround;
using namespace lookaround::sidekicks;
namespace fs = std::filesystem;

namespace {
using Toy = Geometry<2, 4, 8, 8, 1>;
}

TEST_CASE("score maps put the highest elevation on top and brightness on the score",
          "[sidekicks][pictures]") {
  std::vector<float> s(Toy::views, 0.0f);
  s[static_cast<std::size_t>(Toy::view_index(1, 2))] = 1.0f;  // top row, third column
  s[static_cast<std::size_t>(Toy::view_index(0, 0))] = 0.5f;  // bottom row, first column
  const Image img = score_map_image<Toy>(s, 10, 1);
  CHECK(img.width == 4 * 10 + 5);
  CHECK(img.height == 2 * 10 + 3);
  CHECK(img.at(1 + 2 * 11 + 5, 1 + 5) == 255);  // (1, 2): top
  CHECK(img.at(1 + 5, 1 + 11 + 5) == 128);      // (0, 0): bottom left, 0.5
  CHECK(img.at(1 + 5, 1 + 5) == 0);             // (1, 0)
  CHECK(img.at(0, 0) == 255);                   // separator
  CHECK_THROWS(score_map_image<Toy>(std::vector<float>(7, 0.0f), 10));

  std::vector<float> c(64, 0.0f);
  for (int i = 0; i < 8; ++i) c[static_cast<std::size_t>(i * 8 + i)] = 1.0f;
  const Image grid = coverage_figure<Toy>(c, 6, 4);
  CHECK(grid.width == 4 * (4 * 6) + 5 * 4);
  CHECK(grid.height == 2 * (2 * 6) + 3 * 4);
  // Inner grid of theta_i = (0, 1) (bottom row, second column): its own cell is bright inside
  // the red mark, the others dark.
  const int x0 = 4 + 1 * (24 + 4), y0 = 4 + 1 * (12 + 4);
  CHECK(grid.at(x0 + 1 * 6 + 3, y0 + 6 + 3, 1) == 255);
  CHECK(grid.at(x0 + 1 * 6, y0 + 6, 0) == 220);  // the mark's corner
  CHECK(grid.at(x0 + 3, y0 + 3, 1) == 0);

  const std::vector<int> path{0, 1};
  const Image strip = coverage_strip<Toy>(c, path, 8);
  const Image one = score_map_image<Toy>(std::vector<float>(8, 0.0f), 8);
  CHECK(strip.width == 2 * one.width + 8);
  CHECK_THROWS(coverage_strip<Toy>(c, std::vector<int>{9}, 8));
}

TEST_CASE("Fig. S1 from a quickly trained one-view model", "[.][pictures]") {
  using G = sun360_16;
  SceneDatasetOptions so;
  so.train = 256;
  so.val = 32;
  so.test = 0;
  so.seed = 3;
  const auto data = make_scene_dataset<G>(so);
  model::LookAroundModel<G, paper_actions, float> m;
  Rng rng(1);
  m.reset_parameters(rng);
  training::TrainOptions o;
  o.episode_length = 1;
  o.batch_size = 16;
  o.epochs = 10;
  o.lr = 2e-3;
  training::Trainer<G> trainer(m, o);
  trainer.fit(data);
  const auto t = compute_one_view_tables(m, data.val.viewgrids, data.mean());
  const char* env = std::getenv("LOOKAROUND_SIDEKICK_PICTURES");
  const fs::path dir = env ? fs::path(env) : fs::temp_directory_path() / "lookaround_fig_s1";
  fs::create_directories(dir);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto scores = view_scores(t.grid_errors(k));
    const auto kept = suppress_non_maxima(scores, G::elevations, G::azimuths, 1, 4);
    write_png(dir / ("reward_" + std::to_string(k) + ".png"),
              reward_figure<G>(data.val.viewgrids, k, scores, kept, 4));
    const auto c = t.coverage(k);
    write_png(dir / ("coverage_" + std::to_string(k) + ".png"), coverage_figure<G>(c, 8, 5));
    // The published code's normalisation, per target view, for comparison.
    write_png(dir / ("coverage_per_target_" + std::to_string(k) + ".png"),
              coverage_figure<G>(t.coverage(k, CoverageNormalization::per_target), 8, 5));
    const GridPosition start{1, 0};
    std::vector<int> path{G::view_index(start.elevation, start.azimuth)};
    GridPosition p = start;
    for (int a : demonstration_actions<G, paper_actions>(c, start, 4)) {
      p = paper_actions::move<G>(p, a);
      path.push_back(G::view_index(p.elevation, p.azimuth));
    }
    write_png(dir / ("demonstration_" + std::to_string(k) + ".png"),
              coverage_strip<G>(c, path, 20));
  }
  WARN("Fig. S1 pictures in " << dir.string());
}
