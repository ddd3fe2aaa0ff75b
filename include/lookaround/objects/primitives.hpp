// Mesh primitives for procedural objects: boxes, surfaces of revolution (cylinders, cones,
// bottles, bowls), ellipsoids and tori, each closed and wound counter-clockwise seen from outside.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lookaround/objects/mesh.hpp"

namespace lookaround {

namespace detail {
inline constexpr float two_pi_f = 6.28318530717958647692f;
inline void add_quad(Mesh& m, int a, int b, int c, int d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}
}  // namespace detail

/// The mesh after an affine map.
inline Mesh transformed(Mesh mesh, const Eigen::Affine3f& map) {
  mesh.transform(map);
  return mesh;
}

/// Axis-aligned box with the given centre and full edge lengths.
inline Mesh box_mesh(const Eigen::Vector3f& centre, const Eigen::Vector3f& size) {
  Mesh m;
  const Eigen::Vector3f h = size / 2;
  for (int k = 0; k < 8; ++k)
    m.vertices.emplace_back(centre + Eigen::Vector3f((k & 1) ? h.x() : -h.x(),
                                                     (k & 2) ? h.y() : -h.y(),
                                                     (k & 4) ? h.z() : -h.z()));
  // Vertex k has bit 0 = +x, bit 1 = +y, bit 2 = +z.
  detail::add_quad(m, 0, 2, 3, 1);  // -z
  detail::add_quad(m, 4, 5, 7, 6);  // +z
  detail::add_quad(m, 0, 1, 5, 4);  // -y
  detail::add_quad(m, 2, 6, 7, 3);  // +y
  detail::add_quad(m, 0, 4, 6, 2);  // -x
  detail::add_quad(m, 1, 3, 7, 5);  // +x
  return m;
}

/// Surface of revolution about the z axis through `base`: profile points (radius, height) from
/// bottom to top; with `caps`, an end whose radius is positive is closed by a flat disc.
inline Mesh lathe_mesh(const Eigen::Vector3f& base,
                       const std::vector<std::pair<float, float>>& profile, int segments = 24,
                       bool caps = true) {
  if (profile.size() < 2 || segments < 3)
    throw std::invalid_argument("lathe_mesh: need 2 profile points and 3 segments");
  Mesh m;
  const int rings = static_cast<int>(profile.size());
  for (const auto& [r, z] : profile)
    for (int s = 0; s < segments; ++s) {
      const float a = detail::two_pi_f * static_cast<float>(s) / static_cast<float>(segments);
      m.vertices.emplace_back(base + Eigen::Vector3f(r * std::cos(a), r * std::sin(a), z));
    }
  for (int i = 0; i + 1 < rings; ++i)
    for (int s = 0; s < segments; ++s) {
      const int s1 = (s + 1) % segments;
      detail::add_quad(m, i * segments + s, i * segments + s1, (i + 1) * segments + s1,
                       (i + 1) * segments + s);
    }
  auto cap = [&](int ring, bool top) {
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(base +
                            Eigen::Vector3f(0, 0, profile[static_cast<std::size_t>(ring)].second));
    for (int s = 0; s < segments; ++s) {
      const int a = ring * segments + s, b = ring * segments + (s + 1) % segments;
      if (top)
        m.triangles.push_back({centre, a, b});
      else
        m.triangles.push_back({centre, b, a});
    }
  };
  if (caps && profile.front().first > 0) cap(0, false);
  if (caps && profile.back().first > 0) cap(rings - 1, true);
  return m;
}

/// Closed cone frustum (a cylinder when the radii agree) standing on `base`, axis +z.
inline Mesh frustum_mesh(const Eigen::Vector3f& base, float r_bottom, float r_top, float height,
                         int segments = 24) {
  return lathe_mesh(base, {{r_bottom, 0.0f}, {r_top, height}}, segments);
}
/// A closed cylinder mesh along z.
inline Mesh cylinder_mesh(const Eigen::Vector3f& base, float radius, float height,
                          int segments = 24) {
  return frustum_mesh(base, radius, radius, height, segments);
}

/// Cylinder between two points (legs, rods, handles at any angle).
inline Mesh rod_mesh(const Eigen::Vector3f& from, const Eigen::Vector3f& to, float radius,
                     int segments = 12) {
  const Eigen::Vector3f d = to - from;
  const float len = d.norm();
  Mesh m = cylinder_mesh(Eigen::Vector3f::Zero(), radius, len, segments);
  if (!(len > 0)) return m;
  // A right-handed frame (u, v, axis) by hand: Quaternion::FromTwoVectors would pull in an SVD
  // (and, with it, GCC 12's false AVX-512 warnings under the sanitizers).
  const Eigen::Vector3f axis = d / len;
  const Eigen::Vector3f helper =
      std::abs(axis.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  const Eigen::Vector3f u = axis.cross(helper).normalized(), v = axis.cross(u);
  Eigen::Matrix3f basis;
  basis << u, v, axis;
  for (auto& p : m.vertices) p = from + basis * p;
  return m;
}

/// Ellipsoid with the given centre and semi-axes.
inline Mesh ellipsoid_mesh(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii,
                           int rings = 12, int segments = 24) {
  std::vector<std::pair<float, float>> profile;
  for (int i = 0; i <= rings; ++i) {
    const float t = 3.14159265358979f * (static_cast<float>(i) / static_cast<float>(rings) - 0.5f);
    profile.emplace_back(i == 0 || i == rings ? 0.0f : std::cos(t), std::sin(t));
  }
  Mesh m = lathe_mesh(Eigen::Vector3f::Zero(), profile, segments);
  m.transform(Eigen::Translation3f(centre) * Eigen::Scaling(radii));
  return m;
}

/// Torus (or an arc of one) around the z axis: tube of radius `minor` at distance `major`,
/// swept over angles [from, to] radians; an open arc is closed by flat discs at its ends.
inline Mesh torus_mesh(const Eigen::Vector3f& centre, float major, float minor, float from = 0,
                       float to = detail::two_pi_f, int segments = 24, int sides = 10) {
  Mesh m;
  const bool closed = std::abs(to - from - detail::two_pi_f) < 1e-4f;
  const int rings = closed ? segments : segments + 1;
  for (int i = 0; i < rings; ++i) {
    const float a = from + (to - from) * static_cast<float>(i) / static_cast<float>(segments);
    for (int s = 0; s < sides; ++s) {
      const float b = detail::two_pi_f * static_cast<float>(s) / static_cast<float>(sides);
      const float r = major + minor * std::cos(b);
      m.vertices.emplace_back(
          centre + Eigen::Vector3f(r * std::cos(a), r * std::sin(a), minor * std::sin(b)));
    }
  }
  for (int i = 0; i < segments; ++i)
    for (int s = 0; s < sides; ++s) {
      const int i1 = (i + 1) % rings, s1 = (s + 1) % sides;
      detail::add_quad(m, i * sides + s, i1 * sides + s, i1 * sides + s1, i * sides + s1);
    }
  if (!closed)
    for (int end : {0, rings - 1})
      for (int s = 1; s + 1 < sides; ++s)
        m.triangles.push_back({end * sides, end * sides + s, end * sides + s + 1});
  return m;
}

}  // namespace lookaround
