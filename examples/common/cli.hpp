// A small command-line parser for the example programs: --name value flags with defaults,
// generated --help, and clear errors for unknown flags or values that do not parse.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::examples {

class Cli {
 public:
  Cli(std::string program, std::string summary)
      : program_(std::move(program)), summary_(std::move(summary)) {}

  /// Declares a flag with a default ("" for none) and its help; flags without a value are
  /// switches (value "0" / "1").
  void flag(const std::string& name, const std::string& fallback, const std::string& help,
            bool is_switch = false) {
    order_.push_back(name);
    specs_[name] = {fallback, help, is_switch};
    values_[name] = fallback;
  }

  /// Parses argv; returns false when --help was printed (the caller exits 0). Throws on errors.
  bool parse(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") {
        print_help();
        return false;
      }
      if (arg.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + arg + "'");
      std::string name = arg.substr(2), value;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const auto it = specs_.find(name);
      if (it == specs_.end())
        throw std::invalid_argument("unknown flag --" + name + " (try --help)");
      if (it->second.is_switch) {
        values_[name] = value.empty() ? "1" : value;
      } else {
        if (value.empty()) {
          if (i + 1 >= argc) throw std::invalid_argument("--" + name + " needs a value");
          value = argv[++i];
        }
        values_[name] = value;
      }
    }
    return true;
  }

  std::string str(const std::string& name) const { return values_.at(name); }
  bool on(const std::string& name) const { return values_.at(name) == "1"; }
  long integer(const std::string& name) const {
    const std::string& v = values_.at(name);
    char* end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0')
      throw std::invalid_argument("--" + name + " needs an integer, got '" + v + "'");
    return x;
  }
  /// integer(name) within [lo, hi]; `hi_name` names the upper bound in the error ("T - 1").
  int integer_in(const std::string& name, int lo, int hi, const std::string& hi_name = "") const {
    const long x = integer(name);
    if (x < lo || x > hi)
      throw std::invalid_argument("--" + name + " must lie in " + std::to_string(lo) + " to " +
                                  (hi_name.empty() ? "" : hi_name + " = ") + std::to_string(hi) +
                                  ", got " + str(name));
    return static_cast<int>(x);
  }
  double real(const std::string& name) const {
    const std::string& v = values_.at(name);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0')
      throw std::invalid_argument("--" + name + " needs a number, got '" + v + "'");
    return x;
  }
  /// True when the user gave the flag (its value differs from the default).
  bool given(const std::string& name) const { return values_.at(name) != specs_.at(name).fallback; }

  void print_help() const {
    std::printf("usage: %s [flags]\n\n%s\n\nflags:\n", program_.c_str(), summary_.c_str());
    for (const auto& name : order_) {
      const auto& s = specs_.at(name);
      std::string left = "  --" + name + (s.is_switch ? "" : " VALUE");
      std::printf("%-28s %s", left.c_str(), s.help.c_str());
      if (!s.is_switch && !s.fallback.empty()) std::printf(" (default %s)", s.fallback.c_str());
      std::printf("\n");
    }
  }

 private:
  struct Spec {
    std::string fallback, help;
    bool is_switch;
  };
  std::string program_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::string> values_;
};

}  // namespace lookaround::examples
