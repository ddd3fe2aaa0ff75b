// LookAroundEnv: a batch of viewgrids explored by one camera each. It serves the current glimpse
// and proprioception, applies motions, keeps the visited mask, and gives the Delta_0-rolled target.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/viewgrid/transforms.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

/// What the agent senses besides the image: the motion that brought it here (zero at the first
/// glimpse) and its elevation index: absolute (known from gravity), or, while the elevation is
/// unknown, relative to the start view as the target is rolled. Never its absolute azimuth.
struct Proprioception {
  int delta_elevation = 0;
  int delta_azimuth = 0;
  int elevation = 0;
  friend bool operator==(const Proprioception&, const Proprioception&) = default;
};

/// A batch of viewgrids explored by one camera each: glimpses, motions, targets.
template <ViewgridGeometry G, ActionSpaceType Actions = paper_actions, class Scalar = float>
class LookAroundEnv {
 public:
  using geometry = G;
  using actions = Actions;
  using Batch = ViewgridBatch<G, Scalar>;
  using ConstViewMap = typename Batch::ConstViewMap;
  /// The scalar of glimpses, targets and the rewards hooks add (rollout/hooks.hpp).
  using scalar = Scalar;

  /// The environment reads `viewgrids`, which must outlive it.
  explicit LookAroundEnv(const Batch& viewgrids)
      : grids_(&viewgrids),
        start_(viewgrids.size()),
        position_(viewgrids.size()),
        motion_(viewgrids.size()),
        visited_(viewgrids.size() * G::views, 0) {}

  std::size_t size() const { return grids_->size(); }

  /// Whether the agent knows its absolute elevation (the default, as published) or, like its
  /// azimuth, only the elevation relative to its start view (the published knownElev False):
  /// then the target is also rolled in elevation, cyclically, so that elevation 0 of the agent's
  /// frame is the start view's, and the proprioception's elevation is in that frame. Set from
  /// model::ModelOptions::known_elevation by rollout::Rollout::run, the frame the model predicts
  /// in; it may change between episodes.
  void set_known_elevation(bool on) { known_elevation_ = on; }
  bool known_elevation() const { return known_elevation_; }
  /// Glimpses taken so far: 1 right after reset, T after T - 1 steps.
  int time() const { return time_; }

  /// Starts every item at the given view.
  void reset(std::span<const GridPosition> starts) {
    if (starts.size() != size())
      throw std::invalid_argument("LookAroundEnv::reset: " + std::to_string(starts.size()) +
                                  " start views for a batch of " + std::to_string(size()));
    for (const GridPosition& s : starts)
      if (s.elevation < 0 || s.elevation >= G::elevations || s.azimuth < 0 ||
          s.azimuth >= G::azimuths)
        throw std::out_of_range("LookAroundEnv::reset: start view (" + std::to_string(s.elevation) +
                                ", " + std::to_string(s.azimuth) + ") is outside the viewgrid");
    std::fill(visited_.begin(), visited_.end(), 0);
    for (std::size_t i = 0; i < size(); ++i) {
      start_[i] = position_[i] = starts[i];
      motion_[i] = {};
      mark(i);
    }
    time_ = 1;
  }
  /// Starts every item at a view drawn uniformly from the grid.
  void reset(Rng& rng) {
    std::vector<GridPosition> starts(size());
    for (auto& s : starts) {
      const int v = uniform_int(rng, G::views);
      s = {v / G::azimuths, v % G::azimuths};
    }
    reset(starts);
  }

  /// Moves every item by its action (one per item).
  void step(std::span<const int> actions) {
    if (time_ == 0) throw std::logic_error("LookAroundEnv::step before reset");
    if (actions.size() != size())
      throw std::invalid_argument("LookAroundEnv::step: " + std::to_string(actions.size()) +
                                  " actions for a batch of " + std::to_string(size()));
    for (int a : actions)
      if (a < 0 || a >= Actions::size)
        throw std::out_of_range("LookAroundEnv::step: action " + std::to_string(a) +
                                " outside [0, " + std::to_string(Actions::size) + ")");
    for (std::size_t i = 0; i < size(); ++i) {
      const GridPosition next = Actions::template move<G>(position_[i], actions[i]);
      motion_[i] = {next.elevation - position_[i].elevation, Actions::motion(actions[i]).azimuth};
      position_[i] = next;
      mark(i);
    }
    ++time_;
  }

  GridPosition start(std::size_t i) const { return start_.at(i); }
  /// Absolute position of item i.
  GridPosition position(std::size_t i) const { return position_.at(i); }
  /// Position of item i in its own frame (azimuth, and elevation when it is unknown, relative to
  /// the start).
  GridPosition agent_position(std::size_t i) const { return to_agent_frame(i, position(i)); }
  /// Where absolute view p sits in item i's frame (the target's).
  GridPosition to_agent_frame(std::size_t i, GridPosition p) const {
    const GridPosition s = start_.at(i);
    return {known_elevation_ ? p.elevation : agent_elevation<G>(p.elevation, s.elevation),
            agent_azimuth<G>(p.azimuth, s.azimuth)};
  }

  /// The current view of item i.
  ConstViewMap glimpse(std::size_t i) const {
    const GridPosition p = position(i);
    return grids_->view(i, p.elevation, p.azimuth);
  }
  /// Writes every item's current view, item after item (size() * C*H*W values).
  void glimpses(Scalar* out) const {
    for (std::size_t i = 0; i < size(); ++i) {
      const auto v = glimpse(i);
      for (int k = 0; k < G::view_size; ++k) out[i * G::view_size + k] = v[k];
    }
  }
  /// Realized motion (elevation after clamping) and elevation of item i in its frame (absolute
  /// unless the elevation is unknown).
  Proprioception proprioception(std::size_t i) const {
    return {motion_.at(i).elevation, motion_.at(i).azimuth, agent_position(i).elevation};
  }

  /// Whether item i has seen absolute view (e, a).
  bool visited(std::size_t i, int e, int a) const {
    return visited_.at(i * G::views + G::view_index(e, a)) != 0;
  }
  /// Whether item i has seen view (e, a) of its own frame.
  bool visited_in_agent_frame(std::size_t i, int e, int a) const {
    const GridPosition s = start_.at(i);
    return visited(i, known_elevation_ ? e : (e + s.elevation) % G::elevations,
                   (a + s.azimuth) % G::azimuths);
  }

  /// Writes item i's ground truth rolled into its frame (N*M*C*H*W values): the target.
  void target(std::size_t i, Scalar* out) const {
    const GridPosition s = start_.at(i);
    roll_viewgrid<G>(grids_->grid(i).data(), known_elevation_ ? 0 : s.elevation, s.azimuth, out);
  }
  /// The inverse of target()'s roll: a viewgrid in item i's frame (e.g. its prediction) written
  /// in absolute coordinates. `in` and `out` must not alias.
  template <class T>
  void to_absolute(std::size_t i, const T* in, T* out) const {
    const GridPosition s = start_.at(i);
    roll_viewgrid<G>(in, known_elevation_ ? 0 : -s.elevation, -s.azimuth, out);
  }
  /// All targets, item after item.
  void targets(Scalar* out) const {
    for (std::size_t i = 0; i < size(); ++i) target(i, out + i * G::grid_size);
  }

  /// Full observability (training only): every view of every item, in absolute coordinates.
  const Batch& viewgrids() const { return *grids_; }

 private:
  void mark(std::size_t i) {
    visited_[i * G::views + G::view_index(position_[i].elevation, position_[i].azimuth)] = 1;
  }

  const Batch* grids_;
  std::vector<GridPosition> start_, position_;
  std::vector<Motion> motion_;
  std::vector<unsigned char> visited_;
  int time_ = 0;
  bool known_elevation_ = true;
};

}  // namespace lookaround
