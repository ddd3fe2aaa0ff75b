// StageRecord: what a finished stage of an experiment leaves in the run folder besides its
// checkpoints (`<label>.done`), so that a resumed run loads the stage instead of training it.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::experiment {

/// What a finished stage leaves in the run folder, so that --resume loads it.
struct StageRecord {
  double seconds = 0;
  std::vector<double> curve;  ///< validation error x1000 per epoch trained
  std::string checkpoint;     ///< the file (in the run folder) holding the stage's model
  int branch_epochs = 0;      ///< rnd-actions: the epochs shared with the learned methods
};

/// Writes a stage record (`<label>.done`), its numbers exactly.
inline void write_stage_record(const std::filesystem::path& path, const StageRecord& r) {
  const auto exact = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  std::ofstream out(path);
  out << "seconds " << exact(r.seconds) << "\ncheckpoint " << r.checkpoint << "\nbranch_epochs "
      << r.branch_epochs << "\ncurve";
  for (double v : r.curve) out << ' ' << exact(v);
  out << '\n';
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

/// The record at `path`, or nullopt when there is none; throws on a malformed one.
inline std::optional<StageRecord> read_stage_record(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  StageRecord r;
  std::string key, line;
  bool seconds = false, checkpoint = false, curve = false;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    if (!(fields >> key)) continue;
    if (key == "seconds") {
      seconds = static_cast<bool>(fields >> r.seconds);
    } else if (key == "checkpoint") {
      checkpoint = static_cast<bool>(fields >> r.checkpoint);
    } else if (key == "branch_epochs") {
      fields >> r.branch_epochs;
    } else if (key == "curve") {
      for (double v; fields >> v;) r.curve.push_back(v);
      curve = fields.eof();
    }
  }
  if (!seconds || !checkpoint || !curve || r.checkpoint.find('/') != std::string::npos ||
      r.branch_epochs < 0)
    throw std::runtime_error(path.string() + ": not a stage record (delete it to train the stage)");
  return r;
}

}  // namespace lookaround::experiment
