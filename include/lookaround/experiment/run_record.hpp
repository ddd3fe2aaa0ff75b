// run.json: what made a run folder (every setting, the program's data and flags, the library's
// version and commit, compiler, CPU features, threads, ranks, start and end time, seconds per
// stage), and the check that a resumed run uses the settings the folder was made with.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/experiment/build_info.hpp"
#include "lookaround/experiment/settings.hpp"
#include "lookaround/io/json.hpp"

namespace lookaround::experiment {

/// (name, JSON value) pairs in a fixed order.
using JsonFields = std::vector<std::pair<std::string, std::string>>;

namespace json {
/// A number as JSON: the shortest %g form that reads back as the same double ("inf" and "nan"
/// as strings, which JSON has no number for).
inline std::string number(double v) {
  if (!std::isfinite(v)) return evaluation::json_string(std::isnan(v) ? "nan" : "inf");
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
inline std::string boolean(bool b) {
  return b ? "true" : "false";
}
inline std::string text(const std::string& s) {
  return evaluation::json_string(s);
}

/// A JSON document as "a/b/0/c" paths -> each value's text as written (a string keeps its
/// quotes and escapes, a list or object its brackets, so values compare as written; the document
/// itself is under ""). Parsed by parse_json (io/json.hpp), whose errors it throws.
inline void flatten(const JsonValue& v, std::string_view text, const std::string& path,
                    std::map<std::string, std::string>& out) {
  out[path] = std::string(text.substr(v.begin, v.end - v.begin));
  const auto at = [&](const std::string& key) { return path.empty() ? key : path + "/" + key; };
  for (std::size_t k = 0; k < v.array.size(); ++k)
    flatten(v.array[k], text, at(std::to_string(k)), out);
  for (std::size_t k = 0; k < v.keys.size(); ++k) flatten(v.values[k], text, at(v.keys[k]), out);
}
inline std::map<std::string, std::string> flatten(std::string_view text,
                                                  const std::string& what = "run.json") {
  std::map<std::string, std::string> out;
  flatten(parse_json(text, what), text, "", out);
  return out;
}
}  // namespace json

/// Every field of `s` as "path": value (JSON), with the program's data entries after them.
/// A field added to ExperimentSettings belongs here, or a resumed run cannot tell it changed.
inline JsonFields settings_fields(const ExperimentSettings& s) {
  using json::boolean, json::number, json::text;
  const auto n = [](auto x) { return std::to_string(x); };
  const auto& t = s.train;
  const auto& l = t.loss;
  const auto& m = s.model;
  const auto& r = s.reward_sidekick;
  const auto& d = s.demonstration;
  const auto& x = s.transfer;
  std::string elevations = "[";
  for (std::size_t k = 0; k < t.start_elevations.size(); ++k)
    elevations += (k ? ", " : "") + n(t.start_elevations[k]);
  elevations += "]";
  JsonFields f = {
      {"name", text(s.name)},
      {"out", text(s.out.string())},
      {"resume", boolean(s.resume)},
      {"resume_changed", boolean(s.resume_changed)},
      {"init_from", text(s.init_from.string())},
      {"one_view_from", text(s.one_view_from.string())},
      {"train.episode_length", n(t.episode_length)},
      {"train.batch_size", n(t.batch_size)},
      {"train.lr", number(t.lr)},
      {"train.policy_lr", number(t.policy_lr)},
      {"train.weight_decay", number(t.weight_decay)},
      {"train.max_grad_norm", number(t.max_grad_norm)},
      {"train.freeze_sense_fuse", boolean(t.freeze_sense_fuse)},
      {"train.loss.lambda_rec", number(l.lambda_rec)},
      {"train.loss.lambda_act", number(l.lambda_act)},
      {"train.loss.reward_scale", number(l.reward_scale)},
      {"train.loss.shaped_reward_scale", number(l.shaped_reward_scale)},
      {"train.loss.critic_coeff", number(l.critic_coeff)},
      {"train.loss.entropy_coeff", number(l.entropy_coeff)},
      {"train.loss.imitation_weight", number(l.imitation_weight)},
      {"train.loss.advantage", n(static_cast<int>(l.advantage))},
      {"train.loss.gae_lambda", number(l.gae_lambda)},
      {"train.loss.reward", n(static_cast<int>(l.reward))},
      {"train.loss.normalize_advantage", boolean(l.normalize_advantage)},
      {"train.loss.motion_cost.azimuth", number(l.motion_cost.azimuth)},
      {"train.loss.motion_cost.elevation", number(l.motion_cost.elevation)},
      {"train.seed", n(t.seed)},
      {"train.micro_batches", n(t.micro_batches)},
      {"train.max_val_items", n(t.max_val_items)},
      {"train.val_starts", n(t.val_starts)},
      {"train.random_warmup_epochs", n(t.random_warmup_epochs)},
      {"train.memory_forget_bias", t.memory_forget_bias ? number(*t.memory_forget_bias) : "null"},
      {"train.start_elevations", elevations},
      {"train.greedy_validation", boolean(t.greedy_validation)},
      {"train.progress", boolean(t.progress)},
      {"model.normalize_decoder_input", boolean(m.normalize_decoder_input)},
      {"model.temperature", number(m.temperature)},
      {"model.init", n(static_cast<int>(m.init))},
      {"model.detach_policy_input", boolean(m.detach_policy_input)},
      {"model.act_on_elevation", boolean(m.act_on_elevation)},
      {"model.act_on_time", boolean(m.act_on_time)},
      {"model.act_on_azimuth", boolean(m.act_on_azimuth)},
      {"model.critic_full_observation", boolean(m.critic_full_observation)},
      {"model.known_elevation", boolean(m.known_elevation)},
      {"model.pole_prior", number(m.pole_prior)},
      {"model.revisit_prior", number(m.revisit_prior)},
      {"model.precision", text(nn::to_string(m.precision))},
      {"model.act_precision", text(nn::to_string(m.act_precision))},
      {"one_view_epochs", n(s.one_view_epochs)},
      {"one_view_lr", number(s.one_view_lr)},
      {"rnd_epochs", n(s.rnd_epochs)},
      {"lookaround_epochs", n(s.lookaround_epochs)},
      {"warmup_epochs", n(s.warmup_epochs)},
      {"greedy", boolean(s.greedy)},
      {"eval_glimpses", n(s.eval_glimpses)},
      {"eval_starts", text(evaluation::to_string(s.eval_starts))},
      {"max_test_items", n(s.max_test_items)},
      {"episode_pictures", n(s.episode_pictures)},
      {"sidekicks", boolean(s.sidekicks)},
      {"rnd_rewards", boolean(s.rnd_rewards)},
      {"asymmetric_critic", boolean(s.asymmetric_critic)},
      {"own_baseline_models", boolean(s.own_baseline_models)},
      {"reward_sidekick.neighbourhood", n(r.neighbourhood)},
      {"reward_sidekick.keep", n(r.keep)},
      {"reward_sidekick.revisit_radius", n(r.revisit_radius)},
      {"reward_sidekick.start_counts_as_visited", boolean(r.start_counts_as_visited)},
      {"reward_sidekick.scale", number(r.scale)},
      {"reward_sidekick.decay", number(r.decay)},
      {"reward_sidekick.decay_every", n(r.decay_every)},
      {"demonstration.episode_length", n(d.episode_length)},
      {"demonstration.initial_supervised_steps", n(d.initial_supervised_steps)},
      {"demonstration.drop_every", n(d.drop_every)},
      {"demonstration.weight", number(d.weight)},
      {"demonstration.normalization", n(static_cast<int>(d.normalization))},
      {"demo_start", n(s.demo_start)},
      {"demo_drop_every", n(s.demo_drop_every)},
      {"transfer.run", boolean(x.run)},
      {"transfer.head_items", n(x.head_items)},
      {"transfer.episodes_per_item", n(x.episodes_per_item)},
      {"transfer.head_epochs", n(x.head_epochs)},
      {"transfer.supervised_iterations", n(x.supervised_iterations)},
      {"transfer.pose_supervised_iterations", n(x.pose_supervised_iterations)},
      {"transfer.supervised_batch", n(x.supervised_batch)},
      {"transfer.max_test_items", n(x.max_test_items)},
      {"transfer.max_pose_items", n(x.max_pose_items)},
      {"transfer.start_stride", n(x.start_stride)},
      {"transfer.pose", x.pose ? boolean(*x.pose) : "null"},
  };
  // Only when on, so that run.json of a run without it is as before.
  if (s.stopping.run) f.emplace_back("stopping", text(s.stopping.describe()));
  // Only another model's: a 2019 run's run.json (and its resume) stays as before.
  if (s.completion_model != "2019") f.emplace_back("completion_model", text(s.completion_model));
  for (const auto& [name, value] : s.program.data) f.emplace_back("data." + name, value);
  return f;
}

/// The settings a resumed run may change, the one list of them: none can change a figure in the
/// run folder. Not settings at all, so never compared either: the thread count (results do not
/// depend on it: docs/provenance.md) and the MPI ranks (with train.micro_batches, which is
/// compared, results do not depend on their number).
inline bool result_neutral(const std::string& setting) {
  static const std::set<std::string> neutral = {
      "out",             // where the folder is: a moved or copied folder resumes
      "resume",          // resuming is the point
      "resume_changed",  // how strictly this run compares
      "train.progress",  // --quiet: progress output only
      "stopping",        // adds stopping.* after the evaluation, changes no other figure
  };
  return neutral.count(setting) > 0;
}

/// One setting whose value differs between run.json and this run.
struct SettingChange {
  std::string setting, was, now;  ///< JSON values; null where one side does not name it
};

/// What check_resume found: the settings that differ, in settings_fields order, and notes for
/// the user (an old folder without run.json, another commit).
struct ResumeCheck {
  std::vector<SettingChange> changes;
  std::vector<std::string> warnings;
  /// The changes run.json already recorded (an earlier --resume-changed): they stay recorded,
  /// since the stages that run kept were made before them.
  std::vector<SettingChange> earlier;
};

/// `earlier` changes, then `now`'s; a setting in both keeps its first value and its last.
inline std::vector<SettingChange> merged_changes(std::vector<SettingChange> earlier,
                                                 const std::vector<SettingChange>& now) {
  for (const auto& c : now) {
    const auto same = std::find_if(earlier.begin(), earlier.end(),
                                   [&](const SettingChange& e) { return e.setting == c.setting; });
    if (same == earlier.end())
      earlier.push_back(c);
    else
      same->now = c.now;
  }
  return earlier;
}

/// The run.json at `path` as flat paths (json::flatten); throws naming the file.
inline std::map<std::string, std::string> read_run_record(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  try {
    return json::flatten(text.str(), path.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) +
                             "; delete it to resume without checking the settings");
  }
}

/// Before any work of a resumed run (s.resume): compares `s` with the folder's run.json. Throws
/// std::invalid_argument naming the first setting that differs and both values, unless
/// s.resume_changed (then the differences are returned). No run.json: a warning, no check.
inline ResumeCheck check_resume(const ExperimentSettings& s) {
  ResumeCheck out;
  if (!s.resume) return out;
  const std::filesystem::path path = s.out / "run.json";
  if (!std::filesystem::exists(path)) {
    if (std::filesystem::is_directory(s.out))
      out.warnings.push_back(s.out.string() +
                             " has no run.json (made before lookaround 0.2.0 or never run): "
                             "its settings cannot be checked; resume with the ones it was made "
                             "with");
    return out;
  }
  const auto old = read_run_record(path);
  const auto now = settings_fields(s);
  std::set<std::string> named;
  for (const auto& [setting, value] : now) {
    named.insert(setting);
    if (result_neutral(setting)) continue;
    const auto it = old.find("settings/" + setting);
    if (it == old.end())
      out.changes.push_back({setting, "null", value});
    else if (it->second != value)
      out.changes.push_back({setting, it->second, value});
  }
  for (const auto& [key, value] : old)  // settings this run no longer has (another program's)
    if (key.rfind("settings/", 0) == 0 && !named.count(key.substr(9)) &&
        !result_neutral(key.substr(9)))
      out.changes.push_back({key.substr(9), value, "null"});
  if (!out.changes.empty() && !s.resume_changed) {
    const auto& c = out.changes.front();
    throw std::invalid_argument(
        "--resume: " + s.out.string() + " was made with " + c.setting + " = " + c.was +
        ", this run has " + c.setting + " = " + c.now + " (the first of " +
        std::to_string(out.changes.size()) + " setting(s) that differ, " + path.string() +
        " holds them all): resume with its settings, use another --out, or --resume-changed "
        "to load its finished stages anyway");
  }
  for (const auto& [key, was] : old) {
    const std::string head = "changed/", tail = "/was";
    if (key.size() <= head.size() + tail.size() || key.rfind(head, 0) != 0 ||
        key.compare(key.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string setting = key.substr(head.size(), key.size() - head.size() - tail.size());
    const auto now = old.find(head + setting + "/now");
    out.earlier.push_back({setting, was, now == old.end() ? "null" : now->second});
  }
  const auto commit = old.find("commit");
  if (commit != old.end() && commit->second != json::text(git_commit()))
    out.warnings.push_back(s.out.string() + " was made at commit " + commit->second +
                           ", this build is " + json::text(git_commit()) +
                           ": its finished stages load as they are");
  return out;
}

/// A time as ISO 8601 UTC, e.g. "2026-12-23T18:30:00Z".
inline std::string utc_time(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// Everything run.json holds besides the settings.
struct RunRecord {
  std::string started, ended;  ///< ISO 8601 UTC; ended empty while the run is under way
  int threads = 1, ranks = 1;
  std::map<std::string, double> stage_seconds;  ///< a resumed stage: the seconds it took then
  std::vector<std::string> resumed_stages;      ///< stages loaded from the folder
  std::vector<SettingChange> changed;           ///< --resume-changed: what differs from the start
};

/// {"version", "commit"} as JSON fields: what results.json and transfer.json carry.
inline JsonFields version_fields() {
  return {{"version", json::text(version())}, {"commit", json::text(git_commit())}};
}

/// run.json's text for settings `s` and record `r`.
inline std::string run_json(const ExperimentSettings& s, const RunRecord& r) {
  std::ostringstream o;
  const auto object = [&o](const JsonFields& fields, const char* indent) {
    o << "{";
    for (std::size_t k = 0; k < fields.size(); ++k)
      o << (k ? ",\n" : "\n") << indent << "  " << json::text(fields[k].first) << ": "
        << fields[k].second;
    o << (fields.empty() ? "}" : "\n" + std::string(indent) + "}");
  };
  const auto list = [](const std::vector<std::string>& items) {
    std::string t = "[";
    for (std::size_t k = 0; k < items.size(); ++k) t += (k ? ", " : "") + json::text(items[k]);
    return t + "]";
  };
  JsonFields seconds, changed;
  for (const auto& [stage, sec] : r.stage_seconds) seconds.emplace_back(stage, json::number(sec));
  for (const auto& c : r.changed)
    changed.emplace_back(c.setting, "{\"was\": " + c.was + ", \"now\": " + c.now + "}");
  JsonFields top = version_fields();
  top.insert(top.end(), {{"command", json::text(s.program.command)},
                         {"started", json::text(r.started)},
                         {"ended", r.ended.empty() ? "null" : json::text(r.ended)},
                         {"compiler", json::text(compiler())},
                         {"kernels", json::text(kernel_isa())},
                         {"cpu_features", list(cpu_features())},
                         {"bf16_hardware", json::boolean(nn::bf16_hardware())},
                         {"cpu", json::text(cpu_model())},
                         {"threads", std::to_string(r.threads)},
                         {"ranks", std::to_string(r.ranks)},
                         {"resumed_stages", list(r.resumed_stages)}});
  o << "{\n";
  for (const auto& [key, value] : top) o << "  " << json::text(key) << ": " << value << ",\n";
  o << "  \"stage_seconds\": ";
  object(seconds, "  ");
  o << ",\n  \"changed\": ";
  object(changed, "  ");
  o << ",\n  \"settings\": ";
  object(settings_fields(s), "  ");
  o << ",\n  \"flags\": ";
  object(s.program.flags, "  ");
  o << "\n}\n";
  return o.str();
}

/// Writes run.json into s.out (through a temporary file, so a killed run leaves a whole one).
inline void write_run_record(const ExperimentSettings& s, const RunRecord& r) {
  const std::filesystem::path path = s.out / "run.json", tmp = s.out / "run.json.tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << run_json(s, r);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace lookaround::experiment
