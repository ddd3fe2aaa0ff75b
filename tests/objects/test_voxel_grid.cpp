#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/objects/primitives.hpp>
#include <lookaround/objects/voxel_grid.hpp>

using namespace lookaround;

namespace {
// Voxels an axis-aligned interval [lo, hi] (mesh units) occupies along one axis of voxelize()'s
// frame: coordinates u = R/2 + (x - centre) * scale, voxel i covers [i, i+1).
int voxels_along(double lo, double hi, double centre, double scale, int r) {
  const double a = r / 2.0 + (lo - centre) * scale, b = r / 2.0 + (hi - centre) * scale;
  return static_cast<int>(std::floor(b)) - static_cast<int>(std::floor(a)) + 1;
}
}  // namespace

TEST_CASE("surface area of an axis-aligned box matches the analytic count", "[voxel]") {
  // Box 2 x 1 x 0.5: the longest side spans R - 3 voxels (centre of voxel 1 to centre of R - 2).
  for (int r : {50, 20, 40}) {
    const Mesh box = box_mesh({0.3f, -0.2f, 1.0f}, {2.0f, 1.0f, 0.5f});
    const double scale = (r - 3) / 2.0;
    const int a = voxels_along(-1.0, 1.0, 0, scale, r), b = voxels_along(-0.5, 0.5, 0, scale, r),
              c = voxels_along(-0.25, 0.25, 0, scale, r);
    const VoxelGrid grid = voxelize(box, r);
    INFO("resolution " << r << ": " << a << " x " << b << " x " << c);
    CHECK(a == r - 2);
    CHECK(grid.occupied_count() == static_cast<std::size_t>(a * b * c));
    // Empty voxels sharing a face with the box: one layer over each face, none at edges/corners.
    CHECK(voxel_surface_area(grid) == static_cast<std::size_t>(2 * (a * b + b * c + a * c)));
  }
  // At 50^3 by hand: 48 x 24 x 12 voxels -> 2 (1152 + 288 + 576) = 4032.
  CHECK(voxel_surface_area(box_mesh({0, 0, 0}, {2.0f, 1.0f, 0.5f})) == 4032u);
}

TEST_CASE("voxelize fills closed shapes and leaves open ones hollow", "[voxel]") {
  const VoxelGrid ball = voxelize(ellipsoid_mesh({0, 0, 0}, {1, 1, 1}, 24, 48), 30);
  CHECK(ball.occupied(15, 15, 15));  // the inside is filled
  // A solid ball 27 voxels across; marking every voxel the surface touches adds up to one voxel
  // all round, so its volume lies between pi/6 * 27^3 and pi/6 * 29^3.
  const double volume = static_cast<double>(ball.occupied_count());
  CHECK(volume > 3.14159 / 6 * 27 * 27 * 27);
  CHECK(volume < 3.14159 / 6 * 29 * 29 * 29);
  // An open-topped tube (no caps) is only its wall: the middle stays empty.
  const Mesh tube = lathe_mesh({0, 0, 0}, {{1.0f, 0.0f}, {1.0f, 2.0f}}, 48, false);
  const VoxelGrid open = voxelize(tube, 30);
  CHECK_FALSE(open.occupied(15, 15, 15));
  CHECK_THROWS_WITH(voxelize(tube, 2), Catch::Contains("resolution 2"));
  CHECK_THROWS_WITH(voxelize(Mesh{}), Catch::Contains("no faces"));
}
