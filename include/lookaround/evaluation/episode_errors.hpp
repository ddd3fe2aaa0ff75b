// EpisodeErrors and MethodResult: every episode's error after each glimpse, and the paper's
// summary of them (average, adversarial, per-glimpse, each with its standard error over
// viewgrids), plus the improvement over one-view.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lookaround::evaluation {

/// errors[viewgrid][start][t]: the reconstruction error (MSE, not scaled) of the episode that
/// explores `viewgrid` from start view `start` (row-major N x M index), after glimpse t + 1.
struct EpisodeErrors {
  std::size_t viewgrids = 0;
  int starts = 0;    ///< start views per viewgrid (N*M under the paper's protocol)
  int glimpses = 0;  ///< T
  std::vector<double> values;
  /// What each episode did, when the evaluator recorded it (else empty): its start view as
  /// e * M + a, and its T - 1 actions (indices of the action space), episode after episode.
  std::vector<int> start_views;
  std::vector<int> actions;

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
  /// Episode (v, s)'s row in start_views, and its first action in actions.
  std::size_t episode(std::size_t v, int s) const { return index(v, s, 0) / glimpses; }
};

/// One method's summary, errors x 1000 as the paper reports them. Each mean has its standard
/// error over viewgrids (the published eval.py's): the sample deviation (n - 1) of the
/// viewgrids' own values (mean over starts, or worst start) over sqrt(n); NaN when unknown (one
/// viewgrid, or a result not made by summarize).
struct MethodResult {
  static constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  double average = 0;         ///< mean over viewgrids and starts of the final error
  double adversarial = 0;     ///< mean over viewgrids of the worst start's final error
  std::vector<double> per_t;  ///< mean error after glimpse 1, 2, ..., T
  double average_sem = unknown;
  double adversarial_sem = unknown;
  std::vector<double> per_t_sem;  ///< standard error of each per_t entry

  MethodResult() = default;
  // A constructor, not an aggregate: {average, adversarial, per_t} leaves the errors unknown.
  MethodResult(double average_, double adversarial_, std::vector<double> per_t_,
               double average_sem_ = unknown, double adversarial_sem_ = unknown,
               std::vector<double> per_t_sem_ = {})
      : average(average_),
        adversarial(adversarial_),
        per_t(std::move(per_t_)),
        average_sem(average_sem_),
        adversarial_sem(adversarial_sem_),
        per_t_sem(std::move(per_t_sem_)) {}
};

/// The standard error of the mean of `x` (sample deviation with n - 1, over sqrt(n)); NaN for
/// fewer than two values.
inline double standard_error(const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(n - 1)) / std::sqrt(static_cast<double>(n));
}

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
  const auto T = static_cast<std::size_t>(e.glimpses);
  // Each viewgrid's own values (x scale): mean over starts after every glimpse, worst final.
  std::vector<std::vector<double>> per_grid(T, std::vector<double>(e.viewgrids, 0.0));
  std::vector<double> worst(e.viewgrids, 0.0);
  for (std::size_t v = 0; v < e.viewgrids; ++v) {
    double w = -1;
    for (int s = 0; s < e.starts; ++s) {
      for (std::size_t t = 0; t < T; ++t) per_grid[t][v] += e.at(v, s, static_cast<int>(t));
      w = std::max(w, e.at(v, s, e.glimpses - 1));
    }
    for (std::size_t t = 0; t < T; ++t) per_grid[t][v] *= scale / e.starts;
    worst[v] = w * scale;
  }
  const auto mean = [](const std::vector<double>& x) {
    double m = 0;
    for (double v : x) m += v;
    return m / static_cast<double>(x.size());
  };
  for (std::size_t t = 0; t < T; ++t) {
    r.per_t.push_back(mean(per_grid[t]));
    r.per_t_sem.push_back(standard_error(per_grid[t]));
  }
  r.average = r.per_t.back();
  r.average_sem = r.per_t_sem.back();
  r.adversarial = mean(worst);
  r.adversarial_sem = standard_error(worst);
  return r;
}

/// How much lower `error` is than `one_view`, in percent (positive = better than one-view).
inline double improvement_percent(double error, double one_view) {
  if (!(one_view > 0))
    throw std::invalid_argument("improvement_percent: one-view error must be > 0");
  return 100.0 * (one_view - error) / one_view;
}

}  // namespace lookaround::evaluation
