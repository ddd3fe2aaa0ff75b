// run.json: the settings round-trip through it, a resumed run with another setting that can
// change a result is refused naming it (a result-neutral one is not), a folder without run.json
// resumes with a warning, a malformed run.json is an error naming the file, and version() is
// CMake's project version.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/experiment/run_record.hpp>
#include <lookaround/version.hpp>

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
// A folder holding the run.json of settings `s` (its out).
experiment::ExperimentSettings record_folder(const std::string& name) {
  experiment::ExperimentSettings s;
  s.out = fs::temp_directory_path() / name;
  fs::remove_all(s.out);
  fs::create_directories(s.out);
  s.program.data = {{"train", "16"}, {"sun-glow", "\"0\""}};
  s.program.flags = {{"lr", "\"0.0003\""}, {"quiet", "true"}};
  experiment::RunRecord r;
  r.started = experiment::utc_time(0);
  r.threads = 2;
  r.stage_seconds["one-view"] = 1.5;
  experiment::write_run_record(s, r);
  return s;
}
}  // namespace

TEST_CASE("version() is the project version CMake configured") {
  CHECK(std::string(version()) == LOOKAROUND_PROJECT_VERSION);
  CHECK(std::to_string(version_major) + "." + std::to_string(version_minor) + "." +
            std::to_string(version_patch) ==
        LOOKAROUND_PROJECT_VERSION);
}

TEST_CASE("run.json holds every setting, the build and the record, and reads back") {
  const auto s = record_folder("lookaround_run_record");
  const auto j = experiment::read_run_record(s.out / "run.json");
  CHECK(j.at("version") == std::string("\"") + version() + "\"");
  CHECK(j.at("commit") == "\"" + experiment::git_commit() + "\"");
  CHECK(j.at("started") == "\"1970-01-01T00:00:00Z\"");
  CHECK(j.at("ended") == "null");
  CHECK(j.at("threads") == "2");
  CHECK(j.at("stage_seconds/one-view") == "1.5");
  CHECK(j.at("flags/lr") == "\"0.0003\"");
  CHECK(j.at("settings/data.sun-glow") == "\"0\"");
  CHECK(j.at("settings/train.start_elevations") == "[]");
  for (const auto& [name, value] : experiment::settings_fields(s))
    CHECK(j.at("settings/" + name) == value);
  // Doubles as the shortest text that reads back exactly.
  CHECK(experiment::json::number(3e-4) == "0.0003");
  CHECK(std::stod(experiment::json::number(0.1 + 0.2)) == 0.1 + 0.2);
  fs::remove_all(s.out);
}

TEST_CASE("resuming with another setting is refused naming it, a result-neutral one may differ") {
  auto s = record_folder("lookaround_run_record_resume");
  s.resume = true;
  CHECK(experiment::check_resume(s).changes.empty());
  auto neutral = s;  // --quiet and another place for the folder's name change no result
  neutral.train.progress = false;
  CHECK(experiment::check_resume(neutral).changes.empty());
  // --stopping adds its own files after the evaluation: a finished run may be resumed with it.
  auto stopping = s;
  stopping.stopping.run = true;
  stopping.stopping.thresholds = {4, 6.5};
  CHECK(stopping.stopping.describe() == "4,6.5");
  CHECK(experiment::check_resume(stopping).changes.empty());
  const auto fields = experiment::settings_fields(stopping);
  CHECK(std::count(fields.begin(), fields.end(),
                   std::pair<std::string, std::string>{"stopping", "\"4,6.5\""}) == 1);
  const auto off = experiment::settings_fields(s);  // off: run.json does not name it
  CHECK(std::none_of(off.begin(), off.end(), [](const auto& f) { return f.first == "stopping"; }));

  // Another completion model is another experiment: a 2019 folder refuses an mae run.
  auto mae = s;
  mae.completion_model = "mae";
  CHECK(std::none_of(off.begin(), off.end(),
                     [](const auto& f) { return f.first == "completion_model"; }));
  CHECK_THROWS_WITH(experiment::check_resume(mae), Catch::Contains("completion_model"));

  auto lr = s;
  lr.train.lr = 1e-3;
  lr.model.pole_prior = 2;
  CHECK_THROWS_WITH(experiment::check_resume(lr),
                    Catch::Contains("was made with train.lr = 0.0003, this run has train.lr = "
                                    "0.001 (the first of 2 setting(s)"));
  auto data = s;
  data.program.data[1].second = "\"0.5\"";
  CHECK_THROWS_WITH(experiment::check_resume(data), Catch::Contains("data.sun-glow = \"0\""));
  auto fewer = s;  // a data entry the folder has and this run lacks
  fewer.program.data.pop_back();
  CHECK_THROWS_WITH(experiment::check_resume(fewer),
                    Catch::Contains("data.sun-glow = \"0\", this run has data.sun-glow = null"));
  // --resume-changed: the differences come back instead.
  lr.resume_changed = true;
  const auto changed = experiment::check_resume(lr).changes;
  REQUIRE(changed.size() == 2);
  CHECK(changed[0].setting == "train.lr");
  CHECK(changed[0].was == "0.0003");
  CHECK(changed[1].setting == "model.pole_prior");
  // Recorded changes stay recorded when the folder is resumed again, merged with new ones.
  experiment::RunRecord record;
  record.changed = changed;
  lr.resume_changed = false;
  experiment::write_run_record(lr, record);
  const auto again = experiment::check_resume(lr);
  CHECK(again.changes.empty());
  REQUIRE(again.earlier.size() == 2);
  CHECK(again.earlier[0].setting == "model.pole_prior");  // by name, as JSON objects are read
  CHECK(again.earlier[1].was == "0.0003");
  CHECK(again.earlier[1].now == "0.001");
  lr.train.lr = 1e-2;
  lr.resume_changed = true;
  const auto merged =
      experiment::merged_changes(again.earlier, experiment::check_resume(lr).changes);
  REQUIRE(merged.size() == 2);
  CHECK(merged[1].setting == "train.lr");
  CHECK(merged[1].was == "0.0003");
  CHECK(merged[1].now == "0.01");
  // Not resuming: nothing is compared.
  lr.resume = lr.resume_changed = false;
  CHECK(experiment::check_resume(lr).changes.empty());
  fs::remove_all(s.out);
}

TEST_CASE("a folder without run.json resumes with a warning, a malformed one is an error") {
  auto s = record_folder("lookaround_run_record_old");
  s.resume = true;
  fs::remove(s.out / "run.json");
  const auto old = experiment::check_resume(s);
  CHECK(old.changes.empty());
  REQUIRE(old.warnings.size() == 1);
  CHECK_THAT(old.warnings[0], Catch::Contains("has no run.json"));
  for (const char* bad : {"{\"settings\": {\"lr\": 1,}}", "{\"a\": tru}", "{\"a\": \"x}",
                          "{\"a\": 1} {", "", "[1 2]"}) {
    std::ofstream(s.out / "run.json") << bad;
    CHECK_THROWS_WITH(
        experiment::check_resume(s),
        Catch::Contains("run.json: malformed JSON at byte") && Catch::Contains("delete it"));
  }
  fs::remove_all(s.out);
}

TEST_CASE("run.json's values are read by path as written, through parse_json") {
  const std::string doc = "{\"a\": {\"b\": [1, \"x\\\"y\", 2.50]}, \"c\": true, \"e\": {}}";
  const auto f = experiment::json::flatten(doc);
  CHECK(f.at("") == doc);
  CHECK(f.at("a") == "{\"b\": [1, \"x\\\"y\", 2.50]}");
  CHECK(f.at("a/b") == "[1, \"x\\\"y\", 2.50]");
  CHECK(f.at("a/b/0") == "1");
  CHECK(f.at("a/b/1") == "\"x\\\"y\"");  // quotes and escapes kept
  CHECK(f.at("a/b/2") == "2.50");        // as written, not as the double reads back
  CHECK(f.at("c") == "true");
  CHECK(f.at("e") == "{}");
  CHECK(f.size() == 8);
  // Nesting that would overflow a recursive reader's stack is refused (parse_json's limit).
  CHECK_THROWS_WITH(
      experiment::json::flatten(std::string(100000, '['), "deep.json"),
      Catch::Contains("deep.json: malformed JSON") && Catch::Contains("nested deeper than"));
}
