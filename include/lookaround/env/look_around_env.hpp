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
/// glimpse) and its absolute elevation index (known from gravity). Never its absolute azimuth.
struct Proprioception {
  int delta_elevation = 0;
  int delta_azimuth = 0;
  int elevation = 0;
  friend bool operator==(const Proprioception&, const Proprioception&) = default;
};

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
  /// Position of item i in its own frame (azimuth relative to the start).
  GridPosition agent_position(std::size_t i) const {
    const GridPosition p = position(i);
    return {p.elevation, agent_azimuth<G>(p.azimuth, start_[i].azimuth)};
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
  /// Realized motion (elevation after clamping) and absolute elevation of item i.
  Proprioception proprioception(std::size_t i) const {
    return {motion_.at(i).elevation, motion_.at(i).azimuth, position_.at(i).elevation};
  }

  /// Whether item i has seen absolute view (e, a).
  bool visited(std::size_t i, int e, int a) const {
    return visited_.at(i * G::views + G::view_index(e, a)) != 0;
  }
  /// Whether item i has seen view (e, a) of its own frame.
  bool visited_in_agent_frame(std::size_t i, int e, int a) const {
    return visited(i, e, (a + start_.at(i).azimuth) % G::azimuths);
  }

  /// Writes item i's ground truth rolled into its frame (N*M*C*H*W values): the target.
  void target(std::size_t i, Scalar* out) const {
    roll_azimuth<G>(grids_->grid(i).data(), start_.at(i).azimuth, out);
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
};

}  // namespace lookaround
