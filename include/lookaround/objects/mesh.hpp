// Mesh: an indexed triangle mesh in single precision, with the operations the object pipeline
// needs (appending parts, rigid/affine transforms, centring and scaling to the unit sphere).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround {

/// Indexed triangles. World frame of the object pipeline: z is up, x and y span the ground.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<int, 3>> triangles;

  std::size_t vertex_count() const { return vertices.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  /// Appends another mesh (its indices shifted past ours).
  void append(const Mesh& other) {
    const int base = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
    for (const auto& t : other.triangles)
      triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  /// Applies an affine map to every vertex.
  void transform(const Eigen::Affine3f& map) {
    for (auto& v : vertices) v = map * v;
  }
  /// Throws unless every index is in range and every coordinate finite.
  void validate() const {
    const int n = static_cast<int>(vertices.size());
    for (std::size_t k = 0; k < triangles.size(); ++k)
      for (int i : triangles[k])
        if (i < 0 || i >= n)
          throw std::invalid_argument("Mesh: triangle " + std::to_string(k) + " uses vertex " +
                                      std::to_string(i) + " of " + std::to_string(n));
    for (const auto& v : vertices)
      if (!v.allFinite()) throw std::invalid_argument("Mesh: a vertex is not finite");
  }
};

/// Unit normal of triangle k (zero for a degenerate triangle).
inline Eigen::Vector3f triangle_normal(const Mesh& mesh, std::size_t k) {
  const auto& t = mesh.triangles[k];
  const Eigen::Vector3f n = (mesh.vertices[static_cast<std::size_t>(t[1])] -
                             mesh.vertices[static_cast<std::size_t>(t[0])])
                                .cross(mesh.vertices[static_cast<std::size_t>(t[2])] -
                                       mesh.vertices[static_cast<std::size_t>(t[0])]);
  const float len = n.norm();
  return len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
}

/// Axis-aligned bounds of the vertices that triangles use (unused vertices do not count).
inline Eigen::AlignedBox3f used_bounds(const Mesh& mesh) {
  Eigen::AlignedBox3f box;
  for (const auto& t : mesh.triangles)
    for (int i : t) box.extend(mesh.vertices.at(static_cast<std::size_t>(i)));
  return box;
}

/// Moves the centre of the used vertices' bounding box to the origin and scales the mesh so the
/// farthest used vertex lies on the unit sphere, so every object fills the camera's view alike.
/// Throws on an empty mesh, a non-finite vertex or a mesh that is a single point.
inline void normalize_to_unit_sphere(Mesh& mesh) {
  if (mesh.empty()) throw std::invalid_argument("normalize_to_unit_sphere: the mesh has no faces");
  mesh.validate();
  const Eigen::AlignedBox3f box = used_bounds(mesh);
  const Eigen::Vector3f centre = box.center();
  float radius = 0;
  for (const auto& t : mesh.triangles)
    for (int i : t)
      radius = std::max(radius, (mesh.vertices[static_cast<std::size_t>(i)] - centre).norm());
  if (!(radius > 0) || !std::isfinite(radius))
    throw std::invalid_argument("normalize_to_unit_sphere: the mesh has no extent");
  for (auto& v : mesh.vertices) v = (v - centre) / radius;
}

}  // namespace lookaround
