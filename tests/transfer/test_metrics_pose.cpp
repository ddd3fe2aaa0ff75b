// Transfer metrics and pose estimation on hand-computed cases; the pose of a reconstruction
// equal to the truth has zero error.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/transfer/pose_estimation.hpp>
#include <lookaround/transfer/transfer_metrics.hpp>
#include <lookaround/viewgrid/transforms.hpp>
#include <support/gradcheck.hpp>
#include <vector>

using namespace lookaround;
using namespace lookaround::transfer;

TEST_CASE("Accuracy in percent") {
  const std::vector<float> p{0, 1, 2, 3}, t{0, 1, 2, 0};
  CHECK(accuracy_percent(p, t) == Approx(75.0));
  CHECK_THROWS_WITH(accuracy_percent(p, std::vector<float>{0}), Catch::Contains("predictions for"));
  CHECK_THROWS_WITH(accuracy_percent(std::vector<float>{}, std::vector<float>{}),
                    Catch::Contains("no predictions"));
}

TEST_CASE("Surface area error: relative RMSE x 100") {
  // Relative errors 0.1 and -0.5: sqrt((0.01 + 0.25) / 2) = 0.360555.
  const std::vector<float> truth{1.0f, 0.5f}, pred{0.9f, 0.75f};
  CHECK(relative_rmse_x100(pred, truth) == Approx(100 * std::sqrt(0.13)).epsilon(1e-5));
  CHECK(relative_rmse_x100(truth, truth) == 0.0);
  CHECK_THROWS_WITH(relative_rmse_x100(pred, std::vector<float>{0.0f, 1.0f}),
                    Catch::Contains("truth must be positive"));
}

TEST_CASE("Jackknife standard error over viewgrids") {
  // 3 viewgrids of 2 episodes. For a mean it is the standard error of the viewgrid means (2, 2,
  // 3: sqrt(1/3) / sqrt(3) = 1/3); leaving a viewgrid out gives 2.5, 2.5 and 2.
  const std::vector<std::size_t> group{0, 0, 1, 1, 2, 2};
  const std::vector<double> x{1, 3, 0, 4, 5, 1};
  const auto mean = [&](const std::vector<std::size_t>& keep) {
    double sum = 0;
    for (std::size_t k : keep) sum += x[k];
    return sum / static_cast<double>(keep.size());
  };
  CHECK(jackknife_standard_error(group, mean) == Approx(1.0 / 3.0));
  // An RMSE of two one-episode viewgrids (relative errors 0.1 and -0.5): leaving one out gives
  // 50 and 10, so the error is |50 - 10| / 2 = 20.
  const std::vector<float> truth{1.0f, 0.5f}, pred{0.9f, 0.75f};
  const auto rmse = [&](const std::vector<std::size_t>& keep) {
    std::vector<float> p, t;
    for (std::size_t k : keep) {
      p.push_back(pred[k]);
      t.push_back(truth[k]);
    }
    return relative_rmse_x100(p, t);
  };
  CHECK(jackknife_standard_error({0, 1}, rmse) == Approx(20.0).epsilon(1e-5));
  CHECK(std::isnan(jackknife_standard_error({4, 4}, rmse)));  // one viewgrid
}

TEST_CASE("Pose errors: degrees, the azimuth the shorter way round") {
  // sun360: elevations -67.5, -22.5, 22.5, 67.5; 8 azimuths of 45 degrees.
  PoseError e = pose_error<sun360>({0, 7}, {2, 0});
  CHECK(e.elevation_deg == Approx(90.0));
  CHECK(e.azimuth_deg == Approx(45.0));
  e = pose_error<sun360>({3, 4}, {3, 0});
  CHECK(e.elevation_deg == 0.0);
  CHECK(e.azimuth_deg == Approx(180.0));
  e = pose_error<sun360>({1, 1}, {1, 6});
  CHECK(e.azimuth_deg == Approx(135.0));  // 5 steps one way, 3 the other
  // modelnet: 6 elevations of 30 degrees, 10 azimuths of 36.
  e = pose_error<modelnet>({5, 9}, {0, 1});
  CHECK(e.elevation_deg == Approx(150.0));
  CHECK(e.azimuth_deg == Approx(72.0));
}

namespace {
using G = Geometry<2, 4, 8, 8, 1>;
std::vector<double> random_grid(Rng& rng) {
  std::vector<double> g(G::grid_size);
  for (double& v : g) v = uniform(rng, -1.0, 1.0);
  return g;
}
}  // namespace

TEST_CASE("Nearest view by l2, ties to the lowest index") {
  Rng rng(2);
  const auto grid = random_grid(rng);
  std::vector<double> ref(grid.begin() + 5 * G::view_size, grid.begin() + 6 * G::view_size);
  ref[0] += 0.01;  // near view 5 = (1, 1), not equal
  CHECK(nearest_view<G>(grid.data(), ref.data()) == GridPosition{1, 1});
  std::vector<double> flat(G::grid_size, 0.0), zero(G::view_size, 0.0);
  CHECK(nearest_view<G>(flat.data(), zero.data()) == GridPosition{0, 0});
}

TEST_CASE("Pose from a reconstruction equal to the truth has zero error") {
  Rng rng(7);
  const auto grid = random_grid(rng);
  const PoseError e = mean_pose_error<G>(grid.data(), grid.data());
  CHECK(e.elevation_deg == 0.0);
  CHECK(e.azimuth_deg == 0.0);
  const auto scene = random_grid(rng);
  std::vector<float> f(scene.begin(), scene.end());
  const PoseError ef = mean_pose_error<G>(f.data(), f.data());
  CHECK(ef.azimuth_deg == 0.0);
}

TEST_CASE("Pose from a reconstruction shifted by one azimuth is off by one step everywhere") {
  Rng rng(8);
  const auto truth = random_grid(rng);
  std::vector<double> rec(G::grid_size);
  roll_azimuth<G>(truth.data(), 1, rec.data());  // rec[e][a] = truth[e][a + 1]
  const PoseError e = mean_pose_error<G>(rec.data(), truth.data());
  CHECK(e.elevation_deg == 0.0);
  CHECK(e.azimuth_deg == Approx(90.0));  // 360 / 4 per step
  // Upside down: elevations swapped, azimuths kept.
  std::vector<double> flipped(G::grid_size);
  for (int el = 0; el < 2; ++el)
    std::copy_n(truth.begin() + (1 - el) * 4 * G::view_size, 4 * G::view_size,
                flipped.begin() + el * 4 * G::view_size);
  const PoseError f = mean_pose_error<G>(flipped.data(), truth.data());
  CHECK(f.elevation_deg == Approx(G::elevation_deg(1) - G::elevation_deg(0)));
  CHECK(f.azimuth_deg == 0.0);
}

TEST_CASE("Pose floor: zero on distinct views, chance on a row of identical ones") {
  ViewgridBatch<G, std::uint8_t> grids(2);
  Rng rng(9);
  for (std::size_t k = 0; k < grids.size() * G::grid_size; ++k)
    grids.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  CHECK(pose_floor(grids).azimuth_deg == 0.0);
  // Viewgrid 1's first elevation row: four identical views, each matched to azimuth 0, off by
  // 0, 90, 180 and 90 degrees: 90 on that row, 45 over the viewgrid's two rows.
  auto g = grids.grid(1);
  for (int a = 1; a < 4; ++a) std::copy_n(g.data(), G::view_size, g.data() + a * G::view_size);
  CHECK(pose_floor(grids, 1).azimuth_deg == 0.0);
  CHECK(pose_floor(grids).azimuth_deg == Approx(22.5));  // (0 + 45) / 2 viewgrids
  CHECK(pose_floor(grids).elevation_deg == 0.0);
  CHECK_THROWS_WITH(pose_floor(ViewgridBatch<G, std::uint8_t>(0)), Catch::Contains("no viewgrids"));
}
