// RewardBaseline: the published average-reward baseline (--baselineType average, the published
// default), each transition's mean reward over the training episodes of the earlier steps.
#pragma once

#include <cmath>
#include <cstdio>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::training {

/// The published average-reward baseline (--baselineType average).
struct RewardBaseline {
  std::vector<double> sum;  ///< per transition: the sum of its rewards over the episodes so far
  double episodes = 0;

  /// b_t for each of `transitions` transitions: the mean return from t of the episodes counted
  /// so far (the sum of the later transitions' mean rewards); zeros before any episode.
  std::vector<double> values(std::size_t transitions) const {
    std::vector<double> b(transitions, 0.0);
    if (episodes <= 0) return b;
    if (sum.size() != transitions)
      throw std::invalid_argument("RewardBaseline: averages of " + std::to_string(sum.size()) +
                                  " transitions for episodes of " + std::to_string(transitions));
    double later = 0;
    for (std::size_t t = transitions; t-- > 0;) b[t] = later += sum[t] / episodes;
    return b;
  }

  /// Counts a batch of `count` episodes whose rewards sum to batch_sums[t] per transition.
  void add(std::span<const double> batch_sums, double count) {
    if (episodes > 0 && batch_sums.size() != sum.size())
      throw std::invalid_argument("RewardBaseline::add: " + std::to_string(batch_sums.size()) +
                                  " transitions, the averages have " + std::to_string(sum.size()));
    for (double v : batch_sums)
      if (!std::isfinite(v))
        throw std::invalid_argument("RewardBaseline::add: a reward sum is " + std::to_string(v));
    sum.resize(batch_sums.size(), 0.0);
    for (std::size_t t = 0; t < sum.size(); ++t) sum[t] += batch_sums[t];
    episodes += count;
  }

  /// "episodes sum_0 sum_1 ...", exact (checkpoint metadata).
  std::string to_string() const {
    std::string s;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", episodes);
    s += buf;
    for (double v : sum) {
      std::snprintf(buf, sizeof buf, " %.17g", v);
      s += buf;
    }
    return s;
  }
  static RewardBaseline parse(const std::string& text) {
    std::istringstream in(text);
    RewardBaseline b;
    if (!(in >> b.episodes) || !std::isfinite(b.episodes) || b.episodes < 0)
      throw std::invalid_argument("RewardBaseline: corrupt record '" + text + "'");
    for (double v; in >> v;) b.sum.push_back(v);
    if (!in.eof()) throw std::invalid_argument("RewardBaseline: corrupt record '" + text + "'");
    return b;
  }
};

}  // namespace lookaround::training
