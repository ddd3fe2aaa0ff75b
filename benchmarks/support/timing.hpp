// What the timing programs summarise their repeated measurements with.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace lookaround::bench {

/// The median of the values (the upper one of an even count): a shared machine only ever slows
/// a run down, so the median resists its outliers where the mean does not.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Seconds since t0 on the steady clock.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace lookaround::bench
