// VoxelGrid: a solid R^3 occupancy grid of a mesh (50^3 in the paper) and its surface area, the
// number of empty voxels 6-adjacent to occupied ones (the surface-area task's ground truth).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/objects/mesh.hpp"

namespace lookaround {

struct VoxelGrid {
  int resolution = 0;
  std::vector<std::uint8_t> cells;  ///< 1 = occupied; index (x * R + y) * R + z

  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(x) * resolution + y) * resolution + z;
  }
  bool occupied(int x, int y, int z) const { return cells[index(x, y, z)] != 0; }
  std::size_t occupied_count() const {
    return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), std::uint8_t{1}));
  }
};

/// Maps a point into voxel coordinates of the grid voxelize() uses: the mesh's bounding box is
/// centred in the grid and its longest side runs from the centre of voxel 1 to the centre of
/// voxel R - 2, so a one-voxel empty margin always surrounds the object. Voxel i covers [i, i+1).
struct VoxelFrame {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float scale = 1;  ///< voxels per mesh unit
  int resolution = 0;

  static VoxelFrame fit(const Mesh& mesh, int resolution) {
    const Eigen::AlignedBox3f box = used_bounds(mesh);
    const float extent = box.sizes().maxCoeff();
    if (!(extent > 0) || !std::isfinite(extent))
      throw std::invalid_argument("voxelize: the mesh has no extent");
    return {box.center(), static_cast<float>(resolution - 3) / extent, resolution};
  }
  Eigen::Vector3f to_voxels(const Eigen::Vector3f& p) const {
    return (p - centre) * scale + Eigen::Vector3f::Constant(0.5f * static_cast<float>(resolution));
  }
};

/// Solid voxelisation: voxels the surface passes through are marked (triangles sampled at under
/// half a voxel, so the marks form a wall no 6-connected path crosses), then everything the
/// outside cannot reach through 6-connected empty voxels is filled. A mesh with holes larger than
/// a voxel stays hollow where the outside leaks in.
inline VoxelGrid voxelize(const Mesh& mesh, int resolution = 50) {
  if (resolution < 4 || resolution > 1024)
    throw std::invalid_argument("voxelize: resolution " + std::to_string(resolution) +
                                " is out of range 4..1024");
  if (mesh.empty()) throw std::invalid_argument("voxelize: the mesh has no faces");
  mesh.validate();
  const VoxelFrame frame = VoxelFrame::fit(mesh, resolution);
  const int r = resolution;
  VoxelGrid grid{r, std::vector<std::uint8_t>(static_cast<std::size_t>(r) * r * r, 0)};
  auto mark = [&](const Eigen::Vector3f& u) {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, r - 1);
    grid.cells[grid.index(c[0], c[1], c[2])] = 1;
  };
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = frame.to_voxels(mesh.vertices[static_cast<std::size_t>(t[0])]);
    const Eigen::Vector3f b = frame.to_voxels(mesh.vertices[static_cast<std::size_t>(t[1])]);
    const Eigen::Vector3f c = frame.to_voxels(mesh.vertices[static_cast<std::size_t>(t[2])]);
    const float longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / 0.45f)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const float wb = static_cast<float>(i) / static_cast<float>(n);
        const float wc = static_cast<float>(j) / static_cast<float>(n);
        mark(a + wb * (b - a) + wc * (c - a));
      }
  }
  // Flood the outside from the border (empty by the margin) through 6-connected empty voxels.
  std::vector<std::uint8_t> outside(grid.cells.size(), 0);
  std::vector<std::size_t> stack;
  auto visit = [&](int x, int y, int z) {
    const std::size_t i = grid.index(x, y, z);
    if (!grid.cells[i] && !outside[i]) {
      outside[i] = 1;
      stack.push_back(i);
    }
  };
  for (int x = 0; x < r; ++x)
    for (int y = 0; y < r; ++y)
      for (int z = 0; z < r; ++z)
        if (x == 0 || y == 0 || z == 0 || x == r - 1 || y == r - 1 || z == r - 1) visit(x, y, z);
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    const int z = static_cast<int>(i % r), y = static_cast<int>(i / r % r),
              x = static_cast<int>(i / r / r);
    if (x > 0) visit(x - 1, y, z);
    if (x < r - 1) visit(x + 1, y, z);
    if (y > 0) visit(x, y - 1, z);
    if (y < r - 1) visit(x, y + 1, z);
    if (z > 0) visit(x, y, z - 1);
    if (z < r - 1) visit(x, y, z + 1);
  }
  for (std::size_t i = 0; i < grid.cells.size(); ++i) grid.cells[i] = outside[i] ? 0 : 1;
  return grid;
}

/// Number of empty voxels with at least one occupied 6-neighbour (voxels outside the grid do not
/// count; voxelize() leaves a margin, so none are missed for its grids).
inline std::size_t voxel_surface_area(const VoxelGrid& grid) {
  const int r = grid.resolution;
  std::size_t area = 0;
  for (int x = 0; x < r; ++x)
    for (int y = 0; y < r; ++y)
      for (int z = 0; z < r; ++z) {
        if (grid.occupied(x, y, z)) continue;
        const bool touches =
            (x > 0 && grid.occupied(x - 1, y, z)) || (x < r - 1 && grid.occupied(x + 1, y, z)) ||
            (y > 0 && grid.occupied(x, y - 1, z)) || (y < r - 1 && grid.occupied(x, y + 1, z)) ||
            (z > 0 && grid.occupied(x, y, z - 1)) || (z < r - 1 && grid.occupied(x, y, z + 1));
        if (touches) ++area;
      }
  return area;
}

/// Surface area of a mesh's solid voxelisation at the given resolution.
inline std::size_t voxel_surface_area(const Mesh& mesh, int resolution = 50) {
  return voxel_surface_area(voxelize(mesh, resolution));
}

}  // namespace lookaround
