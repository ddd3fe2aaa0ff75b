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

/// A solid occupancy grid of a mesh and its surface area.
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
    // A lattice stepping at most h along a->b and along a->c (so long thin triangles cost few
    // samples), plus the edge b->c sampled at h: every sample has a neighbour under a voxel away.
    constexpr float h = 0.45f;
    const int n1 = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h)));
    const int n2 = std::max(1, static_cast<int>(std::ceil((c - a).norm() / h)));
    const int n3 = std::max(1, static_cast<int>(std::ceil((c - b).norm() / h)));
    const Eigen::Vector3f du = (b - a) / static_cast<float>(n1),
                          dv = (c - a) / static_cast<float>(n2);
    for (int i = 0; i <= n1; ++i) {
      const Eigen::Vector3f row = a + static_cast<float>(i) * du;
      for (int j = 0;
           static_cast<long>(i) * n2 + static_cast<long>(j) * n1 <= static_cast<long>(n1) * n2; ++j)
        mark(row + static_cast<float>(j) * dv);
    }
    for (int k = 0; k <= n3; ++k)
      mark(b + (c - b) * (static_cast<float>(k) / static_cast<float>(n3)));
  }
  // Flood the outside from the border (empty by the margin) through 6-connected empty voxels,
  // on a copy padded by a wall layer so that neighbours need neither bounds checks nor divisions.
  // States: 0 empty, 1 surface, 2 outside, 3 wall.
  const std::size_t p = static_cast<std::size_t>(r) + 2;
  std::vector<std::uint8_t> state(p * p * p, 3);
  auto padded = [p](int x, int y, int z) {
    return ((static_cast<std::size_t>(x) + 1) * p + static_cast<std::size_t>(y) + 1) * p +
           static_cast<std::size_t>(z) + 1;
  };
  std::vector<std::uint32_t> stack;  // r <= 1024: padded indices fit in 32 bits
  stack.reserve(static_cast<std::size_t>(r) * r * 8);
  for (int x = 0; x < r; ++x)
    for (int y = 0; y < r; ++y)
      for (int z = 0; z < r; ++z) {
        const std::size_t i = padded(x, y, z);
        state[i] = grid.cells[grid.index(x, y, z)];
        if (state[i] == 0 &&
            (x == 0 || y == 0 || z == 0 || x == r - 1 || y == r - 1 || z == r - 1)) {
          state[i] = 2;
          stack.push_back(static_cast<std::uint32_t>(i));
        }
      }
  const auto q = static_cast<std::ptrdiff_t>(p);
  const std::ptrdiff_t steps[6] = {1, q, q * q, -1, -q, -q * q};  // +-1 in z, y and x
  while (!stack.empty()) {
    const auto i = static_cast<std::ptrdiff_t>(stack.back());
    stack.pop_back();
    for (std::ptrdiff_t step : steps) {
      const auto j = static_cast<std::size_t>(i + step);
      if (state[j] == 0) {
        state[j] = 2;
        stack.push_back(static_cast<std::uint32_t>(j));
      }
    }
  }
  for (int x = 0; x < r; ++x)
    for (int y = 0; y < r; ++y)
      for (int z = 0; z < r; ++z)
        grid.cells[grid.index(x, y, z)] = state[padded(x, y, z)] == 2 ? 0 : 1;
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
