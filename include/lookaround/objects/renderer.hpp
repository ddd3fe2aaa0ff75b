// Renderer: a software rasterizer that renders an object's grayscale viewgrid — perspective
// camera on the viewing sphere, z-buffer, Lambert + ambient shading from one light, supersampling.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/parallel.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/objects/mesh.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

// Conventions (world frame: z up, the object centred at the origin inside the unit sphere):
// - A direction at elevation e and azimuth a is (cos e cos a, cos e sin a, sin e). Elevation +90
//   is straight above, so the camera at +90 looks down and sees the object's top. Azimuth grows
//   counter-clockwise seen from above (from +x towards +y).
// - The camera sits at that direction times RenderOptions::distance and looks at the origin.
//   Its image "up" is the direction of increasing elevation on the sphere, so at elevation 0 the
//   world's z axis points to row 0; row 0 is the top of the image.
// - Views are 1 x H x W grayscale uint8, row-major, background 0.

/// A directional light, shining from the given direction (elevation, azimuth in degrees,
/// fixed in the object's frame).
struct Light {
  double elevation_deg = 45.0;
  double azimuth_deg = 0.0;
};

/// The software renderer's camera, light and supersampling.
struct RenderOptions {
  double distance = 3.0;  ///< camera distance from the centre, in unit-sphere radii (> 1)
  double fov_deg = 42.0;  ///< full field of view across the shorter image side
  int supersample = 3;    ///< samples per pixel along each axis (anti-aliasing)
  double ambient = 0.12;  ///< intensity of a face turned away from the light
  double diffuse = 0.88;  ///< added intensity of a face facing the light squarely

  void validate() const {
    if (!(distance > 1.0) || !(fov_deg > 0.0 && fov_deg < 170.0) || supersample < 1 ||
        supersample > 16 || !(ambient >= 0.0) || !(diffuse >= 0.0) ||
        ambient + diffuse > 1.0 + 1e-9)
      throw std::invalid_argument(
          "RenderOptions: need distance > 1, 0 < fov < 170, supersample in 1..16, ambient and "
          "diffuse >= 0 with ambient + diffuse <= 1");
  }
};

/// Unit vector at (elevation, azimuth) degrees, per the conventions above.
inline Eigen::Vector3d sphere_direction(double elevation_deg, double azimuth_deg) {
  const double e = elevation_deg * 3.14159265358979323846 / 180.0;
  const double a = azimuth_deg * 3.14159265358979323846 / 180.0;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

/// A camera on the viewing sphere looking at the origin.
struct Camera {
  Eigen::Vector3d position, forward, right, up;

  static Camera on_sphere(double elevation_deg, double azimuth_deg, double distance) {
    const double e = elevation_deg * 3.14159265358979323846 / 180.0;
    const double a = azimuth_deg * 3.14159265358979323846 / 180.0;
    Camera c;
    c.position = distance * sphere_direction(elevation_deg, azimuth_deg);
    c.forward = -c.position / distance;
    // d(position)/d(elevation): well defined at the poles too, unlike a fixed world "up".
    c.up = {-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e)};
    c.right = c.forward.cross(c.up);
    return c;
  }

  /// Image position (column, row; pixel centres at +0.5) of a world point in a height x width
  /// view rendered with this camera and field of view, as the renderer maps it.
  Eigen::Vector2d project(const Eigen::Vector3d& point, int height, int width,
                          double fov_deg) const {
    const double focal = 0.5 * std::min(height, width) / std::tan(fov_deg * 3.14159265358979 / 360);
    const Eigen::Vector3d p = point - position;
    const double z = p.dot(forward);
    return {0.5 * width + focal * p.dot(right) / z, 0.5 * height - focal * p.dot(up) / z};
  }
};

/// Renders views of meshes; holds the scratch buffers, so keep one per thread and reuse it.
class Renderer {
 public:
  explicit Renderer(RenderOptions options = {}) : opt_(options) { opt_.validate(); }
  const RenderOptions& options() const { return opt_; }

  /// Renders one height x width view into `out` (height * width bytes).
  void render(const Mesh& mesh, const Camera& cam, const Light& light, int height, int width,
              std::uint8_t* out) {
    prepare(mesh, light);
    render_prepared(mesh, cam, height, width, out);
  }

  /// Renders every view of a viewgrid of geometry G (1 channel) into G::grid_size bytes, laid
  /// out (N, M, 1, H, W): the camera at G::elevation_deg(i), G::azimuth_deg(j).
  template <ViewgridGeometry G>
  void render_viewgrid(const Mesh& mesh, const Light& light, std::uint8_t* out) {
    static_assert(G::channels == 1, "render_viewgrid: object views are grayscale (1 channel)");
    prepare(mesh, light);
    for (int i = 0; i < G::elevations; ++i)
      for (int j = 0; j < G::azimuths; ++j)
        render_prepared(mesh,
                        Camera::on_sphere(G::elevation_deg(i), G::azimuth_deg(j), opt_.distance),
                        G::height, G::width,
                        out + static_cast<std::size_t>(G::view_index(i, j)) * G::view_size);
  }

 private:
  struct ScreenVertex {
    float x, y, w;  // pixel coordinates in the supersampled image, w = 1/depth (0: behind)
  };

  void render_prepared(const Mesh& mesh, const Camera& cam, int height, int width,
                       std::uint8_t* out) {
    if (height < 1 || width < 1 || height > 8192 || width > 8192)
      throw std::invalid_argument("Renderer: view size " + std::to_string(height) + "x" +
                                  std::to_string(width) + " is out of range 1..8192");
    const int s = opt_.supersample, hs = height * s, ws = width * s;
    depth_.assign(static_cast<std::size_t>(hs) * ws, 0.0f);  // 1/z; 0 = nothing drawn
    shade_.assign(static_cast<std::size_t>(hs) * ws, 0.0f);
    const double focal = 0.5 * std::min(hs, ws) / std::tan(opt_.fov_deg * 3.14159265358979 / 360);
    screen_.resize(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Eigen::Vector3d p = mesh.vertices[i].cast<double>() - cam.position;
      const double z = p.dot(cam.forward);
      screen_[i] = {static_cast<float>(0.5 * ws + focal * p.dot(cam.right) / z),
                    static_cast<float>(0.5 * hs - focal * p.dot(cam.up) / z),
                    static_cast<float>(z > near_ ? 1.0 / z : 0.0)};
    }
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
      const auto& t = mesh.triangles[k];
      // Two-sided: shade the side the camera sees (CAD meshes are often wound inconsistently).
      const Eigen::Vector3d v0 = mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>();
      const bool front = normals_[k].dot(cam.position - v0) >= 0;
      const float lambert = std::max(0.0f, front ? n_dot_l_[k] : -n_dot_l_[k]);
      raster(screen_[static_cast<std::size_t>(t[0])], screen_[static_cast<std::size_t>(t[1])],
             screen_[static_cast<std::size_t>(t[2])],
             static_cast<float>(opt_.ambient + opt_.diffuse * lambert), hs, ws);
    }
    const float scale = 255.0f / static_cast<float>(s * s);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        float sum = 0;
        for (int dy = 0; dy < s; ++dy)
          for (int dx = 0; dx < s; ++dx)
            sum += shade_[static_cast<std::size_t>(y * s + dy) * ws + x * s + dx];
        out[y * width + x] = static_cast<std::uint8_t>(std::min(255.0f, sum * scale + 0.5f));
      }
  }

  void prepare(const Mesh& mesh, const Light& light) {
    // Face normals and n.l depend on the mesh and the light only: once per viewgrid.
    mesh.validate();
    const Eigen::Vector3d l = sphere_direction(light.elevation_deg, light.azimuth_deg);
    normals_.resize(mesh.triangles.size());
    n_dot_l_.resize(mesh.triangles.size());
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
      normals_[k] = triangle_normal(mesh, k).cast<double>();
      n_dot_l_[k] = static_cast<float>(normals_[k].dot(l));
    }
  }

  void raster(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, float value,
              int hs, int ws) {
    if (a.w <= 0 || b.w <= 0 || c.w <= 0) return;  // crosses the camera plane: not drawn
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (!(std::abs(area) > 1e-12f)) return;
    // Samples sit at pixel centres (x + 0.5, y + 0.5): visit only those inside the bounds.
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}) - 0.5f)));
    const int x1 = std::min(ws - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}) - 0.5f)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}) - 0.5f)));
    const int y1 = std::min(hs - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}) - 0.5f)));
    if (x0 > x1 || y0 > y1) return;
    const float inv = 1.0f / area;
    // Barycentric weights are affine in the sample position: exact at each row's first sample,
    // then stepped along the row.
    const float dwa = (b.y - c.y) * inv, dwb = (c.y - a.y) * inv;
    const float dw = dwa * (a.w - c.w) + dwb * (b.w - c.w);
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y) + 0.5f, px = static_cast<float>(x0) + 0.5f;
      float wa = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) * inv;
      float wb = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) * inv;
      float w = wa * (a.w - c.w) + wb * (b.w - c.w) + c.w;  // 1/z is linear in screen space
      float* depth = depth_.data() + static_cast<std::size_t>(y) * ws;
      float* shade = shade_.data() + static_cast<std::size_t>(y) * ws;
      for (int x = x0; x <= x1; ++x, wa += dwa, wb += dwb, w += dw) {
        if (wa < 0 || wb < 0 || wa + wb > 1.0f) continue;
        if (w > depth[x]) {
          depth[x] = w;
          shade[x] = value;
        }
      }
    }
  }

  RenderOptions opt_;
  double near_ = 1e-3;
  std::vector<float> depth_, shade_;
  std::vector<ScreenVertex> screen_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<float> n_dot_l_;
};

/// Renders one viewgrid per mesh, mesh k lit by lights[k], in parallel over the worker threads
/// (lookaround::parallel_for; each thread owns a Renderer). The result does not depend on the
/// thread count.
template <ViewgridGeometry G>
ViewgridBatch<G, std::uint8_t> render_viewgrids(const std::vector<Mesh>& meshes,
                                                const std::vector<Light>& lights,
                                                const RenderOptions& options = {}) {
  if (meshes.size() != lights.size())
    throw std::invalid_argument("render_viewgrids: " + std::to_string(meshes.size()) +
                                " meshes but " + std::to_string(lights.size()) + " lights");
  options.validate();
  ViewgridBatch<G, std::uint8_t> out(meshes.size());
  parallel_for(0, static_cast<std::ptrdiff_t>(meshes.size()),
               [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
                 Renderer r(options);
                 for (std::ptrdiff_t k = lo; k < hi; ++k)
                   r.render_viewgrid<G>(meshes[static_cast<std::size_t>(k)],
                                        lights[static_cast<std::size_t>(k)],
                                        out.data() + static_cast<std::size_t>(k) * G::grid_size);
               });
  return out;
}

}  // namespace lookaround
