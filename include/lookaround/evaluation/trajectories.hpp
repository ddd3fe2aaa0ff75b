// trajectories.json: what every test episode of every method did (its viewgrid, start view,
// motions, the views it glimpsed and its error after each glimpse): made from the evaluator's
// records, written, and read back (TrajectorySet).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lookaround/evaluation/episode_errors.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/io/json.hpp"

namespace lookaround::evaluation {

/// Each method's episodes, by name, in table order.
using MethodEpisodes = std::vector<std::pair<std::string, EpisodeErrors>>;

/// One episode as trajectories.json holds it: positions and motions as (elevation, azimuth).
struct Trajectory {
  std::size_t viewgrid = 0;
  GridPosition start;
  std::vector<Motion> motions;      ///< the T - 1 actions' steps
  std::vector<GridPosition> views;  ///< the T positions glimpsed (views[0] = start)
  std::vector<double> errors;       ///< error x the set's scale after each glimpse
};
/// One method's episodes, in (viewgrid, start slot) order.
struct MethodTrajectories {
  std::string name;
  int glimpses = 0;  ///< T
  std::vector<Trajectory> episodes;
};
/// A run's trajectories.json in memory.
struct TrajectorySet {
  int elevations = 0, azimuths = 0;
  double error_scale = 1000.0;
  std::vector<MethodTrajectories> methods;
};

/// The trajectories of the evaluator's records: views follow the actions through A on G
/// (elevation clamped or wrapped as the environment does). A method whose episodes were not
/// recorded is refused.
template <ViewgridGeometry G, ActionSpaceType A>
TrajectorySet trajectory_set(const MethodEpisodes& methods, double scale = 1000.0) {
  TrajectorySet set{G::elevations, G::azimuths, scale, {}};
  for (const auto& [name, e] : methods) {
    const std::size_t episodes = e.viewgrids * static_cast<std::size_t>(e.starts);
    const auto moves = static_cast<std::size_t>(e.glimpses - 1);
    if (e.start_views.size() != episodes || e.actions.size() != episodes * moves)
      throw std::invalid_argument("write_trajectories: " + name +
                                  "'s episodes carry no start views and actions");
    MethodTrajectories m{name, e.glimpses, {}};
    for (std::size_t v = 0; v < e.viewgrids; ++v)
      for (int s = 0; s < e.starts; ++s) {
        const std::size_t k = e.episode(v, s);
        Trajectory tr;
        tr.viewgrid = v;
        tr.start = {e.start_views[k] / G::azimuths, e.start_views[k] % G::azimuths};
        GridPosition at = tr.start;
        tr.views.push_back(at);
        for (std::size_t t = 0; t < moves; ++t) {
          const int action = e.actions[k * moves + t];
          tr.motions.push_back(A::motion(action));
          at = A::template move<G>(at, action);
          tr.views.push_back(at);
        }
        for (int t = 0; t < e.glimpses; ++t) tr.errors.push_back(scale * e.at(v, s, t));
        m.episodes.push_back(std::move(tr));
      }
    set.methods.push_back(std::move(m));
  }
  return set;
}

/// Writes {"elevations": N, "azimuths": M, "error_scale": 1000, "methods": {"<name>":
/// {"glimpses": T, "episodes": [{"viewgrid": v, "start": [e, a], "motions": [[de, da], ...],
/// "views": [[e, a], ...], "error": [...]}, ...]}}}: motions are the T - 1 actions as (elevation,
/// azimuth) steps, views the T positions glimpsed (in the viewgrid's own frame, elevation
/// clamped as the environment does), errors x `scale` after each glimpse (5 significant digits).
inline void write_trajectories(const std::filesystem::path& file, const TrajectorySet& set) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("write_trajectories: cannot write " + file.string());
  out << "{\"elevations\": " << set.elevations << ", \"azimuths\": " << set.azimuths
      << ", \"error_scale\": " << json_number(set.error_scale) << ", \"methods\": {";
  for (std::size_t m = 0; m < set.methods.size(); ++m) {
    const auto& method = set.methods[m];
    out << (m ? ", " : "") << "\n\"" << method.name << "\": {\"glimpses\": " << method.glimpses
        << ", \"episodes\": [";
    for (std::size_t k = 0; k < method.episodes.size(); ++k) {
      const Trajectory& tr = method.episodes[k];
      out << (k ? "," : "") << "\n{\"viewgrid\": " << tr.viewgrid << ", \"start\": ["
          << tr.start.elevation << ", " << tr.start.azimuth << "], \"motions\": [";
      for (std::size_t t = 0; t < tr.motions.size(); ++t)
        out << (t ? ", " : "") << "[" << tr.motions[t].elevation << ", " << tr.motions[t].azimuth
            << "]";
      out << "], \"views\": [";
      for (std::size_t t = 0; t < tr.views.size(); ++t)
        out << (t ? ", " : "") << "[" << tr.views[t].elevation << ", " << tr.views[t].azimuth
            << "]";
      out << "], \"error\": [";
      for (std::size_t t = 0; t < tr.errors.size(); ++t)
        out << (t ? ", " : "") << format_number(tr.errors[t], "%.5g");
      out << "]}";
    }
    out << "]}";
  }
  out << "}}\n";
  if (!out) throw std::runtime_error("write_trajectories: writing " + file.string() + " failed");
}

/// The evaluator's records as trajectories.json (see the overload above).
template <ViewgridGeometry G, ActionSpaceType A>
void write_trajectories(const std::filesystem::path& file, const MethodEpisodes& methods,
                        double scale = 1000.0) {
  write_trajectories(file, trajectory_set<G, A>(methods, scale));
}

namespace detail {
inline const JsonValue& json_member(const JsonValue& v, const std::string& key,
                                    JsonValue::Kind kind, const std::string& where) {
  const JsonValue* m = v.find(key);
  if (!m) throw std::runtime_error(where + ": no \"" + key + "\"");
  if (m->kind != kind) throw std::runtime_error(where + ": \"" + key + "\" has the wrong type");
  return *m;
}
inline int json_int(const JsonValue& v, const std::string& where) {
  if (v.kind != JsonValue::Kind::number || v.number != std::floor(v.number) ||
      std::abs(v.number) > 1e9)
    throw std::runtime_error(where + ": expected an integer");
  return static_cast<int>(v.number);
}
/// [a, b] as a pair.
inline std::pair<int, int> json_pair(const JsonValue& p, const std::string& where) {
  if (p.kind != JsonValue::Kind::array || p.array.size() != 2)
    throw std::runtime_error(where + ": expected a pair [elevation, azimuth]");
  return {json_int(p.array[0], where), json_int(p.array[1], where)};
}
/// [[a, b], ...] as pairs.
inline std::vector<std::pair<int, int>> json_pairs(const JsonValue& v, const std::string& where) {
  if (v.kind != JsonValue::Kind::array) throw std::runtime_error(where + ": expected a list");
  std::vector<std::pair<int, int>> out;
  for (const JsonValue& p : v.array) out.push_back(json_pair(p, where));
  return out;
}
}  // namespace detail

/// Reads trajectories.json text (as write_trajectories writes it). Checks every episode's shape
/// (T views, T - 1 motions, T errors), its positions against the grid, and that each view follows
/// from the one before by its motion (azimuth wrapped; elevation clamped or wrapped); throws
/// std::runtime_error naming `what`, the method and the episode of a violation.
inline TrajectorySet parse_trajectories(std::string_view text,
                                        const std::string& what = "trajectories.json") {
  using detail::json_int;
  using K = JsonValue::Kind;
  const JsonValue doc = parse_json(text, what);
  if (doc.kind != K::object) throw std::runtime_error(what + ": not a JSON object");
  TrajectorySet set;
  set.elevations = json_int(detail::json_member(doc, "elevations", K::number, what), what);
  set.azimuths = json_int(detail::json_member(doc, "azimuths", K::number, what), what);
  // Bounds well past any viewgrid and budget (the examples allow T <= 64), so that what the
  // statistics allocate (T x N x M per method, motions within the grid) stays small.
  if (set.elevations < 1 || set.azimuths < 1 || set.elevations > 256 || set.azimuths > 256)
    throw std::runtime_error(what + ": the grid must have 1 to 256 elevations and azimuths, not " +
                             std::to_string(set.elevations) + " x " + std::to_string(set.azimuths));
  if (const JsonValue* s = doc.find("error_scale"); s && s->kind == K::number)
    set.error_scale = s->number;
  const int N = set.elevations, M = set.azimuths;
  const JsonValue& all = detail::json_member(doc, "methods", K::object, what);
  for (std::size_t i = 0; i < all.keys.size(); ++i) {
    const std::string& name = all.keys[i];
    const JsonValue& mv = all.values[i];
    const std::string where = what + ": " + name;
    MethodTrajectories m;
    m.name = name;
    m.glimpses = json_int(detail::json_member(mv, "glimpses", K::number, where), where);
    if (m.glimpses < 1 || m.glimpses > 1024)
      throw std::runtime_error(where + ": glimpses must be 1 to 1024");
    // behaviour() keeps a T x N x M landing map per method: 2^24 cells (128 MiB) at most.
    if (static_cast<long>(m.glimpses) * N * M > (1L << 24))
      throw std::runtime_error(where + ": " + std::to_string(m.glimpses) + " glimpses on a " +
                               std::to_string(N) + " x " + std::to_string(M) +
                               " grid are more than 2^24 landing cells");
    const auto T = static_cast<std::size_t>(m.glimpses);
    const auto& list = detail::json_member(mv, "episodes", K::array, where).array;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string at = where + ", episode " + std::to_string(k);
      const JsonValue& ev = list[k];
      Trajectory tr;
      const int viewgrid = json_int(detail::json_member(ev, "viewgrid", K::number, at), at);
      if (viewgrid < 0) throw std::runtime_error(at + ": a negative viewgrid index");
      tr.viewgrid = static_cast<std::size_t>(viewgrid);
      const auto [e0, a0] =
          detail::json_pair(detail::json_member(ev, "start", K::array, at), at + " start");
      tr.start = {e0, a0};
      for (const auto& [de, da] :
           detail::json_pairs(detail::json_member(ev, "motions", K::array, at), at + " motions"))
        tr.motions.push_back({de, da});
      for (const auto& [e, a] :
           detail::json_pairs(detail::json_member(ev, "views", K::array, at), at + " views"))
        tr.views.push_back({e, a});
      for (const JsonValue& x : detail::json_member(ev, "error", K::array, at).array) {
        if (x.kind != K::number) throw std::runtime_error(at + ": a non-numeric error");
        tr.errors.push_back(x.number);
      }
      if (tr.views.size() != T || tr.motions.size() + 1 != T || tr.errors.size() != T)
        throw std::runtime_error(at + ": " + std::to_string(tr.views.size()) + " views, " +
                                 std::to_string(tr.motions.size()) + " motions and " +
                                 std::to_string(tr.errors.size()) +
                                 " errors for T = " + std::to_string(T));
      if (!(tr.views[0] == tr.start))
        throw std::runtime_error(at + ": the first view is not the start view");
      for (std::size_t t = 0; t < T; ++t) {
        const GridPosition p = tr.views[t];
        if (p.elevation < 0 || p.elevation >= N || p.azimuth < 0 || p.azimuth >= M)
          throw std::runtime_error(at + ": view " + std::to_string(t) + " (" +
                                   std::to_string(p.elevation) + ", " + std::to_string(p.azimuth) +
                                   ") outside the " + std::to_string(N) + " x " +
                                   std::to_string(M) + " grid");
        if (t == 0) continue;
        const Motion d = tr.motions[t - 1];
        if (std::abs(d.elevation) > N || std::abs(d.azimuth) > M)
          throw std::runtime_error(at + ": motion " + std::to_string(t - 1) +
                                   " is larger than the grid");
        const GridPosition q = tr.views[t - 1];
        const int e = q.elevation + d.elevation;
        const int clamped = std::clamp(e, 0, N - 1), wrapped = ((e % N) + N) % N;
        if (p.azimuth != ((q.azimuth + d.azimuth) % M + M) % M ||
            (p.elevation != clamped && p.elevation != wrapped))
          throw std::runtime_error(at + ": view " + std::to_string(t) +
                                   " does not follow from the one before by its motion");
      }
      m.episodes.push_back(std::move(tr));
    }
    set.methods.push_back(std::move(m));
  }
  return set;
}

/// Reads a run folder's trajectories.json (see parse_trajectories).
inline TrajectorySet read_trajectories(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("read_trajectories: cannot open " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("read_trajectories: read error on " + file.string());
  return parse_trajectories(text.str(), file.string());
}

}  // namespace lookaround::evaluation
