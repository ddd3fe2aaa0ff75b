// Procedural shapes of the training object group, named after ModelNet-40 classes outside
// ModelNet-10: vessels, vehicles and household things with random proportions (z up).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "lookaround/objects/heldout_shapes.hpp"

namespace lookaround::shapes {

using Profile = std::vector<std::pair<float, float>>;

/// An open vessel of the given outer profile (radius, height from the bottom up) and wall
/// thickness: up the outside, over the rim, down the inside to a floor `wall` thick.
inline Mesh vessel(const Profile& outer, float wall, int segments = 24) {
  Profile p{{0.0f, 0.0f}};
  for (const auto& q : outer) p.push_back(q);
  for (auto it = outer.rbegin(); it != outer.rend(); ++it)
    p.emplace_back(std::max(0.01f, it->first - wall), std::max(wall, it->second));
  p.emplace_back(0.0f, wall);
  return lathe_mesh(V3::Zero(), p, segments);
}

inline Eigen::Affine3f about_x(float degrees, const V3& at) {
  return Eigen::Translation3f(at) * Eigen::AngleAxisf(degrees * 3.14159265f / 180, V3::UnitX());
}

inline Mesh airplane(Rng& rng) {
  const float len = draw(rng, 1.6, 2.2), body = draw(rng, 0.09, 0.15), span = draw(rng, 1.4, 2.2);
  const float chord = draw(rng, 0.25, 0.45), wing_x = draw(rng, -0.1, 0.2);
  Mesh m = ellipsoid_mesh(V3::Zero(), V3(len / 2, body, body), 10, 16);
  m.append(box_mesh(V3(wing_x, 0, -body * 0.3f), V3(chord, span, 0.03f)));
  m.append(box_mesh(V3(-len / 2 + 0.12f, 0, body + 0.12f), V3(0.2f, 0.02f, 0.3f)));
  m.append(box_mesh(V3(-len / 2 + 0.12f, 0, 0.02f), V3(0.16f, span * 0.35f, 0.02f)));
  if (coin(rng, 0.6))  // engines under the wings
    for (int s : {-1, 1})
      m.append(transformed(cylinder_mesh(V3::Zero(), 0.05f, 0.25f, 12),
                           Eigen::Affine3f(Eigen::Translation3f(wing_x + 0.1f, s * span * 0.25f,
                                                                -body * 0.3f - 0.07f) *
                                           Eigen::AngleAxisf(-1.5708f, V3::UnitY()))));
  return m;
}

inline Mesh bench(Rng& rng) {
  const float w = draw(rng, 1.2, 2.0), d = draw(rng, 0.3, 0.45), h = draw(rng, 0.4, 0.5);
  Mesh m;
  m.append(box_mesh(V3(0, 0, h), V3(d, w, 0.05f)));
  for (int s : {-1, 1}) m.append(box_mesh(V3(0, s * (w / 2 - 0.1f), h / 2), V3(d, 0.05f, h)));
  if (coin(rng, 0.5)) {
    const float back = draw(rng, 0.3, 0.5);
    m.append(box_mesh(V3(-d / 2, 0, h + back / 2 + 0.05f), V3(0.04f, w, back * 0.6f)));
    for (int s : {-1, 1})
      m.append(box_mesh(V3(-d / 2, s * (w / 2 - 0.1f), h + back / 2), V3(0.05f, 0.05f, back)));
  }
  return m;
}

inline Mesh bookshelf(Rng& rng) {
  const float w = draw(rng, 0.6, 1.2), d = draw(rng, 0.25, 0.4), h = draw(rng, 1.0, 2.0);
  const float t = 0.03f;
  const int shelves = 2 + uniform_int(rng, 4);
  Mesh m;
  for (int s : {-1, 1}) m.append(box_mesh(V3(0, s * (w / 2 - t / 2), h / 2), V3(d, t, h)));
  m.append(box_mesh(V3(-d / 2 + t / 2, 0, h / 2), V3(t, w, h)));
  for (int k = 0; k <= shelves + 1; ++k)
    m.append(box_mesh(V3(0, 0, t / 2 + (h - t) * k / (shelves + 1)), V3(d, w - 2 * t, t)));
  return m;
}

inline Mesh bottle(Rng& rng) {
  const float r = draw(rng, 0.25, 0.4), body = draw(rng, 0.8, 1.4), neck = draw(rng, 0.06, 0.12);
  const float neck_h = draw(rng, 0.25, 0.5), shoulder = draw(rng, 0.1, 0.3);
  return lathe_mesh(V3::Zero(),
                    {{r * 0.9f, 0.0f},
                     {r, 0.05f},
                     {r, body},
                     {neck * 1.2f, body + shoulder},
                     {neck, body + shoulder + neck_h},
                     {neck * 1.2f, body + shoulder + neck_h + 0.03f}},
                    24);
}

inline Mesh bowl(Rng& rng) {
  const float r = draw(rng, 0.5, 0.8), h = draw(rng, 0.25, 0.45), foot = draw(rng, 0.2, 0.35);
  return vessel({{r * foot, 0.0f}, {r * 0.7f, h * 0.35f}, {r * 0.92f, h * 0.75f}, {r, h}},
                draw(rng, 0.03, 0.06), 28);
}

inline Mesh car(Rng& rng) {
  const float l = draw(rng, 1.6, 2.2), w = draw(rng, 0.7, 0.9), h = draw(rng, 0.3, 0.45);
  const float wheel = draw(rng, 0.14, 0.2), cabin = draw(rng, 0.4, 0.6);
  Mesh m;
  m.append(box_mesh(V3(0, 0, wheel + h / 2), V3(l, w, h)));
  m.append(
      box_mesh(V3(draw(rng, -0.2, 0.1), 0, wheel + h + 0.15f), V3(l * cabin, w * 0.85f, 0.3f)));
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      m.append(transformed(cylinder_mesh(V3::Zero(), wheel, 0.12f, 16),
                           about_x(sy * 90.0f, V3(sx * l * 0.33f, sy * w / 2, wheel))));
  return m;
}

inline Mesh cone(Rng& rng) {
  const float r = draw(rng, 0.2, 0.4), h = draw(rng, 0.6, 1.2);
  Mesh m = frustum_mesh(V3(0, 0, 0.04f), r, r * draw(rng, 0.02, 0.15), h, 24);
  if (coin(rng, 0.6)) m.append(box_mesh(V3(0, 0, 0.02f), V3(2.4f * r, 2.4f * r, 0.04f)));
  return m;
}

inline Mesh cup(Rng& rng) {
  const float r = draw(rng, 0.3, 0.45), h = draw(rng, 0.6, 1.0);
  Mesh m = vessel({{r * draw(rng, 0.75, 1.0), 0.0f}, {r, h}}, draw(rng, 0.03, 0.05));
  if (coin(rng, 0.8)) {  // a handle: half a torus in the x-z plane
    const float hr = h * draw(rng, 0.2, 0.3);
    m.append(transformed(torus_mesh(V3::Zero(), hr, 0.035f, -1.5708f, 1.5708f, 12, 8),
                         about_x(90, V3(r - 0.02f, 0, h * 0.55f))));
  }
  return m;
}

inline Mesh flower_pot(Rng& rng) {
  const float r = draw(rng, 0.3, 0.45), h = draw(rng, 0.4, 0.7);
  Mesh m = vessel({{r * 0.7f, 0.0f}, {r, h}, {r * 1.08f, h + 0.03f}}, 0.04f);
  const int leaves = 2 + uniform_int(rng, 3);
  for (int k = 0; k < leaves; ++k) {
    const float a = 6.2832f * k / leaves + draw(rng, 0, 0.5), s = draw(rng, 0.15, 0.3);
    m.append(ellipsoid_mesh(V3(0.4f * r * std::cos(a), 0.4f * r * std::sin(a), h + s),
                            V3(s, s, s * 1.4f), 8, 12));
  }
  return m;
}

inline Mesh guitar(Rng& rng) {
  const float lower = draw(rng, 0.3, 0.4), upper = lower * draw(rng, 0.7, 0.85);
  const float t = draw(rng, 0.08, 0.12), neck = draw(rng, 0.9, 1.2);
  Mesh m;  // lying on its back, neck along +x
  m.append(ellipsoid_mesh(V3(0, 0, 0), V3(lower, lower, t), 8, 24));
  m.append(ellipsoid_mesh(V3(lower * 1.2f, 0, 0), V3(upper, upper, t), 8, 24));
  m.append(box_mesh(V3(lower * 1.2f + neck / 2, 0, t * 0.5f), V3(neck, 0.07f, 0.04f)));
  m.append(box_mesh(V3(lower * 1.2f + neck + 0.1f, 0, t * 0.5f), V3(0.2f, 0.1f, 0.03f)));
  return m;
}

inline Mesh lamp(Rng& rng) {
  const float base = draw(rng, 0.15, 0.3), pole = draw(rng, 0.5, 1.4);
  const float shade_r = draw(rng, 0.2, 0.4), shade_h = draw(rng, 0.2, 0.4);
  Mesh m = cylinder_mesh(V3::Zero(), base, 0.05f, 24);
  m.append(cylinder_mesh(V3(0, 0, 0.05f), 0.025f, pole, 10));
  // An open shade: a thin-walled frustum, wide at the bottom.
  m.append(lathe_mesh(V3(0, 0, pole),
                      {{shade_r, 0.0f},
                       {shade_r * 0.55f, shade_h},
                       {shade_r * 0.55f - 0.02f, shade_h},
                       {shade_r - 0.02f, 0.0f}},
                      24, false));
  return m;
}

inline Mesh stool(Rng& rng) {
  const float r = draw(rng, 0.18, 0.25), h = draw(rng, 0.45, 0.8), splay = draw(rng, 1.0, 1.5);
  const int legs = 3 + uniform_int(rng, 2);
  Mesh m = cylinder_mesh(V3(0, 0, h), r, 0.05f, 24);
  for (int k = 0; k < legs; ++k) {
    const float a = 6.2832f * k / legs;
    const V3 dir(std::cos(a), std::sin(a), 0);
    m.append(rod_mesh(dir * r * splay + V3(0, 0, 0), dir * r * 0.7f + V3(0, 0, h), 0.022f, 8));
  }
  return m;
}

inline Mesh tent(Rng& rng) {
  const float w = draw(rng, 0.8, 1.6), h = draw(rng, 0.6, 1.2);
  if (coin(rng, 0.5))  // a pyramid: a frustum of four sides meeting at the top
    return transformed(frustum_mesh(V3::Zero(), w / 1.4142f, 0.0f, h, 4),
                       Eigen::Affine3f(Eigen::AngleAxisf(0.7854f, V3::UnitZ())));
  const float l = draw(rng, 1.2, 2.0);  // a ridge tent: a triangular prism along x
  Mesh m;
  m.vertices = {V3(-l / 2, -w / 2, 0), V3(-l / 2, w / 2, 0), V3(-l / 2, 0, h),
                V3(l / 2, -w / 2, 0),  V3(l / 2, w / 2, 0),  V3(l / 2, 0, h)};
  m.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 3, 5}, {0, 5, 2},
                 {1, 2, 5}, {1, 5, 4}, {0, 1, 4}, {0, 4, 3}};
  return m;
}

inline Mesh vase(Rng& rng) {
  const float r = draw(rng, 0.2, 0.35), h = draw(rng, 0.9, 1.5);
  const float belly = draw(rng, 1.1, 1.6), waist = draw(rng, 0.4, 0.7), lip = draw(rng, 0.7, 1.1);
  const float at = draw(rng, 0.25, 0.45);
  return vessel({{r, 0.0f}, {r * belly, h * at}, {r * waist, h * 0.8f}, {r * lip, h}}, 0.03f, 24);
}

}  // namespace lookaround::shapes
