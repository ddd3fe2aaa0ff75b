// Pose estimation from a reconstruction: the pose of a reference view is that of the nearest view
// (l2) of the agent's own reconstructed viewgrid; errors are absolute angles in degrees, the
// azimuth's wrapping around the circle.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lookaround/geometry/action_space.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround::transfer {

/// Absolute errors of one pose estimate, degrees.
struct PoseError {
  double elevation_deg = 0;
  double azimuth_deg = 0;
};

/// The angular errors of predicting grid pose `predicted` when the truth is `truth` (both in one
/// frame): |elevation difference| and the shorter way round between the azimuths.
template <ViewgridGeometry G>
PoseError pose_error(GridPosition predicted, GridPosition truth) {
  PoseError e;
  e.elevation_deg =
      std::abs(G::elevation_deg(predicted.elevation) - G::elevation_deg(truth.elevation));
  const int steps = ((predicted.azimuth - truth.azimuth) % G::azimuths + G::azimuths) % G::azimuths;
  const int shorter = steps <= G::azimuths - steps ? steps : G::azimuths - steps;
  e.azimuth_deg = 360.0 * shorter / G::azimuths;
  return e;
}

/// The view of `reconstruction` (N*M*C*H*W values) nearest to `reference` (C*H*W) by l2; ties go
/// to the lowest view index.
template <ViewgridGeometry G, class S>
GridPosition nearest_view(const S* reconstruction, const S* reference) {
  using Views = Eigen::Map<const Eigen::Matrix<S, G::views, G::view_size, Eigen::RowMajor>>;
  using View = Eigen::Map<const Eigen::Matrix<S, 1, G::view_size>>;
  const Views rec(reconstruction);
  const View ref(reference);
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int v = 0; v < G::views; ++v) {
    const double d = static_cast<double>((rec.row(v) - ref).squaredNorm());
    if (d < best_d) best = v, best_d = d;
  }
  return {best / G::azimuths, best % G::azimuths};
}

/// The mean pose error over every view of `truth` taken as the reference view, each estimated
/// from `reconstruction`; both viewgrids in one frame (the agent's), so reference view (e, a) has
/// pose (e, a). This is the expectation of the paper's protocol (one reference view drawn
/// uniformly per episode), without its sampling noise. Distances go through one matrix product
/// (|p|^2 - 2 r.p; |r|^2 does not change the nearest view).
template <ViewgridGeometry G, class S>
PoseError mean_pose_error(const S* reconstruction, const S* truth) {
  using Views = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Views> rec(reconstruction, G::views, G::view_size);
  const Eigen::Map<const Views> ref(truth, G::views, G::view_size);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> dist =
      ((S(-2) * (ref * rec.transpose())).rowwise() + rec.rowwise().squaredNorm().transpose())
          .template cast<double>();
  PoseError sum;
  for (int r = 0; r < G::views; ++r) {
    Eigen::Index best;
    dist.row(r).minCoeff(&best);
    const int b = static_cast<int>(best);
    const PoseError e =
        pose_error<G>({b / G::azimuths, b % G::azimuths}, {r / G::azimuths, r % G::azimuths});
    sum.elevation_deg += e.elevation_deg;
    sum.azimuth_deg += e.azimuth_deg;
  }
  sum.elevation_deg /= G::views;
  sum.azimuth_deg /= G::views;
  return sum;
}

/// The floor of this estimate on the first `max` of `grids` (0: all): the mean error with each
/// true viewgrid as its own reconstruction. Only views that look exactly alike (a uniform sky
/// row, say) still err, so it is what the viewgrids alone cost, whatever the agent.
template <ViewgridGeometry G>
PoseError pose_floor(const ViewgridBatch<G, std::uint8_t>& grids, std::size_t max = 0) {
  const std::size_t n = max == 0 ? grids.size() : std::min(max, grids.size());
  if (n == 0) throw std::invalid_argument("pose_floor: no viewgrids");
  std::vector<float> v(G::grid_size);
  PoseError sum;
  for (std::size_t i = 0; i < n; ++i) {
    const auto g = grids.grid(i);
    std::copy(g.data(), g.data() + G::grid_size, v.begin());
    const PoseError e = mean_pose_error<G>(v.data(), v.data());
    sum.elevation_deg += e.elevation_deg;
    sum.azimuth_deg += e.azimuth_deg;
  }
  sum.elevation_deg /= static_cast<double>(n);
  sum.azimuth_deg /= static_cast<double>(n);
  return sum;
}

}  // namespace lookaround::transfer
