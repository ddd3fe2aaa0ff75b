// OneViewTables: how well the one-view model reconstructs each view of a viewgrid from each
// single view alone -- the table both sidekicks are built from -- and its batched computation,
// optionally sharded over a communicator's processes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/parallel.hpp"
#include "lookaround/core/piece_buffer.hpp"
#include "lookaround/model/completion_model.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/training/progress.hpp"
#include "lookaround/viewgrid/transforms.hpp"

namespace lookaround::sidekicks {

/// How coverage scores are brought to [0, 1]. The paper normalises over all (i, j) pairs of a
/// viewgrid; the published create_utility_based_rewards.py normalises each target view j over
/// the source views i instead.
enum class CoverageNormalization { all_pairs, per_target };

/// For `count` viewgrids, error(item, i, j): the MSE of absolute view j in the one-view model's
/// reconstruction from absolute view i alone, mapped back from view i's agent frame to absolute
/// azimuths. Stored without pasting the seen view (as the published coverage maps are), so that
/// error(item, i, i) says how well the model reproduces the view it saw.
template <ViewgridGeometry G>
struct OneViewTables {
  static constexpr int views = G::views;
  std::size_t count = 0;
  std::vector<float> view_error;  ///< count * V * V, laid out [item][from i][view j]

  OneViewTables() = default;
  explicit OneViewTables(std::size_t n) : count(n), view_error(n * views * views, 0.0f) {}

  float error(std::size_t item, int from, int view) const {
    return view_error[index(item, from, view)];
  }
  float& error(std::size_t item, int from, int view) { return view_error[index(item, from, view)]; }

  /// MSE of the whole viewgrid reconstructed from view `from` alone. With `paste` the seen view
  /// counts as exact, as in the published evaluation ("memorize views"): all views have the same
  /// size, so the grid MSE is the mean of the per-view MSEs.
  double grid_error(std::size_t item, int from, bool paste = true) const {
    double sum = 0;
    for (int j = 0; j < views; ++j)
      if (!(paste && j == from)) sum += error(item, from, j);
    return sum / views;
  }
  /// grid_error of every start view: the reward sidekick's input (V values).
  std::vector<double> grid_errors(std::size_t item, bool paste = true) const {
    std::vector<double> out(views);
    for (int i = 0; i < views; ++i) out[static_cast<std::size_t>(i)] = grid_error(item, i, paste);
    return out;
  }

  /// coverage(j | i) proportional to 1 / (1000 error(i, j) + 1e-8) (the published epsilon), then
  /// min-max normalised to [0, 1]; V * V values laid out [i][j].
  std::vector<float> coverage(std::size_t item,
                              CoverageNormalization norm = CoverageNormalization::all_pairs) const {
    std::vector<double> raw(static_cast<std::size_t>(views) * views);
    for (int i = 0; i < views; ++i)
      for (int j = 0; j < views; ++j)
        raw[static_cast<std::size_t>(i * views + j)] =
            1.0 / (1000.0 * static_cast<double>(error(item, i, j)) + 1e-8);
    // Group g of the normalisation holds elements first(g) + stride * k, k < size.
    const bool all = norm == CoverageNormalization::all_pairs;
    const int groups = all ? 1 : views, size = all ? views * views : views,
              stride = all ? 1 : views;
    std::vector<float> out(raw.size());
    for (int g = 0; g < groups; ++g) {
      auto at = [&](int k) -> std::size_t { return static_cast<std::size_t>(g + stride * k); };
      double lo = raw[at(0)], hi = raw[at(0)];
      for (int k = 1; k < size; ++k) lo = std::min(lo, raw[at(k)]), hi = std::max(hi, raw[at(k)]);
      for (int k = 0; k < size; ++k)
        out[at(k)] = static_cast<float>((raw[at(k)] - lo) / (hi - lo + 1e-8));
    }
    return out;
  }

  /// Throws unless the table holds count * V * V finite, non-negative errors.
  void validate(const std::string& what = "OneViewTables") const {
    if (view_error.size() != count * views * views)
      throw std::invalid_argument(what + ": " + std::to_string(view_error.size()) + " errors for " +
                                  std::to_string(count) + " viewgrids of " + std::to_string(views) +
                                  " x " + std::to_string(views) + " views");
    for (float e : view_error)
      if (!std::isfinite(e) || e < 0)
        throw std::invalid_argument(what + ": an error is " + std::to_string(e) +
                                    " (errors must be finite and non-negative)");
  }

 private:
  std::size_t index(std::size_t item, int from, int view) const {
    if (item >= count || from < 0 || from >= views || view < 0 || view >= views)
      throw std::out_of_range("OneViewTables: (" + std::to_string(item) + ", " +
                              std::to_string(from) + ", " + std::to_string(view) + ") is outside " +
                              std::to_string(count) + " viewgrids of " + std::to_string(views) +
                              " views");
    return (item * views + static_cast<std::size_t>(from)) * views + static_cast<std::size_t>(view);
  }
};

/// How the one-view tables are computed (batch, progress, communicator).
struct OneViewOptions {
  /// Model rows per forward pass (viewgrids x views); at least one viewgrid's V views.
  std::size_t batch_rows = 256;
  bool progress = true;  ///< progress lines on stderr
  std::string label = "one-view tables";
  /// Null: one process computes every viewgrid. Set: the chunks of batch_rows / V viewgrids
  /// (cut as one process cuts them) are spread over its processes and gathered, so every
  /// process holds the table one process computes, bit for bit.
  Communicator* communicator = nullptr;
};

namespace detail {
/// The errors of viewgrids [lo, hi) into out ([item - lo][from i][view j]), from one forward
/// pass: every row's arithmetic depends only on the chunk, never on the process computing it.
template <model::CompletionModel M, ViewgridGeometry G = typename M::geometry,
          class S = typename M::Scalar>
void one_view_chunk(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                    const std::array<double, G::channels>& mean, std::size_t lo, std::size_t hi,
                    float* out) {
  constexpr int V = G::views;
  const std::size_t n = hi - lo;
  std::vector<std::size_t> items(n);
  for (std::size_t k = 0; k < n; ++k) items[k] = lo + k;
  const auto batch = preprocess<S>(viewgrids.select(items), mean);
  const auto rows = static_cast<Eigen::Index>(n * V);
  nn::Tensor<S> views(rows, G::view_size), proprio;
  proprio.setZero(rows, 3);
  // While the elevation is unknown, each view is elevation 0 of its own frame, as in an episode.
  const bool known_elevation = model.options().known_elevation;
  for (std::size_t k = 0; k < n; ++k)
    for (int i = 0; i < V; ++i) {
      const auto r = static_cast<Eigen::Index>(k * V + static_cast<std::size_t>(i));
      const auto v = batch.view(k, i / G::azimuths, i % G::azimuths);
      for (int p = 0; p < G::view_size; ++p) views(r, p) = v[p];
      proprio(r, 2) = static_cast<S>(known_elevation ? i / G::azimuths : 0);
    }
  typename M::StepCache cache;
  model.step(views, proprio, 0, model.zero_state(rows), cache, {true, false, false});
  const nn::Tensor<S>& pred = cache.prediction;
  // Row (k, i) predicts in view i's agent frame: absolute view (e, a) sits at agent azimuth
  // a - a_i (and agent elevation e - e_i, cyclic, while the elevation is unknown).
  parallel_for(0, rows, [&](std::ptrdiff_t r0, std::ptrdiff_t r1, int) {
    for (std::ptrdiff_t r = r0; r < r1; ++r) {
      const std::size_t k = static_cast<std::size_t>(r) / V;
      const int i = static_cast<int>(static_cast<std::size_t>(r) % V);
      const int start_azimuth = i % G::azimuths, start_elevation = i / G::azimuths;
      const S* row = pred.row(static_cast<Eigen::Index>(r)).data();
      float* errors = out + static_cast<std::size_t>(r) * V;
      for (int e = 0; e < G::elevations; ++e)
        for (int a = 0; a < G::azimuths; ++a) {
          const int agent_e = known_elevation ? e : agent_elevation<G>(e, start_elevation);
          const S* p =
              row + G::view_index(agent_e, agent_azimuth<G>(a, start_azimuth)) * G::view_size;
          const auto truth = batch.view(k, e, a);
          double sum = 0;
          for (int q = 0; q < G::view_size; ++q) {
            const double d = static_cast<double>(p[q]) - static_cast<double>(truth[q]);
            sum += d * d;
          }
          errors[G::view_index(e, a)] = static_cast<float>(sum / G::view_size);
        }
    }
  });
}
}  // namespace detail

/// Runs the one-view model (glimpse t = 0, proprioception (0, 0, elevation), evaluation mode) on
/// every view of every viewgrid, batched over viewgrids x views, and measures every view of
/// every reconstruction. `mean` is the training split's per-channel mean the model was trained
/// with. Leaves the model in evaluation mode.
template <model::CompletionModel M, ViewgridGeometry G = typename M::geometry,
          class S = typename M::Scalar>
OneViewTables<G> compute_one_view_tables(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                                         const std::array<double, G::channels>& mean,
                                         const OneViewOptions& o = {}) {
  constexpr std::size_t VV = std::size_t{G::views} * G::views;
  const std::size_t count = viewgrids.size();
  OneViewTables<G> tables(count);
  model.set_training(false);
  if (count == 0) return tables;
  // Chunk c holds viewgrids [c * per_chunk, ...), whatever the process count; process r runs
  // the chunks range(chunks). The gathered buffer pads the last chunk, so viewgrid k's errors
  // start at k * V * V in it and truncating it leaves the table.
  const std::size_t per_chunk = std::max<std::size_t>(1, o.batch_rows / G::views);
  const std::size_t chunks = (count + per_chunk - 1) / per_chunk, stride = per_chunk * VV;
  PieceBuffer<float> buffer(o.communicator, chunks, stride);
  const std::size_t first = buffer.first(), last = buffer.last();
  const std::size_t begin = first * per_chunk, end = std::min(count, last * per_chunk);
  const training::Progress progress(o.label, 1, false);  // its clock
  const bool tty = training::stderr_is_terminal();
  int last_decile = -1;
  for (std::size_t c = first; c < last; ++c) {
    const std::size_t lo = c * per_chunk, hi = std::min(count, lo + per_chunk);
    detail::one_view_chunk(model, viewgrids, mean, lo, hi, buffer.piece(c));
    if (o.progress) {  // this process's viewgrids
      const std::size_t done = hi - begin, total = end - begin;
      const double s = progress.seconds();
      const double rate = s > 0 ? static_cast<double>(done) / s : 0.0;
      const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
      const int decile = static_cast<int>(10 * done / total);
      if (tty || decile != last_decile || done == total) {
        std::fprintf(stderr, "%s%s: %zu/%zu viewgrids  %.1f/s  ETA %s%s", tty ? "\r" : "",
                     o.label.c_str(), done, total, rate,
                     training::Progress::format_time(eta).c_str(),
                     tty ? (done == total ? "\033[K\n" : "\033[K") : "\n");
        std::fflush(stderr);
        last_decile = decile;
      }
    }
  }
  std::vector<float> all = std::move(buffer).gather();
  all.resize(count * VV);
  tables.view_error = std::move(all);
  tables.validate("compute_one_view_tables");
  return tables;
}

}  // namespace lookaround::sidekicks
