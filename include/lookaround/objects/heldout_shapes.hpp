// Procedural shapes of the held-out object group, named after ModelNet-10's classes: furniture
// assembled from primitives whose proportions are drawn at random (z up, front towards +x).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lookaround/core/random.hpp"
#include "lookaround/objects/mesh.hpp"
#include "lookaround/objects/primitives.hpp"

namespace lookaround::shapes {

using V3 = Eigen::Vector3f;

/// Uniform float in [lo, hi) from the library's portable draw.
inline float draw(Rng& rng, double lo, double hi) {
  return static_cast<float>(uniform(rng, lo, hi));
}
inline bool coin(Rng& rng, double p_true) {
  return uniform01(rng) < p_true;
}

/// Four legs under a w x d rectangle centred at the origin, inset by `inset`, of height h.
inline void add_legs(Mesh& m, float w, float d, float h, float thick, float inset, bool round) {
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const V3 foot(sx * (w / 2 - inset), sy * (d / 2 - inset), 0);
      if (round)
        m.append(cylinder_mesh(foot, thick / 2, h, 10));
      else
        m.append(box_mesh(foot + V3(0, 0, h / 2), V3(thick, thick, h)));
    }
}

inline Mesh chair(Rng& rng) {
  const float w = draw(rng, 0.40, 0.60), d = draw(rng, 0.40, 0.60), h = draw(rng, 0.38, 0.50);
  const float t = draw(rng, 0.03, 0.07), leg = draw(rng, 0.03, 0.06), back = draw(rng, 0.35, 0.70);
  Mesh m;
  add_legs(m, d, w, h, leg, leg / 2, coin(rng, 0.4));
  m.append(box_mesh(V3(0, 0, h + t / 2), V3(d, w, t)));
  if (coin(rng, 0.5)) {
    m.append(box_mesh(V3(-d / 2 + t / 2, 0, h + t + back / 2), V3(t, w, back)));
  } else {  // slatted back: two posts and a top rail
    for (int s : {-1, 1})
      m.append(box_mesh(V3(-d / 2 + leg / 2, s * (w / 2 - leg / 2), h + t + back / 2),
                        V3(leg, leg, back)));
    m.append(box_mesh(V3(-d / 2 + leg / 2, 0, h + t + back * 0.8f), V3(leg, w, back * 0.3f)));
  }
  return m;
}

inline Mesh table(Rng& rng) {
  const float w = draw(rng, 0.8, 1.6), d = draw(rng, 0.5, 1.0), h = draw(rng, 0.65, 0.80);
  const float t = draw(rng, 0.03, 0.07);
  Mesh m;
  if (coin(rng, 0.3)) {  // round top on a pedestal
    const float r = draw(rng, 0.4, 0.7);
    m.append(cylinder_mesh(V3(0, 0, h - t), r, t, 32));
    m.append(cylinder_mesh(V3(0, 0, 0), draw(rng, 0.03, 0.08), h - t, 12));
    m.append(cylinder_mesh(V3(0, 0, 0), r * draw(rng, 0.4, 0.6), 0.04f, 24));
  } else {
    m.append(box_mesh(V3(0, 0, h - t / 2), V3(w, d, t)));
    add_legs(m, w, d, h - t, draw(rng, 0.04, 0.08), draw(rng, 0.03, 0.10), coin(rng, 0.3));
  }
  return m;
}

inline Mesh desk(Rng& rng) {
  const float w = draw(rng, 1.0, 1.6), d = draw(rng, 0.55, 0.8), h = draw(rng, 0.70, 0.78);
  const float t = draw(rng, 0.03, 0.05);
  Mesh m;
  m.append(box_mesh(V3(0, 0, h - t / 2), V3(d, w, t)));
  const float side = draw(rng, 0.03, 0.05);
  m.append(box_mesh(V3(0, w / 2 - side / 2, (h - t) / 2), V3(d, side, h - t)));
  if (coin(rng, 0.5)) {  // a drawer pedestal on one side
    const float pw = draw(rng, 0.35, 0.45);
    m.append(box_mesh(V3(0, -w / 2 + pw / 2, (h - t) / 2), V3(d, pw, h - t)));
  } else {
    m.append(box_mesh(V3(0, -w / 2 + side / 2, (h - t) / 2), V3(d, side, h - t)));
  }
  m.append(box_mesh(V3(-d / 2 + 0.02f, 0, h * 0.6f), V3(0.02f, w - 2 * side, h * 0.5f)));
  return m;
}

inline Mesh bed(Rng& rng) {
  const float l = draw(rng, 1.8, 2.2), w = draw(rng, 0.9, 1.8), h = draw(rng, 0.25, 0.40);
  const float mat = draw(rng, 0.15, 0.25), head = draw(rng, 0.5, 1.0);
  Mesh m;
  m.append(box_mesh(V3(0, 0, h / 2), V3(l, w, h)));
  m.append(box_mesh(V3(0.02f, 0, h + mat / 2), V3(l - 0.06f, w - 0.04f, mat)));
  m.append(box_mesh(V3(-l / 2 - 0.03f, 0, (h + head) / 2), V3(0.06f, w, h + head)));
  if (coin(rng, 0.5))
    m.append(box_mesh(V3(l / 2 + 0.03f, 0, (h + mat) * 0.6f), V3(0.06f, w, (h + mat) * 1.2f)));
  const int pillows = w > 1.3f ? 2 : 1;
  for (int k = 0; k < pillows; ++k) {
    const float y = pillows == 1 ? 0.0f : (k == 0 ? -w / 4 : w / 4);
    m.append(ellipsoid_mesh(V3(-l / 2 + 0.25f, y, h + mat + 0.05f),
                            V3(0.18f, w / pillows * 0.4f, 0.07f), 8, 16));
  }
  return m;
}

inline Mesh sofa(Rng& rng) {
  const float w = draw(rng, 1.4, 2.4), d = draw(rng, 0.75, 1.0), h = draw(rng, 0.35, 0.45);
  const float back = draw(rng, 0.35, 0.55), arm = draw(rng, 0.12, 0.25),
              arm_h = draw(rng, 0.15, 0.3);
  Mesh m;
  m.append(box_mesh(V3(0, 0, h / 2), V3(d, w, h)));
  m.append(box_mesh(V3(-d / 2 + 0.1f, 0, h + back / 2), V3(0.2f, w, back)));
  for (int s : {-1, 1})
    m.append(box_mesh(V3(0, s * (w / 2 + arm / 2), (h + arm_h) / 2), V3(d, arm, h + arm_h)));
  const int seats = w > 1.9f ? 3 : 2;
  for (int k = 0; k < seats; ++k)
    m.append(box_mesh(V3(0.08f, -w / 2 + w * (k + 0.5f) / seats, h + 0.05f),
                      V3(d - 0.22f, w / seats - 0.03f, 0.1f)));
  return m;
}

inline Mesh bathtub(Rng& rng) {
  const float l = draw(rng, 1.4, 1.9), w = draw(rng, 0.65, 0.9), h = draw(rng, 0.45, 0.6);
  const float t = draw(rng, 0.05, 0.09);
  Mesh m;  // an open box: floor and four walls
  m.append(box_mesh(V3(0, 0, t / 2), V3(l, w, t)));
  for (int s : {-1, 1}) {
    m.append(box_mesh(V3(s * (l / 2 - t / 2), 0, h / 2), V3(t, w, h)));
    m.append(box_mesh(V3(0, s * (w / 2 - t / 2), h / 2), V3(l - 2 * t, t, h)));
  }
  if (coin(rng, 0.5))  // a rim lip
    m.append(transformed(torus_mesh(V3::Zero(), 1.0f, 0.04f, 0, detail::two_pi_f, 32, 6),
                         Eigen::Affine3f(Eigen::Translation3f(0, 0, h) *
                                         Eigen::Scaling(V3(l / 2 - t / 2, w / 2 - t / 2, 1.0f)))));
  return m;
}

inline Mesh dresser(Rng& rng) {
  const float w = draw(rng, 0.8, 1.4), d = draw(rng, 0.4, 0.55), h = draw(rng, 0.7, 1.3);
  const int rows = 3 + uniform_int(rng, 3);
  const bool two_columns = coin(rng, 0.5);
  Mesh m;
  const float foot = draw(rng, 0.03, 0.1);
  add_legs(m, d, w, foot, 0.05f, 0.04f, false);
  m.append(box_mesh(V3(0, 0, foot + h / 2), V3(d, w, h)));
  const int cols = two_columns ? 2 : 1;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m.append(
          box_mesh(V3(d / 2 + 0.01f, -w / 2 + w * (c + 0.5f) / cols, foot + h * (r + 0.5f) / rows),
                   V3(0.02f, w / cols - 0.05f, h / rows - 0.04f)));
  return m;
}

inline Mesh monitor(Rng& rng) {
  const float w = draw(rng, 0.5, 0.75), h = draw(rng, 0.3, 0.45), t = draw(rng, 0.02, 0.08);
  const float neck = draw(rng, 0.08, 0.2);
  Mesh m;
  m.append(box_mesh(V3(0, 0, neck + h / 2), V3(t, w, h)));
  m.append(
      box_mesh(V3(-t / 2 - 0.02f, 0, neck * 0.5f + h * 0.25f), V3(0.03f, 0.06f, neck + h * 0.5f)));
  if (coin(rng, 0.5))
    m.append(cylinder_mesh(V3(-0.02f, 0, 0), draw(rng, 0.1, 0.16), 0.02f, 24));
  else
    m.append(box_mesh(V3(-0.02f, 0, 0.01f), V3(draw(rng, 0.15, 0.22), draw(rng, 0.2, 0.3), 0.02f)));
  return m;
}

inline Mesh night_stand(Rng& rng) {
  const float w = draw(rng, 0.4, 0.6), d = draw(rng, 0.35, 0.5), h = draw(rng, 0.4, 0.65);
  const float leg = draw(rng, 0.05, 0.15);
  Mesh m;
  add_legs(m, d, w, leg, 0.04f, 0.03f, coin(rng, 0.5));
  m.append(box_mesh(V3(0, 0, leg + h / 2), V3(d, w, h)));
  const int drawers = 1 + uniform_int(rng, 2);
  for (int k = 0; k < drawers; ++k)
    m.append(box_mesh(V3(d / 2 + 0.01f, 0, leg + h - h * (k + 0.5f) / 3),
                      V3(0.02f, w - 0.06f, h / 3 - 0.04f)));
  return m;
}

inline Mesh toilet(Rng& rng) {
  const float r = draw(rng, 0.17, 0.22), bowl_h = draw(rng, 0.35, 0.42);
  Mesh m;
  m.append(frustum_mesh(V3(0.05f, 0, 0), r * 0.6f, r * 0.7f, bowl_h * 0.6f, 20));
  m.append(transformed(lathe_mesh(V3::Zero(),
                                  {{0.0f, 0.0f},
                                   {0.7f, 0.05f},
                                   {1.0f, 0.6f},
                                   {1.05f, 1.0f},
                                   {0.85f, 1.0f},
                                   {0.75f, 0.5f},
                                   {0.0f, 0.45f}},
                                  24),
                       Eigen::Affine3f(Eigen::Translation3f(0.1f, 0, bowl_h * 0.55f) *
                                       Eigen::Scaling(V3(r * 1.3f, r, bowl_h * 0.45f)))));
  const float tank_h = draw(rng, 0.3, 0.45), tank_w = draw(rng, 0.35, 0.5);
  m.append(box_mesh(V3(-r - 0.05f, 0, bowl_h + tank_h / 2 - 0.05f), V3(0.18f, tank_w, tank_h)));
  if (coin(rng, 0.6))  // an open lid standing against the tank
    m.append(box_mesh(V3(-r + 0.06f, 0, bowl_h + r), V3(0.02f, r * 1.8f, 2 * r * 1.1f)));
  return m;
}

}  // namespace lookaround::shapes
