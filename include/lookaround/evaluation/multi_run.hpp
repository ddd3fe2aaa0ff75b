// Results over several runs: over seeds (the paper averages three), each method's mean and sample
// standard deviation (seeds.md, seeds.json); over budgets T (Fig. S4), one table of the methods'
// errors after each glimpse per trained T.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/results.hpp"

namespace lookaround::evaluation {

/// One run's table and the seed it was made with.
using SeedRuns = std::vector<std::pair<std::uint64_t, Results>>;

/// Mean and sample standard deviation (n - 1; NaN for one value) of a method's metric.
struct Spread {
  double mean = 0;
  double sd = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> values;  ///< one per run that has the method, in run order
};

/// Mean and standard deviation of a list of values.
inline Spread spread(std::vector<double> values) {
  Spread s;
  s.values = std::move(values);
  const auto n = static_cast<double>(s.values.size());
  if (s.values.empty()) return s;
  for (double v : s.values) s.mean += v;
  s.mean /= n;
  if (s.values.size() < 2) return s;
  double ss = 0;
  for (double v : s.values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / (n - 1));
  return s;
}

/// Every method of any run, in the order the runs first name them.
inline std::vector<std::string> seed_methods(const SeedRuns& runs) {
  std::vector<std::string> names;
  for (const auto& [seed, r] : runs)
    for (const auto& n : r.names())
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

/// A method's average (adversarial = false) or adversarial error over the runs that have it.
inline Spread method_spread(const SeedRuns& runs, const std::string& method, bool adversarial) {
  std::vector<double> v;
  for (const auto& [seed, r] : runs)
    if (r.contains(method))
      v.push_back(adversarial ? r.at(method).adversarial : r.at(method).average);
  return spread(std::move(v));
}

/// Markdown: method | average mean ± sd | adversarial mean ± sd | each seed's average.
inline void print_seed_summary(std::ostream& out, const SeedRuns& runs) {
  const auto pm = [](const Spread& s) {
    return format_number(s.mean) + " ± " + (std::isfinite(s.sd) ? format_number(s.sd) : "-");
  };
  out << "| method | average (mean ± sd) | adversarial (mean ± sd) |";
  for (const auto& [seed, r] : runs) out << " seed " << seed << " |";
  out << "\n|---|---:|---:|";
  for (std::size_t k = 0; k < runs.size(); ++k) out << "---:|";
  out << "\n";
  for (const auto& m : seed_methods(runs)) {
    out << "| " << m << " | " << pm(method_spread(runs, m, false)) << " | "
        << pm(method_spread(runs, m, true)) << " |";
    for (const auto& [seed, r] : runs)
      out << " " << (r.contains(m) ? format_number(r.at(m).average) : "-") << " |";
    out << "\n";
  }
}

/// seeds.md (the table, errors x 1000) and seeds.json ({"seeds": [...], "methods": {"<name>":
/// {"average": {"mean", "sd", "values"}, "adversarial": {...}}}}; an unknown sd is null) in `dir`.
inline void write_seed_summary(const std::filesystem::path& dir, const SeedRuns& runs) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream md(dir / "seeds.md");
    md << "Errors x1000 over " << runs.size() << " seeds (sample standard deviation):\n\n";
    print_seed_summary(md, runs);
    if (!md)
      throw std::runtime_error("write_seed_summary: cannot write " + (dir / "seeds.md").string());
  }
  const auto json = [](const Spread& s) {
    std::ostringstream o;
    o << "{\"mean\": " << json_number(s.mean) << ", \"sd\": " << json_number(s.sd)
      << ", \"values\": [";
    for (std::size_t k = 0; k < s.values.size(); ++k)
      o << (k ? ", " : "") << json_number(s.values[k]);
    o << "]}";
    return o.str();
  };
  std::ofstream js(dir / "seeds.json");
  js << "{\"seeds\": [";
  for (std::size_t k = 0; k < runs.size(); ++k) js << (k ? ", " : "") << runs[k].first;
  js << "], \"methods\": {";
  const auto names = seed_methods(runs);
  for (std::size_t k = 0; k < names.size(); ++k)
    js << (k ? ", " : "") << "\"" << names[k]
       << "\": {\"average\": " << json(method_spread(runs, names[k], false))
       << ", \"adversarial\": " << json(method_spread(runs, names[k], true)) << "}";
  js << "}}\n";
  if (!js)
    throw std::runtime_error("write_seed_summary: cannot write " + (dir / "seeds.json").string());
}

/// Fig. S4's table: each run's `methods` (those it has) as rows "<method> T=<T>", in run order,
/// after the first run's `first` row (e.g. one-view, the same in every run of a shared stage).
inline Results budget_results(const std::vector<std::pair<int, Results>>& runs,
                              const std::vector<std::string>& methods,
                              const std::string& first = "one-view") {
  Results out;
  if (!runs.empty() && runs.front().second.contains(first))
    out.set(first, runs.front().second.at(first));
  for (const auto& m : methods)
    for (const auto& [T, r] : runs)
      if (r.contains(m)) out.set(m + " T=" + std::to_string(T), r.at(m));
  return out;
}

}  // namespace lookaround::evaluation
