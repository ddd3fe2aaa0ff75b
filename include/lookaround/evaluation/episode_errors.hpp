// EpisodeErrors and MethodResult: every episode's error after each glimpse, and the paper's
// summary of them (average, adversarial, per-glimpse), plus the improvement over one-view.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::evaluation {

/// errors[viewgrid][start][t]: the reconstruction error (MSE, not scaled) of the episode that
/// explores `viewgrid` from start view `start` (row-major N x M index), after glimpse t + 1.
struct EpisodeErrors {
  std::size_t viewgrids = 0;
  int starts = 0;    ///< start views per viewgrid (N*M under the paper's protocol)
  int glimpses = 0;  ///< T
  std::vector<double> values;

  EpisodeErrors() = default;
  EpisodeErrors(std::size_t n, int s, int t)
      : viewgrids(n), starts(s), glimpses(t), values(n * static_cast<std::size_t>(s) * t, 0.0) {
    if (s < 1 || t < 1) throw std::invalid_argument("EpisodeErrors: starts and T must be >= 1");
  }
  std::size_t index(std::size_t v, int s, int t) const {
    if (v >= viewgrids || s < 0 || s >= starts || t < 0 || t >= glimpses)
      throw std::out_of_range("EpisodeErrors: (" + std::to_string(v) + ", " + std::to_string(s) +
                              ", " + std::to_string(t) + ") outside " + std::to_string(viewgrids) +
                              " x " + std::to_string(starts) + " x " + std::to_string(glimpses));
    return (v * static_cast<std::size_t>(starts) + static_cast<std::size_t>(s)) * glimpses +
           static_cast<std::size_t>(t);
  }
  double& at(std::size_t v, int s, int t) { return values[index(v, s, t)]; }
  double at(std::size_t v, int s, int t) const { return values[index(v, s, t)]; }
};

/// One method's summary, errors x 1000 as the paper reports them.
struct MethodResult {
  double average = 0;         ///< mean over viewgrids and starts of the final error
  double adversarial = 0;     ///< mean over viewgrids of the worst start's final error
  std::vector<double> per_t;  ///< mean error after glimpse 1, 2, ..., T
};

/// The paper's summary of an evaluation (scale 1000 by default).
inline MethodResult summarize(const EpisodeErrors& e, double scale = 1000.0) {
  if (e.viewgrids == 0 || e.starts < 1 || e.glimpses < 1)
    throw std::invalid_argument("summarize: no episodes to summarise");
  if (e.values.size() != e.viewgrids * static_cast<std::size_t>(e.starts) * e.glimpses)
    throw std::invalid_argument("summarize: " + std::to_string(e.values.size()) +
                                " errors for the stated shape");
  for (double v : e.values)
    if (!std::isfinite(v)) throw std::invalid_argument("summarize: a non-finite error");
  MethodResult r;
  r.per_t.assign(static_cast<std::size_t>(e.glimpses), 0.0);
  const int last = e.glimpses - 1;
  double worst_sum = 0;
  for (std::size_t v = 0; v < e.viewgrids; ++v) {
    double worst = -1;
    for (int s = 0; s < e.starts; ++s) {
      for (int t = 0; t < e.glimpses; ++t) r.per_t[static_cast<std::size_t>(t)] += e.at(v, s, t);
      worst = std::max(worst, e.at(v, s, last));
    }
    worst_sum += worst;
  }
  const double episodes = static_cast<double>(e.viewgrids) * e.starts;
  for (double& p : r.per_t) p *= scale / episodes;
  r.average = r.per_t.back();
  r.adversarial = worst_sum * scale / static_cast<double>(e.viewgrids);
  return r;
}

/// How much lower `error` is than `one_view`, in percent (positive = better than one-view).
inline double improvement_percent(double error, double one_view) {
  if (!(one_view > 0))
    throw std::invalid_argument("improvement_percent: one-view error must be > 0");
  return 100.0 * (one_view - error) / one_view;
}

}  // namespace lookaround::evaluation
