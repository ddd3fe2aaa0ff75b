// Behaviour: what each method's motions did, from its trajectories (turns, motion sizes,
// distinct azimuths and views, stays, returns, the motion histogram and where each glimpse
// lands), overall and split by start elevation; behaviour.md and behaviour.json.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/evaluation/trajectories.hpp"

namespace lookaround::evaluation {

/// The (elevation, azimuth) steps the motion histogram spans: every motion recorded in the set,
/// and no motion.
struct MotionWindow {
  int min_elevation = 0, max_elevation = 0, min_azimuth = 0, max_azimuth = 0;
  int rows() const { return max_elevation - min_elevation + 1; }
  int columns() const { return max_azimuth - min_azimuth + 1; }
  /// Row-major, from (min_elevation, min_azimuth).
  std::size_t index(Motion m) const {
    return static_cast<std::size_t>((m.elevation - min_elevation) * columns() +
                                    (m.azimuth - min_azimuth));
  }
};

/// `a` relative to `from` on a ring of M azimuths, the shorter way round: in (-M/2, M/2].
inline int relative_azimuth(int a, int from, int M) {
  int d = ((a - from) % M + M) % M;
  if (2 * d > M) d -= M;
  return d;
}
/// The landing map's column of relative azimuth d: d + (M - 1) / 2 (the start is column
/// (M - 1) / 2; columns run from -(M - 1) / 2 to M / 2).
inline int relative_azimuth_column(int d, int M) {
  return d + (M - 1) / 2;
}

/// One group of episodes' behaviour. Shares are in [0, 1] (NaN when there are no motions).
struct BehaviourStats {
  static constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  std::size_t episodes = 0;
  std::size_t motions = 0;              ///< episodes x (T - 1)
  double turn_share = unknown;          ///< motions after which the azimuth differs
  double mean_abs_azimuth = unknown;    ///< |azimuth change| in steps, the shorter way round
  double mean_abs_elevation = unknown;  ///< |elevation change| in rows, as glimpsed
  double stay_share = unknown;          ///< glimpses 2..T on the view just before (no motion made)
  double return_share = unknown;   ///< glimpses 2..T on an earlier view, not the one just before
  double clamped_share = unknown;  ///< motions whose elevation step the boundary cut or wrapped
  double mean_distinct_azimuths = unknown;
  double mean_distinct_views = unknown;
  std::vector<double> distinct_azimuths;  ///< [k - 1]: share of episodes seeing k azimuths, k <= T
  std::vector<double> distinct_views;     ///< [k - 1]: share of episodes seeing k views
  std::vector<double> motion_share;       ///< share of motions per window cell (row-major)
};

/// One method's behaviour. landing[t][e * M + c]: the share of its episodes whose glimpse t + 1
/// is at elevation e and relative azimuth column c (relative_azimuth_column of the azimuth
/// relative to the start).
struct MethodBehaviour {
  std::string name;
  int glimpses = 0;
  BehaviourStats all;
  std::vector<BehaviourStats> by_start_elevation;  ///< [e]; episodes == 0 where none started
  std::vector<std::vector<double>> landing;
};

struct Behaviour {
  int elevations = 0, azimuths = 0;
  MotionWindow window;
  std::vector<MethodBehaviour> methods;  ///< the set's methods with T >= 2 and episodes, in order
};

namespace detail {
/// Counts over a group of episodes, turned into shares by finish().
struct BehaviourCounts {
  std::size_t episodes = 0, motions = 0, turns = 0, stays = 0, returns = 0, clamped = 0;
  double abs_azimuth = 0, abs_elevation = 0, distinct_azimuths = 0, distinct_views = 0;
  std::vector<std::size_t> azimuth_hist, view_hist, motion_hist;

  void add(const Trajectory& tr, int M, const MotionWindow& w) {
    const std::size_t T = tr.views.size();
    if (azimuth_hist.empty()) {
      azimuth_hist.assign(T, 0);
      view_hist.assign(T, 0);
      motion_hist.assign(static_cast<std::size_t>(w.rows() * w.columns()), 0);
    }
    ++episodes;
    std::set<int> azimuths;
    std::set<std::pair<int, int>> views;
    for (std::size_t t = 0; t < T; ++t) {
      const GridPosition p = tr.views[t];
      azimuths.insert(p.azimuth);
      views.insert({p.elevation, p.azimuth});
      if (t == 0) continue;
      const GridPosition q = tr.views[t - 1];
      const Motion m = tr.motions[t - 1];
      ++motions;
      const int da = relative_azimuth(p.azimuth, q.azimuth, M);
      const int de = p.elevation - q.elevation;
      turns += da != 0;
      abs_azimuth += std::abs(da);
      abs_elevation += std::abs(de);
      clamped += de != m.elevation;
      if (p == q) {
        ++stays;
      } else {
        for (std::size_t k = 0; k + 1 < t; ++k)
          if (tr.views[k] == p) {
            ++returns;
            break;
          }
      }
      ++motion_hist[w.index(m)];
    }
    distinct_azimuths += static_cast<double>(azimuths.size());
    distinct_views += static_cast<double>(views.size());
    ++azimuth_hist[azimuths.size() - 1];
    ++view_hist[views.size() - 1];
  }
  BehaviourStats finish(std::size_t T, const MotionWindow& w) const {
    BehaviourStats s;
    s.episodes = episodes;
    s.motions = motions;
    const auto share = [](double x, std::size_t n) {
      return n ? x / static_cast<double>(n) : BehaviourStats::unknown;
    };
    s.turn_share = share(static_cast<double>(turns), motions);
    s.mean_abs_azimuth = share(abs_azimuth, motions);
    s.mean_abs_elevation = share(abs_elevation, motions);
    s.stay_share = share(static_cast<double>(stays), motions);
    s.return_share = share(static_cast<double>(returns), motions);
    s.clamped_share = share(static_cast<double>(clamped), motions);
    s.mean_distinct_azimuths = share(distinct_azimuths, episodes);
    s.mean_distinct_views = share(distinct_views, episodes);
    const auto shares = [&](const std::vector<std::size_t>& h, std::size_t size, std::size_t n) {
      std::vector<double> out(size, n ? 0.0 : BehaviourStats::unknown);
      for (std::size_t k = 0; k < h.size() && n; ++k) out[k] = share(static_cast<double>(h[k]), n);
      return out;
    };
    s.distinct_azimuths = shares(azimuth_hist, T, episodes);
    s.distinct_views = shares(view_hist, T, episodes);
    s.motion_share = shares(motion_hist, static_cast<std::size_t>(w.rows() * w.columns()), motions);
    return s;
  }
};
}  // namespace detail

/// The behaviour of every method of `set` that moves (T >= 2; one-view is left out) in at least
/// one episode. Expects
/// consistent trajectories (as trajectory_set makes and parse_trajectories checks); an episode's
/// start is its first view.
inline Behaviour behaviour(const TrajectorySet& set) {
  const int N = set.elevations, M = set.azimuths;
  if (N < 1 || M < 1) throw std::invalid_argument("behaviour: the grid must not be empty");
  Behaviour b;
  b.elevations = N;
  b.azimuths = M;
  for (const auto& m : set.methods)
    for (const auto& tr : m.episodes)
      for (const Motion& d : tr.motions) {
        b.window.min_elevation = std::min(b.window.min_elevation, d.elevation);
        b.window.max_elevation = std::max(b.window.max_elevation, d.elevation);
        b.window.min_azimuth = std::min(b.window.min_azimuth, d.azimuth);
        b.window.max_azimuth = std::max(b.window.max_azimuth, d.azimuth);
      }
  for (const auto& m : set.methods) {
    if (m.glimpses < 2 || m.episodes.empty()) continue;
    const auto T = static_cast<std::size_t>(m.glimpses);
    detail::BehaviourCounts all;
    std::vector<detail::BehaviourCounts> by(static_cast<std::size_t>(N));
    MethodBehaviour mb;
    mb.name = m.name;
    mb.glimpses = m.glimpses;
    mb.landing.assign(T, std::vector<double>(static_cast<std::size_t>(N * M), 0.0));
    for (std::size_t k = 0; k < m.episodes.size(); ++k) {
      const Trajectory& tr = m.episodes[k];
      if (tr.views.size() != T || tr.motions.size() + 1 != T)
        throw std::invalid_argument("behaviour: " + m.name + "'s episode " + std::to_string(k) +
                                    " does not have T = " + std::to_string(T) + " views");
      for (const GridPosition& p : tr.views)
        if (p.elevation < 0 || p.elevation >= N || p.azimuth < 0 || p.azimuth >= M)
          throw std::invalid_argument("behaviour: " + m.name + "'s episode " + std::to_string(k) +
                                      " leaves the grid");
      const GridPosition start = tr.views[0];
      all.add(tr, M, b.window);
      by[static_cast<std::size_t>(start.elevation)].add(tr, M, b.window);
      for (std::size_t t = 0; t < T; ++t) {
        const int c =
            relative_azimuth_column(relative_azimuth(tr.views[t].azimuth, start.azimuth, M), M);
        mb.landing[t][static_cast<std::size_t>(tr.views[t].elevation * M + c)] += 1.0;
      }
    }
    for (auto& map : mb.landing)
      for (double& x : map)
        x = m.episodes.empty() ? 0.0 : x / static_cast<double>(m.episodes.size());
    mb.all = all.finish(T, b.window);
    for (const auto& c : by) mb.by_start_elevation.push_back(c.finish(T, b.window));
    b.methods.push_back(std::move(mb));
  }
  return b;
}

/// The most frequent motion of `s` and its share (the first in window order on a tie).
inline std::pair<Motion, double> top_motion(const BehaviourStats& s, const MotionWindow& w) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < s.motion_share.size(); ++k)
    if (s.motion_share[k] > s.motion_share[best]) best = k;
  const int cols = w.columns();
  return {{static_cast<int>(best) / cols + w.min_elevation,
           static_cast<int>(best) % cols + w.min_azimuth},
          s.motion_share.empty() ? BehaviourStats::unknown : s.motion_share[best]};
}

namespace detail {
inline std::string percent(double share) {
  return std::isfinite(share) ? format_number(100.0 * share, "%.1f") + " %" : "-";
}
/// "+2", "0", "-1" (printf: GCC 12 warns falsely, -Wrestrict, on "+" + std::to_string).
inline std::string signed_step(int x) {
  char buf[16];
  std::snprintf(buf, sizeof buf, x ? "%+d" : "%d", x);
  return buf;
}
inline std::string behaviour_row(const std::string& lead, const BehaviourStats& s,
                                 const MotionWindow& w) {
  const auto [m, share] = top_motion(s, w);
  return "| " + lead + " | " + std::to_string(s.episodes) + " | " + percent(s.turn_share) + " | " +
         format_number(s.mean_abs_azimuth) + " | " + format_number(s.mean_abs_elevation) + " | " +
         format_number(s.mean_distinct_azimuths) + " | " + format_number(s.mean_distinct_views) +
         " | " + percent(s.stay_share) + " | " + percent(s.return_share) + " | " +
         percent(s.clamped_share) + " | (" + signed_step(m.elevation) + ", " +
         signed_step(m.azimuth) + ") " + percent(share) + " |\n";
}
/// "e2": appended, not concatenated ("e" + ...), which GCC 12 warns about falsely (-Wrestrict).
inline std::string elevation_name(int e) {
  std::string s = "e";
  s += std::to_string(e);
  return s;
}
inline std::string elevation_label(int e, int N) {
  std::string s = elevation_name(e);
  s += " (";
  s += format_number(-90.0 + 180.0 * (e + 0.5) / N, "%+.1f");
  s += " deg)";
  return s;
}
}  // namespace detail

/// behaviour.md: the tables of `b` (the same text lookaround_inspect prints).
inline std::string behaviour_markdown(const Behaviour& b) {
  using detail::percent;
  const int N = b.elevations;
  std::string out =
      "# Behaviour: what each method's motions did\n\n"
      "From the run's trajectories.json (every test episode of every method), on the " +
      std::to_string(N) + " x " + std::to_string(b.azimuths) +
      " viewgrid; methods that make no motion are left out. Per method: *turn* the share of "
      "motions after which the azimuth differs; *abs d-az* and *abs d-el* the mean size of a "
      "motion in grid steps (azimuth the shorter way round, elevation as glimpsed); *azimuths* "
      "and *views* the distinct azimuths and views an episode sees (mean, of T glimpses); "
      "*stay* glimpses 2..T on the view just before; *return* glimpses 2..T on an earlier view "
      "that is not the one just before; *clamped* motions whose elevation step the boundary cut; "
      "*top motion* the most frequent (d-el, d-az) and its share. Definitions: "
      "docs/behaviour.md.\n\n";
  const std::string header =
      " | episodes | turn | abs d-az | abs d-el | azimuths | views | stay | return | clamped | "
      "top motion |\n";
  const std::string rule = "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  out += "## All start elevations\n\n| method" + header + "|---" + rule.substr(5);
  for (const auto& m : b.methods) out += detail::behaviour_row(m.name, m.all, b.window);
  out +=
      "\n## By start elevation (e0 lowest)\n\n| method, start" + header + "|---" + rule.substr(5);
  for (const auto& m : b.methods)
    for (int e = 0; e < N; ++e) {
      const auto& s = m.by_start_elevation[static_cast<std::size_t>(e)];
      if (s.episodes)
        out += detail::behaviour_row(m.name + ", " + detail::elevation_label(e, N), s, b.window);
    }
  std::size_t T = 0;
  for (const auto& m : b.methods) T = std::max(T, static_cast<std::size_t>(m.glimpses));
  const auto histogram = [&](const std::string& title, auto member) {
    out += "\n## " + title + " (share of episodes)\n\n| method | start";
    for (std::size_t k = 1; k <= T; ++k) out += " | " + std::to_string(k);
    out += " | mean |\n|---|---";
    for (std::size_t k = 0; k <= T; ++k) out += "|---:";
    out += "|\n";
    const auto row = [&](const std::string& name, const std::string& start,
                         const BehaviourStats& s) {
      const auto& [hist, mean] = member(s);
      out += "| " + name + " | " + start;
      for (std::size_t k = 0; k < T; ++k) out += " | " + (k < hist.size() ? percent(hist[k]) : "-");
      out += " | " + format_number(mean) + " |\n";
    };
    for (const auto& m : b.methods) {
      row(m.name, "all", m.all);
      for (int e = 0; e < N; ++e)
        if (m.by_start_elevation[static_cast<std::size_t>(e)].episodes)
          row(m.name, detail::elevation_name(e), m.by_start_elevation[static_cast<std::size_t>(e)]);
    }
  };
  histogram("Distinct azimuths per episode", [](const BehaviourStats& s) {
    return std::pair<const std::vector<double>&, double>(s.distinct_azimuths,
                                                         s.mean_distinct_azimuths);
  });
  histogram("Distinct views per episode", [](const BehaviourStats& s) {
    return std::pair<const std::vector<double>&, double>(s.distinct_views, s.mean_distinct_views);
  });
  const MotionWindow& w = b.window;
  out += "\n## Motions (share of each method's motions; rows d-el, columns d-az)\n";
  for (const auto& m : b.methods) {
    out += "\n### " + m.name + "\n\n| d-el \\ d-az";
    for (int a = w.min_azimuth; a <= w.max_azimuth; ++a) out += " | " + detail::signed_step(a);
    out += " |\n|---";
    for (int a = w.min_azimuth; a <= w.max_azimuth; ++a) out += "|---:";
    out += "|\n";
    for (int e = w.max_elevation; e >= w.min_elevation; --e) {
      out += "| " + detail::signed_step(e);
      for (int a = w.min_azimuth; a <= w.max_azimuth; ++a)
        out += " | " + percent(m.all.motion_share[w.index({e, a})]);
      out += " |\n";
    }
  }
  return out;
}

namespace detail {
inline std::string json_list(const std::vector<double>& x) {
  std::string out = "[";
  for (std::size_t k = 0; k < x.size(); ++k) out += (k ? ", " : "") + json_number(x[k]);
  return out + "]";
}
inline std::string behaviour_json(const BehaviourStats& s, const MotionWindow& w) {
  std::string motions = "[";
  for (int e = w.min_elevation; e <= w.max_elevation; ++e) {
    const auto from =
        s.motion_share.begin() + static_cast<std::ptrdiff_t>(w.index({e, w.min_azimuth}));
    motions += (e > w.min_elevation ? ", " : "") +
               json_list(std::vector<double>(from, from + w.columns()));
  }
  motions += "]";
  return "\"episodes\": " + std::to_string(s.episodes) +
         ", \"motions\": " + std::to_string(s.motions) +
         ", \"turn_share\": " + json_number(s.turn_share) +
         ", \"mean_abs_d_azimuth\": " + json_number(s.mean_abs_azimuth) +
         ", \"mean_abs_d_elevation\": " + json_number(s.mean_abs_elevation) +
         ", \"stay_share\": " + json_number(s.stay_share) +
         ", \"return_share\": " + json_number(s.return_share) +
         ", \"clamped_share\": " + json_number(s.clamped_share) +
         ", \"mean_distinct_azimuths\": " + json_number(s.mean_distinct_azimuths) +
         ", \"mean_distinct_views\": " + json_number(s.mean_distinct_views) +
         ", \"distinct_azimuths_histogram\": " + json_list(s.distinct_azimuths) +
         ", \"distinct_views_histogram\": " + json_list(s.distinct_views) +
         ", \"motion_histogram\": " + motions;
}
}  // namespace detail

/// behaviour.json: {"elevations", "azimuths", "motion_window": {"elevation": [lo, hi],
/// "azimuth": [lo, hi]}, "methods": {"<name>": {"glimpses", "all": {stats},
/// "by_start_elevation": [{"start_elevation": e, stats}, ...], "landing": [t][e][column]}}};
/// histograms start at 1 distinct, motion_histogram rows run from the lowest d-el, columns from
/// the lowest d-az, landing columns from relative azimuth -(M - 1) / 2.
inline std::string behaviour_json(const Behaviour& b) {
  const MotionWindow& w = b.window;
  std::string out = "{\"elevations\": " + std::to_string(b.elevations) +
                    ", \"azimuths\": " + std::to_string(b.azimuths) +
                    ", \"motion_window\": {\"elevation\": [" + std::to_string(w.min_elevation) +
                    ", " + std::to_string(w.max_elevation) + "], \"azimuth\": [" +
                    std::to_string(w.min_azimuth) + ", " + std::to_string(w.max_azimuth) +
                    "]}, \"methods\": {";
  for (std::size_t k = 0; k < b.methods.size(); ++k) {
    const auto& m = b.methods[k];
    out += std::string(k ? "," : "") + "\n  " + json_string(m.name) +
           ": {\"glimpses\": " + std::to_string(m.glimpses) + ",\n    \"all\": {" +
           detail::behaviour_json(m.all, w) + "},\n    \"by_start_elevation\": [";
    bool first = true;
    for (int e = 0; e < b.elevations; ++e) {
      const auto& s = m.by_start_elevation[static_cast<std::size_t>(e)];
      if (!s.episodes) continue;
      out += std::string(first ? "" : ",") + "\n      {\"start_elevation\": " + std::to_string(e) +
             ", " + detail::behaviour_json(s, w) + "}";
      first = false;
    }
    out += "],\n    \"landing\": [";
    for (std::size_t t = 0; t < m.landing.size(); ++t) {
      out += t ? ", [" : "[";
      for (int e = 0; e < b.elevations; ++e) {
        const auto from = m.landing[t].begin() + static_cast<std::ptrdiff_t>(e * b.azimuths);
        out += (e ? ", " : "") + detail::json_list(std::vector<double>(from, from + b.azimuths));
      }
      out += "]";
    }
    out += "]}";
  }
  return out + "}}\n";
}

/// Writes behaviour.md and behaviour.json of `b` into `folder`.
inline void write_behaviour_tables(const std::filesystem::path& folder, const Behaviour& b) {
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"behaviour.md", behaviour_markdown(b)},
        {"behaviour.json", behaviour_json(b)}}) {
    std::ofstream out(folder / name);
    out << text;
    if (!out)
      throw std::runtime_error("write_behaviour_tables: cannot write " + (folder / name).string());
  }
}

}  // namespace lookaround::evaluation
