// The stopping rule: an episode ends at the first glimpse whose estimated error (ErrorHead) is at
// most a threshold, or at its budget T_max. Also the thresholds' checks and their flag text.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::stopping {

/// A threshold on the estimated error (MSE, or x1000 where `what` says so) must be a number
/// >= 0; +inf is allowed (stop after the first glimpse). Throws std::invalid_argument naming
/// `what` and the value otherwise.
inline double check_threshold(double threshold, const std::string& what = "stopping threshold") {
  if (std::isnan(threshold))
    throw std::invalid_argument(what + " is NaN: it must be a number >= 0");
  if (threshold < 0)
    throw std::invalid_argument(what + " is " + std::to_string(threshold) +
                                ": it must be >= 0 (an error estimate is never negative)");
  return threshold;
}

/// The glimpse (1-based) an episode stops at: the first t whose estimate estimates[t - 1] is <=
/// threshold, else the budget T_max = estimates.size(). A stop ends the episode there: no later
/// motion, no later glimpse.
inline int stop_glimpse(const std::vector<double>& estimates, double threshold) {
  check_threshold(threshold);
  if (estimates.empty()) throw std::invalid_argument("stop_glimpse: no glimpse to stop at");
  for (std::size_t t = 0; t < estimates.size(); ++t)
    if (estimates[t] <= threshold) return static_cast<int>(t + 1);
  return static_cast<int>(estimates.size());
}

/// The --stopping flag's value: "auto" (thresholds chosen later from the fixed-T errors:
/// `automatic` set, no thresholds) or a comma-separated list of thresholds x1000, each checked
/// (NaN, negative and non-numbers are refused naming the item).
struct ThresholdList {
  bool automatic = false;
  std::vector<double> values;  ///< x1000, in the order given

  static ThresholdList parse(const std::string& text, const std::string& flag = "--stopping") {
    ThresholdList out;
    if (text == "auto") {
      out.automatic = true;
      return out;
    }
    std::stringstream list(text);
    std::string item;
    while (std::getline(list, item, ',')) {
      double v = 0;
      std::size_t used = 0;
      try {
        v = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size())
        throw std::invalid_argument(flag + ": '" + item +
                                    "' is not a threshold (a number >= 0, x1000 error)");
      check_threshold(v, flag + " threshold '" + item + "'");
      out.values.push_back(v);
    }
    if (out.values.empty())
      throw std::invalid_argument(flag + " needs auto or a list of thresholds x1000, e.g. 4,6,8");
    return out;
  }
};

}  // namespace lookaround::stopping
