// StartViews: which start views the evaluation explores each test viewgrid from (the published
// eval.py's --start_view), its names, and the episodes each choice enumerates.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/rollout/episode_work.hpp"

namespace lookaround::evaluation {

enum class StartViews {
  every,        ///< all N*M views (ours; the paper's tables)
  avg,          ///< every second elevation and azimuth from (0, 0): published "avg", start_view 2
  random,       ///< one view per viewgrid drawn from the seed: published start_view 0
  centre,       ///< view (N/2, M/2 - 1): published start_view 1
  adversarial,  ///< all N*M views, as published start_view 3 (its metric: the worst start)
};

/// Every StartViews value with its flag name.
inline const std::vector<std::pair<StartViews, std::string>>& start_views_names() {
  static const std::vector<std::pair<StartViews, std::string>> names = {
      {StartViews::every, "every"},
      {StartViews::avg, "avg"},
      {StartViews::random, "random"},
      {StartViews::centre, "centre"},
      {StartViews::adversarial, "adversarial"}};
  return names;
}
/// The flag name of a StartViews value.
inline std::string to_string(StartViews s) {
  for (const auto& [v, name] : start_views_names())
    if (v == s) return name;
  throw std::invalid_argument("StartViews: not a start-view setting");
}
/// "every", "avg", "random", "centre" or "adversarial"; anything else is an error naming them
/// (and `what`, e.g. the flag it came from).
inline StartViews parse_start_views(const std::string& text,
                                    const std::string& what = "start views") {
  std::string all;
  for (const auto& [v, name] : start_views_names()) {
    if (name == text) return v;
    all += (all.empty() ? "" : ", ") + name;
  }
  throw std::invalid_argument(what + " must be one of " + all + ", got '" + text + "'");
}

/// The start views every viewgrid is explored from, one per pass of the episodes: every view
/// (row-major) for every and adversarial, the even grid for avg (N*M/4 starts when N and M are
/// even), the centre view, or one drawn start (nullopt) for random.
template <ViewgridGeometry G>
std::vector<std::optional<GridPosition>> start_view_list(StartViews s) {
  std::vector<std::optional<GridPosition>> out;
  const int step = s == StartViews::avg ? 2 : 1;
  switch (s) {
    case StartViews::random:
      out.emplace_back(std::nullopt);
      break;
    case StartViews::centre:
      out.emplace_back(GridPosition{G::elevations / 2, std::max(0, G::azimuths / 2 - 1)});
      break;
    default:
      for (int e = 0; e < G::elevations; e += step)
        for (int a = 0; a < G::azimuths; a += step) out.emplace_back(GridPosition{e, a});
  }
  return out;
}

/// The episodes of `s` over n viewgrids. Every and adversarial enumerate viewgrid-major (episode
/// k: viewgrid k / N*M, start k % N*M, the protocol's order); the others start-major passes
/// (episode k: viewgrid k % n, start slot k / n).
template <ViewgridGeometry G>
rollout::EpisodeWork<G> start_view_work(StartViews s, std::size_t n) {
  if (s == StartViews::every || s == StartViews::adversarial)
    return rollout::EpisodeWork<G>::every_start(n);
  return rollout::EpisodeWork<G>::passes(n, start_view_list<G>(s));
}
/// The (viewgrid, start slot) of episode k of start_view_work(s, n).
inline std::pair<std::size_t, int> start_view_episode(StartViews s, std::size_t k, std::size_t n,
                                                      int starts_per_viewgrid) {
  if (s == StartViews::every || s == StartViews::adversarial)
    return {k / static_cast<std::size_t>(starts_per_viewgrid),
            static_cast<int>(k % static_cast<std::size_t>(starts_per_viewgrid))};
  return {k % n, static_cast<int>(k / n)};
}

}  // namespace lookaround::evaluation
