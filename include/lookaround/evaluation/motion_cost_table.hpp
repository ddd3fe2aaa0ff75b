// The motion-cost table of a run trained with a MotionCost: each method's error beside the
// motion it made per episode and what that motion costs (motion_cost.md in the run folder).
#pragma once

#include <cmath>
#include <string>

#include "lookaround/evaluation/behaviour.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/training/motion_cost.hpp"

namespace lookaround::evaluation {

/// Markdown: one row per method of `b` that `r` holds. Travel is the motion made (azimuth the
/// shorter way round, elevation as glimpsed), so a motion clamped at a pole counts what it did,
/// not what the training reward charged for it.
inline std::string motion_cost_markdown(const Results& r, const Behaviour& b,
                                        const training::MotionCost& cost) {
  std::string md = "Motion cost " + cost.name() + " (x1e-3 error per step: azimuth " +
                   format_number(cost.azimuth * 1e3) + ", elevation " +
                   format_number(cost.elevation * 1e3) +
                   "), per test episode.\n\n| method | error x1000 | azimuth steps | elevation "
                   "steps | motion cost x1000 |\n|---|---:|---:|---:|---:|\n";
  for (const auto& m : b.methods) {
    if (!r.contains(m.name) || m.all.motions == 0) continue;
    const double per = static_cast<double>(m.all.motions) / static_cast<double>(m.all.episodes);
    const double az = m.all.mean_abs_azimuth * per, el = m.all.mean_abs_elevation * per;
    md += "| " + m.name + " | " + format_number(r.at(m.name).average) + " | " + format_number(az) +
          " | " + format_number(el) + " | " +
          format_number(1e3 * (cost.azimuth * az + cost.elevation * el)) + " |\n";
  }
  return md;
}

}  // namespace lookaround::evaluation
