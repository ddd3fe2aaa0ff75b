// trajectories.json: what every test episode of every method did (its viewgrid, start view,
// motions, the views it glimpsed and its error after each glimpse), from the evaluator's records.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/episode_errors.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/geometry/action_space.hpp"

namespace lookaround::evaluation {

/// Each method's episodes, by name, in table order.
using MethodEpisodes = std::vector<std::pair<std::string, EpisodeErrors>>;

/// Writes {"elevations": N, "azimuths": M, "error_scale": 1000, "methods": {"<name>":
/// {"glimpses": T, "episodes": [{"viewgrid": v, "start": [e, a], "motions": [[de, da], ...],
/// "views": [[e, a], ...], "error": [...]}, ...]}}}: motions are the T - 1 actions as (elevation,
/// azimuth) steps, views the T positions glimpsed (in the viewgrid's own frame, elevation
/// clamped as the environment does), errors x `scale` after each glimpse. Episodes are in
/// (viewgrid, start slot) order. A method whose episodes were not recorded is refused.
template <ViewgridGeometry G, ActionSpaceType A>
void write_trajectories(const std::filesystem::path& file, const MethodEpisodes& methods,
                        double scale = 1000.0) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("write_trajectories: cannot write " + file.string());
  out << "{\"elevations\": " << G::elevations << ", \"azimuths\": " << G::azimuths
      << ", \"error_scale\": " << json_number(scale) << ", \"methods\": {";
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const auto& [name, e] = methods[m];
    const std::size_t episodes = e.viewgrids * static_cast<std::size_t>(e.starts);
    const auto moves = static_cast<std::size_t>(e.glimpses - 1);
    if (e.start_views.size() != episodes || e.actions.size() != episodes * moves)
      throw std::invalid_argument("write_trajectories: " + name +
                                  "'s episodes carry no start views and actions");
    out << (m ? ", " : "") << "\n\"" << name << "\": {\"glimpses\": " << e.glimpses
        << ", \"episodes\": [";
    for (std::size_t v = 0; v < e.viewgrids; ++v)
      for (int s = 0; s < e.starts; ++s) {
        const std::size_t k = e.episode(v, s);
        GridPosition at{e.start_views[k] / G::azimuths, e.start_views[k] % G::azimuths};
        out << (k ? "," : "") << "\n{\"viewgrid\": " << v << ", \"start\": [" << at.elevation
            << ", " << at.azimuth << "], \"motions\": [";
        // A stream, not string concatenation: GCC 12 warns falsely (-Wrestrict) on the latter.
        std::ostringstream views;
        views << "[" << at.elevation << ", " << at.azimuth << "]";
        for (std::size_t t = 0; t < moves; ++t) {
          const int action = e.actions[k * moves + t];
          const Motion d = A::motion(action);
          out << (t ? ", " : "") << "[" << d.elevation << ", " << d.azimuth << "]";
          at = A::template move<G>(at, action);
          views << ", [" << at.elevation << ", " << at.azimuth << "]";
        }
        out << "], \"views\": [" << views.str() << "], \"error\": [";
        for (int t = 0; t < e.glimpses; ++t)
          out << (t ? ", " : "") << format_number(scale * e.at(v, s, t), "%.5g");
        out << "]}";
      }
    out << "]}";
  }
  out << "}}\n";
  if (!out) throw std::runtime_error("write_trajectories: writing " + file.string() + " failed");
}

}  // namespace lookaround::evaluation
