// The stopping table: per threshold, the mean glimpses used and the final error (x1000, each
// with its standard error over viewgrids), beside the fixed-T methods' error after each glimpse
// (a Pareto table), as markdown and JSON, and whether stopping beat the fixed budget.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/episode_errors.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/stopping/fit_error_head.hpp"
#include "lookaround/stopping/stopping_episodes.hpp"

namespace lookaround::stopping {

/// One threshold's outcome over the test episodes (x1000 where an error).
struct StoppingPoint {
  double threshold = 0;  ///< x1000
  double glimpses = 0, glimpses_sem = evaluation::MethodResult::unknown;
  double error = 0, error_sem = evaluation::MethodResult::unknown;
};

/// Mean glimpses and final error per threshold: each viewgrid's mean over its starts, then the
/// mean over viewgrids and its standard error (the evaluation's summary).
inline std::vector<StoppingPoint> summarize_stopping(const StoppingEpisodes& s) {
  std::vector<StoppingPoint> out;
  const auto per = static_cast<std::size_t>(s.starts);
  for (std::size_t k = 0; k < s.thresholds.size(); ++k) {
    std::vector<double> g(s.viewgrids, 0.0), e(s.viewgrids, 0.0);
    for (std::size_t v = 0; v < s.viewgrids; ++v) {
      for (std::size_t j = 0; j < per; ++j) {
        const StoppedEpisode& ep = s.episodes[k][v * per + j];
        g[v] += ep.glimpses;
        e[v] += 1000.0 * ep.error;
      }
      g[v] /= static_cast<double>(per);
      e[v] /= static_cast<double>(per);
    }
    const auto mean = [](const std::vector<double>& x) {
      double m = 0;
      for (double v : x) m += v;
      return m / static_cast<double>(x.size());
    };
    out.push_back({1000.0 * s.thresholds[k], mean(g), evaluation::standard_error(g), mean(e),
                   evaluation::standard_error(e)});
  }
  return out;
}

/// A fixed-T method's error after `glimpses` (1-based, fractional), linearly interpolated
/// between its per-glimpse errors: the fixed budget at the same mean cost.
inline double error_at(const evaluation::MethodResult& r, double glimpses) {
  const auto& p = r.per_t;
  if (p.empty() || !(glimpses >= 1)) return evaluation::MethodResult::unknown;
  if (glimpses >= static_cast<double>(p.size())) return p.back();
  const auto lo = static_cast<std::size_t>(std::floor(glimpses));
  const double w = glimpses - static_cast<double>(lo);
  return (1 - w) * p[lo - 1] + w * (lo < p.size() ? p[lo] : p[lo - 1]);
}

/// A threshold (x1000) as the tables print it, to 3 significant digits (stopping.json keeps
/// every digit): "inf" for +inf.
inline std::string threshold_text(double v) {
  return std::isinf(v) ? std::string("inf") : evaluation::format_number(v, "%.3g");
}

/// Everything the stopping table shows.
struct StoppingReport {
  int budget = 0;  ///< T_max
  std::vector<StoppingPoint> points;
  /// The fixed-T rows beside it (e.g. lookaround, rnd-actions), their per_t over 1..T_max; the
  /// first is the one stopping is judged against.
  std::vector<std::pair<std::string, evaluation::MethodResult>> fixed;
  FitReport fit;
  std::string thresholds_from;  ///< how the thresholds were chosen

  /// Thresholds reaching the first fixed row's error at T_max with fewer mean glimpses.
  std::vector<std::size_t> winners() const {
    std::vector<std::size_t> w;
    if (fixed.empty() || fixed.front().second.per_t.empty()) return w;
    const double target = fixed.front().second.per_t.back();
    for (std::size_t k = 0; k < points.size(); ++k)
      if (points[k].error <= target && points[k].glimpses < budget) w.push_back(k);
    return w;
  }
};

/// The verdict sentence of stopping.md.
inline std::string stopping_verdict(const StoppingReport& r) {
  using evaluation::format_number;
  if (r.fixed.empty()) return "No fixed-T method to compare with.";
  const auto& [name, fixed] = r.fixed.front();
  const double target = fixed.per_t.back();
  const auto w = r.winners();
  std::string s = "Fixed-T " + name + " reaches " + format_number(target) +
                  " x1000 after T_max = " + std::to_string(r.budget) + " glimpses. ";
  if (!w.empty()) {
    const StoppingPoint& p = r.points[w.front()];
    return s + "Yes: stopping at threshold " + threshold_text(p.threshold) + " reaches " +
           format_number(p.error) + " x1000 with " + format_number(p.glimpses) +
           " glimpses on average (" + std::to_string(w.size()) + " of " +
           std::to_string(r.points.size()) + " thresholds do).";
  }
  // The nearest miss: the threshold whose error is lowest among those using fewer glimpses.
  const StoppingPoint* best = nullptr;
  for (const auto& p : r.points)
    if (p.glimpses < r.budget && (!best || p.error < best->error)) best = &p;
  s += "No: no threshold reaches it with fewer than " + std::to_string(r.budget) + " mean glimpses";
  if (best)
    s += "; the lowest error with fewer is " + format_number(best->error) + " x1000 (threshold " +
         threshold_text(best->threshold) + ", " + format_number(best->glimpses) +
         " glimpses), where fixed-T " + name + " has " +
         format_number(error_at(fixed, best->glimpses)) + " at the same mean budget";
  return s + ".";
}

/// stopping.md: the rule, the two tables and the verdict.
inline std::string stopping_markdown(const StoppingReport& r) {
  using evaluation::format_number;
  const auto sem = [](double v) { return std::isfinite(v) ? format_number(v) : std::string(); };
  std::string md;
  // One table cell, appended piece by piece (GCC 12 misreads chains of + on strings here).
  const auto cell = [&md](const std::string& text) {
    md += ' ';
    md += text;
    md += " |";
  };
  md = "# Stopping at an error threshold\n\n"
       "Each episode ends at the first glimpse whose estimated error (the error head, an MLP on "
       "the agent's state fitted to the log reconstruction error of the frozen agent's episodes "
       "of training viewgrids) is at most the threshold, or at T_max = " +
       std::to_string(r.budget) +
       "; the reconstruction at the stop is the final one. Test episodes as the evaluation's "
       "(same start views, seen views pasted). Errors x1000, ± the standard error over "
       "viewgrids. Thresholds: " +
       r.thresholds_from + ". Error head: " + std::to_string(r.fit.samples) +
       " glimpses, loss (MSE of log error) " + format_number(r.fit.initial_loss, "%.4f") + " -> " +
       format_number(r.fit.final_loss, "%.4f") + ".\n\n" + stopping_verdict(r) +
       "\n\n| threshold | mean glimpses | ± | error | ± |";
  for (const auto& f : r.fixed) md += " fixed-T " + f.first + " at that mean |";
  md += "\n|---:|---:|---:|---:|---:|";
  for (std::size_t k = 0; k < r.fixed.size(); ++k) md += "---:|";
  md += "\n";
  for (const auto& p : r.points) {
    md += "| " + threshold_text(p.threshold) + " | " + format_number(p.glimpses) + " | " +
          sem(p.glimpses_sem) + " | " + format_number(p.error) + " | " + sem(p.error_sem) + " |";
    for (const auto& f : r.fixed) cell(format_number(error_at(f.second, p.glimpses)));
    md += "\n";
  }
  md += "\nFixed-T methods, error after each glimpse t:\n\n| t |";
  for (const auto& f : r.fixed) md += " " + f.first + " | ± |";
  md += "\n|---:|";
  for (std::size_t k = 0; k < r.fixed.size(); ++k) md += "---:|---:|";
  md += "\n";
  for (int t = 1; t <= r.budget; ++t) {
    md += "| " + std::to_string(t) + " |";
    for (const auto& f : r.fixed) {
      const auto k = static_cast<std::size_t>(t - 1);
      const bool has = k < f.second.per_t.size();
      cell(has ? format_number(f.second.per_t[k]) : std::string("-"));
      cell(has && k < f.second.per_t_sem.size() ? sem(f.second.per_t_sem[k]) : std::string());
    }
    md += "\n";
  }
  return md;
}

/// stopping.json: the same figures.
inline std::string stopping_json(
    const StoppingReport& r, const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  using evaluation::json_number, evaluation::json_string;
  std::string j = "{\n";
  for (const auto& [k, v] : extra) j += "  " + json_string(k) + ": " + v + ",\n";
  j += "  \"budget\": " + std::to_string(r.budget) +
       ",\n  \"thresholds_from\": " + json_string(r.thresholds_from) +
       ",\n  \"fit\": {\"samples\": " + std::to_string(r.fit.samples) +
       ", \"initial_loss\": " + json_number(r.fit.initial_loss) +
       ", \"final_loss\": " + json_number(r.fit.final_loss) +
       "},\n  \"reaches_fixed\": " + (r.winners().empty() ? "false" : "true") +
       ",\n  \"thresholds\": [";
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const auto& p = r.points[k];
    j += std::string(k ? "," : "") + "\n    {\"threshold\": " +
         (std::isinf(p.threshold) ? std::string("\"inf\"") : json_number(p.threshold)) +
         ", \"mean_glimpses\": " + json_number(p.glimpses) +
         ", \"mean_glimpses_sem\": " + json_number(p.glimpses_sem) +
         ", \"error\": " + json_number(p.error) + ", \"error_sem\": " + json_number(p.error_sem) +
         "}";
  }
  j += "\n  ],\n  \"fixed\": {";
  for (std::size_t k = 0; k < r.fixed.size(); ++k) {
    j += std::string(k ? "," : "") + "\n    " + json_string(r.fixed[k].first) + ": [";
    const auto& p = r.fixed[k].second.per_t;
    for (std::size_t t = 0; t < p.size(); ++t) j += (t ? ", " : "") + json_number(p[t]);
    j += "]";
  }
  return j + "\n  }\n}\n";
}

}  // namespace lookaround::stopping
