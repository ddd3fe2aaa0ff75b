// Results: each method's summary by name, in the order methods were added, and its three
// renderings: a markdown table (stdout), results.json and results.csv.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/episode_errors.hpp"

namespace lookaround::evaluation {

/// Each method's summary by name, and its table, JSON and CSV.
class Results {
 public:
  /// Adds or replaces a method (a replaced method keeps its place).
  void set(const std::string& name, MethodResult result) {
    if (name.empty()) throw std::invalid_argument("Results: a method needs a name");
    if (!methods_.count(name)) names_.push_back(name);
    methods_[name] = std::move(result);
  }
  bool contains(const std::string& name) const { return methods_.count(name) != 0; }
  const MethodResult& at(const std::string& name) const {
    const auto it = methods_.find(name);
    if (it == methods_.end()) throw std::out_of_range("Results: no method named '" + name + "'");
    return it->second;
  }
  /// Method names in the order they were added.
  const std::vector<std::string>& names() const { return names_; }
  std::size_t size() const { return names_.size(); }
  /// The longest per_t of any method.
  std::size_t max_glimpses() const {
    std::size_t t = 0;
    for (const auto& [name, r] : methods_) t = std::max(t, r.per_t.size());
    return t;
  }

 private:
  std::vector<std::string> names_;
  std::map<std::string, MethodResult> methods_;
};

/// A number for a table ("nan" when not finite), printf-formatted.
inline std::string format_number(double v, const char* format = "%.2f") {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
/// A number for JSON: 6 significant digits, null when not finite.
inline std::string json_number(double v) {
  return std::isfinite(v) ? format_number(v, "%.6g") : "null";
}
/// A JSON string literal, quotes, backslashes and control characters escaped.
inline std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

namespace detail {
inline std::string number(double v, const char* format = "%.2f") {
  return format_number(v, format);
}
// A standard error for the table: blank when unknown.
inline std::string sem(double v) {
  return std::isfinite(v) ? number(v) : std::string();
}
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
// "" when there is no usable baseline, else the improvement in percent.
inline std::string improvement(const Results& r, const std::string& name,
                               const std::string& baseline, const char* format) {
  if (!r.contains(baseline) || !(r.at(baseline).average > 0)) return "";
  return number(improvement_percent(r.at(name).average, r.at(baseline).average), format);
}
inline void write_text(const std::filesystem::path& path, const std::string& text,
                       const char* who) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error(std::string(who) + ": cannot create " + path.string());
  out << text;
  out.close();
  if (!out) throw std::runtime_error(std::string(who) + ": write error on " + path.string());
}
}  // namespace detail

/// The markdown table: method, average and adversarial (x 1000) each with its standard error
/// over viewgrids (the ± columns), % better than `baseline` on the average (blank for the
/// baseline itself or without one), and the per-glimpse errors.
inline std::string markdown_table(const Results& r, const std::string& baseline = "one-view") {
  std::ostringstream out;
  out << "| method | average | ± | adversarial | ± | % better than " << baseline
      << " (average) | per-t |\n|---|---:|---:|---:|---:|---:|---|\n";
  for (const std::string& name : r.names()) {
    const MethodResult& m = r.at(name);
    std::string per_t;
    for (double v : m.per_t) {
      if (!per_t.empty()) per_t += ' ';
      per_t += detail::number(v);
    }
    out << "| " << name << " | " << detail::number(m.average) << " | " << detail::sem(m.average_sem)
        << " | " << detail::number(m.adversarial) << " | " << detail::sem(m.adversarial_sem)
        << " | "
        << (name == baseline ? std::string() : detail::improvement(r, name, baseline, "%.1f"))
        << " | " << per_t << " |\n";
  }
  return out.str();
}

/// Prints the markdown table of `r`.
inline void print_table(std::ostream& out, const Results& r,
                        const std::string& baseline = "one-view") {
  out << markdown_table(r, baseline);
}

/// {"methods": {"<name>": {"average": ..., "average_sem": ..., "adversarial": ...,
/// "adversarial_sem": ..., "per_t": [...], "per_t_sem": [...]}, ...}}; a standard error is null
/// where unknown. `fields` (name, JSON value) come first, e.g. the version and commit.
inline std::string to_json(const Results& r,
                           const std::vector<std::pair<std::string, std::string>>& fields = {}) {
  const auto list = [](const std::vector<double>& x) {
    std::string out = "[";
    for (std::size_t t = 0; t < x.size(); ++t) out += (t ? ", " : "") + json_number(x[t]);
    return out + "]";
  };
  std::string out = "{\n";
  for (const auto& [name, value] : fields) out += "  " + json_string(name) + ": " + value + ",\n";
  out += "  \"methods\": {";
  for (std::size_t k = 0; k < r.names().size(); ++k) {
    const MethodResult& m = r.at(r.names()[k]);
    out += k ? ",\n" : "\n";
    out += "    " + json_string(r.names()[k]) + ": {\"average\": " + json_number(m.average) +
           ", \"average_sem\": " + json_number(m.average_sem) +
           ", \"adversarial\": " + json_number(m.adversarial) +
           ", \"adversarial_sem\": " + json_number(m.adversarial_sem) +
           ", \"per_t\": " + list(m.per_t) + ", \"per_t_sem\": " + list(m.per_t_sem) + "}";
  }
  out += r.size() ? "\n  }\n}\n" : "}\n}\n";
  return out;
}

/// method,average,average_sem,adversarial,adversarial_sem,improvement_percent,error_t1,...,
/// error_tT,sem_t1,...,sem_tT (blank where a method has fewer glimpses, there is no baseline or
/// a standard error is unknown).
inline std::string to_csv(const Results& r, const std::string& baseline = "one-view") {
  std::string out = "method,average,average_sem,adversarial,adversarial_sem,improvement_percent";
  const std::size_t T = r.max_glimpses();
  for (std::size_t t = 1; t <= T; ++t) out += ",error_t" + std::to_string(t);
  for (std::size_t t = 1; t <= T; ++t) out += ",sem_t" + std::to_string(t);
  out += '\n';
  const auto field = [](double v) {
    return std::isfinite(v) ? detail::number(v, "%.6g") : std::string();
  };
  const auto fields = [&](const std::vector<double>& x) {
    std::string f;
    for (std::size_t t = 0; t < T; ++t) f += ',' + (t < x.size() ? field(x[t]) : std::string());
    return f;
  };
  for (const std::string& name : r.names()) {
    const MethodResult& m = r.at(name);
    out += detail::csv_field(name) + ',' + detail::number(m.average, "%.6g") + ',' +
           field(m.average_sem) + ',' + detail::number(m.adversarial, "%.6g") + ',' +
           field(m.adversarial_sem) + ',' +
           (name == baseline ? std::string() : detail::improvement(r, name, baseline, "%.6g")) +
           fields(m.per_t) + fields(m.per_t_sem) + '\n';
  }
  return out;
}

/// Writes results.json (to_json), `fields` first.
inline void write_json(const std::filesystem::path& path, const Results& r,
                       const std::vector<std::pair<std::string, std::string>>& fields = {}) {
  detail::write_text(path, to_json(r, fields), "write_json");
}
/// Writes results.csv (to_csv).
inline void write_csv(const std::filesystem::path& path, const Results& r,
                      const std::string& baseline = "one-view") {
  detail::write_text(path, to_csv(r, baseline), "write_csv");
}

}  // namespace lookaround::evaluation
