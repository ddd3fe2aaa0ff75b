// ActionSpace: the neighbourhood of camera motions (Delta elevation x Delta azimuth) and how a
// motion moves the camera on the viewgrid (elevation clamped or wrapped, azimuth wrapped).
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "lookaround/geometry/geometry.hpp"

namespace lookaround {

/// What happens when a motion would leave the elevation range. The paper clamps at the poles;
/// the published code can also wrap.
enum class ElevationBoundary { clamp, wrap };

/// A position on the viewgrid.
struct GridPosition {
  int elevation = 0;
  int azimuth = 0;
  friend bool operator==(const GridPosition&, const GridPosition&) = default;
};

/// A motion on the viewgrid, in grid steps.
struct Motion {
  int elevation = 0;
  int azimuth = 0;
  friend bool operator==(const Motion&, const Motion&) = default;
};

/// The action neighbourhood: ElevationSteps x AzimuthSteps motions centred on "stay", indexed
/// row-major from (-ElevationSteps/2, -AzimuthSteps/2) to (+ElevationSteps/2, +AzimuthSteps/2).
template <int ElevationSteps = 5, int AzimuthSteps = 5,
          ElevationBoundary Boundary = ElevationBoundary::clamp>
struct ActionSpace {
  static_assert(ElevationSteps > 0 && ElevationSteps % 2 == 1,
                "ActionSpace: ElevationSteps must be odd and positive (centred on no motion)");
  static_assert(AzimuthSteps > 0 && AzimuthSteps % 2 == 1,
                "ActionSpace: AzimuthSteps must be odd and positive (centred on no motion)");

  static constexpr int elevation_steps = ElevationSteps;
  static constexpr int azimuth_steps = AzimuthSteps;
  static constexpr int size = ElevationSteps * AzimuthSteps;  ///< number of actions A
  static constexpr int max_elevation_step = ElevationSteps / 2;
  static constexpr int max_azimuth_step = AzimuthSteps / 2;
  static constexpr ElevationBoundary boundary = Boundary;

  static constexpr Motion motion(int action) {
    if (action < 0 || action >= size) throw std::out_of_range("ActionSpace: action out of range");
    return {action / AzimuthSteps - max_elevation_step, action % AzimuthSteps - max_azimuth_step};
  }
  static constexpr int index(Motion m) {
    if (std::abs(m.elevation) > max_elevation_step || std::abs(m.azimuth) > max_azimuth_step)
      throw std::out_of_range("ActionSpace: motion outside the neighbourhood");
    return (m.elevation + max_elevation_step) * AzimuthSteps + (m.azimuth + max_azimuth_step);
  }
  /// The "stay" action.
  static constexpr int no_motion() { return index({0, 0}); }

  /// Where `action` takes the camera from `from` on geometry G.
  template <ViewgridGeometry G>
  static constexpr GridPosition move(GridPosition from, int action) {
    const Motion m = motion(action);
    int e = from.elevation + m.elevation;
    if constexpr (Boundary == ElevationBoundary::clamp) {
      e = e < 0 ? 0 : (e >= G::elevations ? G::elevations - 1 : e);
    } else {
      e = ((e % G::elevations) + G::elevations) % G::elevations;
    }
    const int a = ((from.azimuth + m.azimuth) % G::azimuths + G::azimuths) % G::azimuths;
    return {e, a};
  }
};

/// The paper's 5 x 5 neighbourhood, and the published code's default 3 x 5.
using paper_actions = ActionSpace<5, 5>;
using published_code_actions = ActionSpace<3, 5>;

template <class A>
concept ActionSpaceType = requires {
  { A::size } -> std::convertible_to<int>;
  { A::motion(0) } -> std::same_as<Motion>;
  { A::index(Motion{}) } -> std::convertible_to<int>;
};

}  // namespace lookaround
