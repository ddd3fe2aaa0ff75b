// GraphSaliency: graph-based visual saliency (Harel, Koch & Perona 2006) of one view, simplified
// to one coarse scale: feature maps -> activation chain -> normalisation chain -> saliency map.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::saliency {

/// How a view's saliency map becomes the one number that ranks views.
enum class ViewScore {
  peak,  ///< the map's maximum: one conspicuous spot makes a view salient
  mean,  ///< the map's mean: the view's total activation
};

/// The saliency map's scales and chains.
struct SaliencyOptions {
  int map_side = 8;          ///< coarse map side (block means); views smaller than this keep theirs
  double sigma = 0.15;       ///< proximity Gaussian's sigma as a fraction of map_side (as in GBVS)
  double offset = 1.0 / 32;  ///< dissimilarity |log(offset + a) - log(offset + b)|: finite at 0
  bool orientation = true;   ///< add four gradient-orientation maps (0, 45, 90, 135 degrees)
  ViewScore score = ViewScore::peak;
};

/// A coarse saliency map (side x side, row-major) and its score.
struct SaliencyMap {
  int side = 0;
  std::vector<double> values;
  double score = 0;
};

/// Stationary distribution of the row-stochastic n x n matrix P (row-major) by power iteration.
/// The chains below are reversible, so GraphSaliency uses their closed forms; this is the
/// definition they are checked against.
inline std::vector<double> stationary_distribution(const std::vector<double>& P, int n,
                                                   int iterations = 2000) {
  if (n <= 0 || P.size() != static_cast<std::size_t>(n) * n)
    throw std::invalid_argument("stationary_distribution: P must be n x n");
  std::vector<double> pi(static_cast<std::size_t>(n), 1.0 / n), next(pi.size());
  for (int it = 0; it < iterations; ++it) {
    std::fill(next.begin(), next.end(), 0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        next[static_cast<std::size_t>(j)] +=
            pi[static_cast<std::size_t>(i)] * P[static_cast<std::size_t>(i) * n + j];
    pi.swap(next);
  }
  return pi;
}

/// Graph-based visual saliency (Harel et al. 2006) of one view.
class GraphSaliency {
 public:
  explicit GraphSaliency(SaliencyOptions options = {}) : o_(options) {
    if (o_.map_side < 1) throw std::invalid_argument("GraphSaliency: map_side must be >= 1");
    if (!(o_.sigma > 0)) throw std::invalid_argument("GraphSaliency: sigma must be positive");
    if (!(o_.offset > 0)) throw std::invalid_argument("GraphSaliency: offset must be positive");
  }
  const SaliencyOptions& options() const { return o_; }

  /// Map side used for an height x width view.
  int side_for(int height, int width) const { return std::min({o_.map_side, height, width}); }

  /// Feature maps of a view of `channels` x height x width values in [0, 1] (channel-major),
  /// each side x side, in groups whose maps are averaged: {intensity}, {red-green,
  /// blue-yellow} (3 channels), {orientations}.
  std::vector<std::vector<std::vector<double>>> features(const double* view, int channels,
                                                         int height, int width) const {
    check(view, channels, height, width);
    const int hw = height * width;
    std::vector<double> intensity(static_cast<std::size_t>(hw), 0.0);
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < hw; ++k) intensity[static_cast<std::size_t>(k)] += view[c * hw + k];
    for (double& v : intensity) v /= channels;
    std::vector<std::vector<std::vector<double>>> groups;
    groups.push_back({coarse(intensity, height, width)});
    if (channels >= 3) {
      // Opponency as in GBVS: |R - G| and |B - min(R, G)| over max(R, G, B), dark pixels damped.
      std::vector<double> rg(static_cast<std::size_t>(hw)), by(rg.size());
      for (int k = 0; k < hw; ++k) {
        const double r = view[k], g = view[hw + k], b = view[2 * hw + k];
        const double m = std::max({r, g, b, 0.1});
        rg[static_cast<std::size_t>(k)] = std::abs(r - g) / m;
        by[static_cast<std::size_t>(k)] = std::abs(b - std::min(r, g)) / m;
      }
      groups.push_back({coarse(rg, height, width), coarse(by, height, width)});
    }
    if (o_.orientation) {
      std::vector<std::vector<double>> orient(4, std::vector<double>(static_cast<std::size_t>(hw)));
      const double c45 = std::sqrt(0.5);
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
          auto at = [&](int yy, int xx) {
            yy = std::clamp(yy, 0, height - 1), xx = std::clamp(xx, 0, width - 1);
            return intensity[static_cast<std::size_t>(yy * width + xx)];
          };
          const double gx = 0.5 * (at(y, x + 1) - at(y, x - 1));
          const double gy = 0.5 * (at(y + 1, x) - at(y - 1, x));
          const auto k = static_cast<std::size_t>(y * width + x);
          orient[0][k] = std::abs(gx);
          orient[1][k] = std::abs(c45 * (gx + gy));
          orient[2][k] = std::abs(gy);
          orient[3][k] = std::abs(c45 * (gx - gy));
        }
      std::vector<std::vector<double>> maps;
      for (const auto& m : orient) maps.push_back(coarse(m, height, width));
      groups.push_back(std::move(maps));
    }
    return groups;
  }

  /// Activation of one side x side feature map: the stationary distribution of the chain on
  /// the fully connected graph with w(i, j) = |log(offset + M_i) - log(offset + M_j)| F(i, j),
  /// F the spatial Gaussian. w is symmetric, so that distribution is each node's share of the
  /// total weight; it is scaled by the mean weight so that views stay comparable (GBVS compares
  /// locations inside one image; here views are ranked against each other).
  std::vector<double> activation(const std::vector<double>& map, int side) const {
    const int n = side * side;
    const std::vector<double>& F = proximity(side);
    std::vector<double> logs(map.size()), degree(map.size(), 0.0);
    for (std::size_t i = 0; i < map.size(); ++i) logs[i] = std::log(o_.offset + map[i]);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const auto ij = static_cast<std::size_t>(i) * n + j;
        const double w =
            std::abs(logs[static_cast<std::size_t>(i)] - logs[static_cast<std::size_t>(j)]) * F[ij];
        degree[static_cast<std::size_t>(i)] += w;
      }
    // pi_i = degree_i / total, times the mean weight total / n^2: the total cancels.
    for (double& d : degree) d /= static_cast<double>(n) * n;
    return degree;
  }

  /// Normalisation of an activation map: the chain with w(i, j) = A_j F(i, j) concentrates mass
  /// on a few strong locations. It is reversible with stationary distribution proportional to
  /// A_i sum_j F(i, j) A_j; the result keeps the activation's total mass.
  std::vector<double> normalise(const std::vector<double>& act, int side) const {
    const int n = side * side;
    const std::vector<double>& F = proximity(side);
    std::vector<double> out(act.size(), 0.0);
    double mass = 0, z = 0;
    for (int i = 0; i < n; ++i) {
      double s = 0;
      for (int j = 0; j < n; ++j)
        s += F[static_cast<std::size_t>(i) * n + j] * act[static_cast<std::size_t>(j)];
      out[static_cast<std::size_t>(i)] = act[static_cast<std::size_t>(i)] * s;
      mass += act[static_cast<std::size_t>(i)];
      z += out[static_cast<std::size_t>(i)];
    }
    for (double& v : out) v = z > 0 ? v * mass / z : 0.0;
    return out;
  }

  /// The saliency map of a view (values in [0, 1], channel-major C x H x W) and its score.
  SaliencyMap operator()(const double* view, int channels, int height, int width) const {
    const int side = side_for(height, width);
    SaliencyMap out;
    out.side = side;
    out.values.assign(static_cast<std::size_t>(side) * side, 0.0);
    for (const auto& group : features(view, channels, height, width)) {
      for (const auto& map : group) {
        const std::vector<double> n = normalise(activation(map, side), side);
        for (std::size_t k = 0; k < n.size(); ++k)
          out.values[k] += n[k] / static_cast<double>(group.size());
      }
    }
    if (o_.score == ViewScore::peak) {
      out.score = *std::max_element(out.values.begin(), out.values.end());
    } else {
      double s = 0;
      for (double v : out.values) s += v;
      out.score = s / static_cast<double>(out.values.size());
    }
    return out;
  }

  /// F(i, j) = exp(-|p_i - p_j|^2 / (2 sigma^2)) on the side x side grid (cached per side).
  const std::vector<double>& proximity(int side) const {
    if (side != proximity_side_) {
      const int n = side * side;
      const double s = o_.sigma * side;
      proximity_.assign(static_cast<std::size_t>(n) * n, 0.0);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double dy = i / side - j / side, dx = i % side - j % side;
          proximity_[static_cast<std::size_t>(i) * n + j] =
              std::exp(-(dx * dx + dy * dy) / (2 * s * s));
        }
      proximity_side_ = side;
    }
    return proximity_;
  }

 private:
  void check(const double* view, int channels, int height, int width) const {
    if (!view || channels < 1 || height < 1 || width < 1)
      throw std::invalid_argument("GraphSaliency: bad view (" + std::to_string(channels) + " x " +
                                  std::to_string(height) + " x " + std::to_string(width) + ")");
    for (std::size_t k = 0; k < static_cast<std::size_t>(channels) * height * width; ++k)
      if (!std::isfinite(view[k]))
        throw std::invalid_argument("GraphSaliency: the view holds a non-finite value");
  }
  // Block means down to side x side (blocks of floor boundaries, so any size works).
  std::vector<double> coarse(const std::vector<double>& full, int height, int width) const {
    const int side = side_for(height, width);
    std::vector<double> out(static_cast<std::size_t>(side) * side, 0.0);
    for (int u = 0; u < side; ++u)
      for (int v = 0; v < side; ++v) {
        const int y0 = u * height / side, y1 = (u + 1) * height / side;
        const int x0 = v * width / side, x1 = (v + 1) * width / side;
        double s = 0;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) s += full[static_cast<std::size_t>(y * width + x)];
        out[static_cast<std::size_t>(u * side + v)] = s / ((y1 - y0) * (x1 - x0));
      }
    return out;
  }

  SaliencyOptions o_;
  // The proximity table is a cache: one GraphSaliency per thread.
  mutable std::vector<double> proximity_;
  mutable int proximity_side_ = 0;
};

}  // namespace lookaround::saliency
