// EpisodeWork: the (viewgrid, start view) episodes of an evaluation, cut into batches, and the
// loop that turns each batch into a reset environment. Evaluation, transfer and the trainer's
// validation all enumerate their episodes here.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/viewgrid/transforms.hpp"

namespace lookaround::rollout {

/// One batch of episodes: episodes [first, first + items.size()) of the work, their viewgrids
/// and start views (empty starts: the consumer draws them).
struct WorkBatch {
  std::size_t first = 0;
  std::vector<std::size_t> items;
  std::vector<GridPosition> starts;
  bool drawn() const { return starts.empty(); }
};

/// An evaluation's (viewgrid, start view) episodes cut into batches.
template <ViewgridGeometry G>
class EpisodeWork {
 public:
  /// Viewgrid-major: viewgrids 0..n-1, each from ceil(N*M / stride) start views, the j-th being
  /// view (offset + j * stride) mod N*M with offset = the viewgrid's index when `rotate` (the
  /// starts stay uniform over the split at 1/stride of the cost), else 0. Batches run across
  /// viewgrids.
  static EpisodeWork every_start(std::size_t n, int stride = 1, bool rotate = false) {
    if (stride < 1 || stride > G::views)
      throw std::invalid_argument("EpisodeWork: start stride must be in [1, N*M], got " +
                                  std::to_string(stride));
    EpisodeWork w;
    w.n_ = n;
    w.stride_ = stride;
    w.rotate_ = rotate;
    w.per_grid_ = (G::views + stride - 1) / stride;
    return w;
  }
  /// Start-major passes: each pass runs viewgrids 0..n-1 from one start view for all (nullopt:
  /// drawn per batch by the consumer). Batches do not cross passes.
  static EpisodeWork passes(std::size_t n, std::vector<std::optional<GridPosition>> starts) {
    EpisodeWork w;
    w.n_ = n;
    w.passes_ = std::move(starts);
    for (const auto& s : w.passes_)
      if (s && (s->elevation < 0 || s->elevation >= G::elevations || s->azimuth < 0 ||
                s->azimuth >= G::azimuths))
        throw std::out_of_range("EpisodeWork: start view (" + std::to_string(s->elevation) + ", " +
                                std::to_string(s->azimuth) + ") is outside the viewgrid");
    w.by_pass_ = true;
    return w;
  }

  std::size_t viewgrids() const { return n_; }
  /// Episodes in all.
  std::size_t size() const {
    return by_pass_ ? n_ * passes_.size() : n_ * static_cast<std::size_t>(per_grid_);
  }
  /// Start views per viewgrid.
  std::size_t starts_per_viewgrid() const {
    return by_pass_ ? passes_.size() : static_cast<std::size_t>(per_grid_);
  }

  /// Calls f(const WorkBatch&) for batches of at most batch_size episodes, in order.
  template <class F>
  void for_each_batch(std::size_t batch_size, F&& f) const {
    if (batch_size < 1) throw std::invalid_argument("EpisodeWork: batch_size must be >= 1");
    WorkBatch b;
    if (by_pass_) {
      for (std::size_t p = 0; p < passes_.size(); ++p)
        for (std::size_t lo = 0; lo < n_; lo += batch_size) {
          const std::size_t hi = std::min(n_, lo + batch_size);
          b.first = p * n_ + lo;
          b.items.clear();
          b.starts.clear();
          for (std::size_t i = lo; i < hi; ++i) b.items.push_back(i);
          if (passes_[p]) b.starts.assign(b.items.size(), *passes_[p]);
          f(static_cast<const WorkBatch&>(b));
        }
      return;
    }
    const auto per = static_cast<std::size_t>(per_grid_);
    const std::size_t episodes = size();
    for (std::size_t lo = 0; lo < episodes; lo += batch_size) {
      const std::size_t hi = std::min(episodes, lo + batch_size);
      b.first = lo;
      b.items.clear();
      b.starts.clear();
      for (std::size_t k = lo; k < hi; ++k) {
        const std::size_t i = k / per;
        const std::size_t j = k % per;
        const auto s =
            static_cast<int>(((rotate_ ? i : 0) + j * static_cast<std::size_t>(stride_)) %
                             static_cast<std::size_t>(G::views));
        b.items.push_back(i);
        b.starts.push_back({s / G::azimuths, s % G::azimuths});
      }
      f(static_cast<const WorkBatch&>(b));
    }
  }

 private:
  std::size_t n_ = 0;
  int stride_ = 1, per_grid_ = G::views;
  bool rotate_ = false, by_pass_ = false;
  std::vector<std::optional<GridPosition>> passes_;
};

/// For each batch of `work`: its viewgrids preprocessed with `mean`, an environment over them
/// reset to the batch's start views (left for f to reset when they are drawn), and
/// f(const WorkBatch&, LookAroundEnv<G, A, S>&).
template <ActionSpaceType A, class S, ViewgridGeometry G, class F>
void for_each_environment(const EpisodeWork<G>& work,
                          const ViewgridBatch<G, std::uint8_t>& viewgrids,
                          const std::array<double, G::channels>& mean, std::size_t batch_size,
                          F&& f) {
  if (work.viewgrids() > viewgrids.size())
    throw std::out_of_range("for_each_environment: " + std::to_string(work.viewgrids()) +
                            " viewgrids of work but " + std::to_string(viewgrids.size()) +
                            " given");
  work.for_each_batch(batch_size, [&](const WorkBatch& b) {
    const auto batch = preprocess<S>(viewgrids.select(b.items), mean);
    LookAroundEnv<G, A, S> env(batch);
    if (!b.drawn()) env.reset(b.starts);
    f(b, env);
  });
}

}  // namespace lookaround::rollout
