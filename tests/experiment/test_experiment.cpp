// The experiment type: its stage records round-trip and reject garbage, and a tiny run on a tiny
// geometry writes its run folder and, resumed, loads every stage instead of training it and gives
// the same table.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <lookaround/experiment/experiment.hpp>
#include <lookaround/io/json.hpp>
#include <lookaround/model/masked_completion_model.hpp>
#include <sstream>

using namespace lookaround;
using XG = Geometry<2, 4, 8, 8, 1>;

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
DatasetSplit<XG> tiny_split(std::size_t n, std::uint64_t seed) {
  DatasetSplit<XG> s{ViewgridBatch<XG, std::uint8_t>(n), {}};
  Rng rng(seed);
  for (std::size_t k = 0; k < n * XG::grid_size; ++k)
    s.viewgrids.data()[k] = static_cast<std::uint8_t>(64 + uniform_int(rng, 128));
  return s;
}
// 8 training and 4 validation viewgrids.
Dataset<XG> tiny_data() {
  Dataset<XG> data;
  data.train = tiny_split(8, 1);
  data.val = tiny_split(4, 2);
  return data;
}
// An empty folder of that name in the temporary directory.
std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  return dir;
}
// The settings the tiny experiments share: one epoch each, small batches, no transfer.
experiment::ExperimentSettings tiny_settings(const std::string& name,
                                             const std::filesystem::path& dir) {
  experiment::ExperimentSettings s;
  s.name = name;
  s.out = dir;
  s.train.batch_size = 4;
  s.train.val_starts = 1;
  s.train.progress = false;
  s.one_view_epochs = 1;
  s.rnd_epochs = 1;
  s.lookaround_epochs = 1;
  s.warmup_epochs = 0;
  s.episode_pictures = 1;
  s.transfer.run = false;
  return s;
}
}  // namespace

TEST_CASE("stage records round-trip exactly and reject garbage") {
  const auto dir = std::filesystem::temp_directory_path() / "lookaround_stage_record";
  std::filesystem::create_directories(dir);
  experiment::StageRecord r;
  r.seconds = 1.0 / 3.0;
  r.curve = {12.345678901234567, 0.1};
  r.checkpoint = "one_view_best.ckpt";
  r.branch_epochs = 2;
  experiment::write_stage_record(dir / "a.done", r);
  const auto back = experiment::read_stage_record(dir / "a.done");
  REQUIRE(back);
  CHECK(back->seconds == r.seconds);
  CHECK(back->curve == r.curve);
  CHECK(back->checkpoint == r.checkpoint);
  CHECK(back->branch_epochs == 2);
  CHECK_FALSE(experiment::read_stage_record(dir / "missing.done"));
  std::ofstream(dir / "bad.done") << "seconds 1\ncheckpoint ../../etc/passwd\ncurve 1\n";
  CHECK_THROWS_WITH(experiment::read_stage_record(dir / "bad.done"),
                    Catch::Contains("not a stage record"));
  std::ofstream(dir / "bad2.done") << "seconds 1\ncheckpoint x.ckpt\ncurve 1 two\n";
  CHECK_THROWS_WITH(experiment::read_stage_record(dir / "bad2.done"),
                    Catch::Contains("not a stage record"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a tiny experiment writes its run folder and resumes stage by stage") {
  const auto dir = fresh_dir("lookaround_tiny_experiment");
  const Dataset<XG> data = tiny_data();
  const auto test = tiny_split(2, 3).viewgrids;
  auto s = tiny_settings("tiny", dir);
  s.rnd_epochs = 2;
  s.lookaround_epochs = 2;
  s.warmup_epochs = 1;
  s.rnd_rewards = true;        // the reward sidekick's control as a row
  s.asymmetric_critic = true;  // and the asymmetric actor-critic
  std::string first_json, first_curves;
  std::map<std::string, double> first_seconds;
  {
    experiment::Experiment<XG> ex(s);
    const auto r = ex.run(data, test);
    // one-view, rnd-actions, three heuristics, lookaround, two sidekicks, asymm-ac, rnd-rewards
    REQUIRE(r.names().size() == 10);
    CHECK(r.names()[8] == "asymm-ac");
    CHECK(r.names().back() == "lookaround+rnd-rewards");
    REQUIRE(ex.asymmetric_model());
    CHECK(ex.asymmetric_model()->options().critic_full_observation);
    CHECK_FALSE(ex.lookaround().options().critic_full_observation);
    first_json = slurp(dir / "results.json");
    first_curves = slurp(dir / "convergence.csv");
    first_seconds = ex.seconds();
    for (const char* f :
         {"one_view.done", "rnd_actions.done", "lookaround.done", "lookaround_spl_reward.done",
          "lookaround_spl_demo.done", "lookaround_rnd_rewards.done", "asymm_ac.done", "branch.ckpt",
          "episode_0.png", "episodes.md", "results.csv", "trajectories.json", "behaviour.md",
          "behaviour.json", "behaviour.png"})
      CHECK(std::filesystem::exists(dir / f));
    CHECK(ex.learned_epochs() == 2);
  }
  // Resumed: nothing trains again (the stages report the seconds they took the first time).
  s.resume = true;
  std::filesystem::remove(dir / "lookaround.csv");  // a trained stage would write it again
  experiment::Experiment<XG> again(s);
  again.run(data, test);
  CHECK_FALSE(std::filesystem::exists(dir / "lookaround.csv"));
  CHECK(slurp(dir / "results.json") == first_json);
  CHECK(slurp(dir / "convergence.csv") == first_curves);
  CHECK(again.seconds().at("lookaround") == first_seconds.at("lookaround"));
  // run.json: the resumed run's, every stage loaded, its seconds those of the first run.
  const auto run = experiment::read_run_record(dir / "run.json");
  CHECK(run.at("resumed_stages/0") == "\"one-view\"");
  CHECK(run.at("settings/resume") == "true");
  CHECK(std::stod(run.at("stage_seconds/lookaround")) == first_seconds.at("lookaround"));
  CHECK(run.at("ended") != "null");
  CHECK(run.at("commit") == "\"" + experiment::git_commit() + "\"");
  std::filesystem::remove_all(dir);
}

TEST_CASE("an experiment trained for T = 3 evaluates 5 glimpses from the avg start views") {
  const auto dir = fresh_dir("lookaround_budget_experiment");
  const Dataset<XG> data = tiny_data();
  const auto test = tiny_split(3, 3).viewgrids;
  auto s = tiny_settings("budget", dir);
  s.train.episode_length = 3;
  s.sidekicks = false;
  s.eval_starts = evaluation::StartViews::avg;
  s.model.act_on_time = false;  // the published actOnTime False
  // A test budget below the trained one, or a one-glimpse "experiment", is refused at once.
  s.eval_glimpses = 2;
  CHECK_THROWS_WITH(experiment::Experiment<XG>(s), Catch::Contains("eval_glimpses must be"));
  auto one = s;
  one.train.episode_length = 1;
  CHECK_THROWS_WITH(experiment::Experiment<XG>(one), Catch::Contains("must be >= 2, got 1"));
  auto mae = s;  // the 2019 network's experiment refuses settings naming another model
  mae.completion_model = "mae";
  mae.eval_glimpses = 0;
  CHECK_THROWS_WITH(experiment::Experiment<XG>(mae),
                    Catch::Contains("completion model 'mae', this experiment trains '2019'"));
  CHECK_FALSE(std::filesystem::exists(dir));
  s.eval_glimpses = 5;
  experiment::Experiment<XG> ex(s);
  CHECK(ex.demonstration_schedule().episode_length == 3);
  CHECK(ex.demo_start() == 2);  // unset: T - 1
  auto longer = s;
  longer.demo_start = 5;  // a t_sup chosen for a longer T (--budgets) supervises every step
  CHECK(experiment::Experiment<XG>(longer).demo_start() == 2);
  const auto r = ex.run(data, test);
  CHECK_FALSE(ex.lookaround().options().act_on_time);
  CHECK(ex.lookaround().options().act_on_elevation);
  CHECK(r.at("one-view").per_t.size() == 1);
  for (const char* m : {"rnd-actions", "large-action", "lookaround"}) {
    INFO(m);
    REQUIRE(r.at(m).per_t.size() == 5);
    REQUIRE(r.at(m).per_t_sem.size() == 5);
    CHECK(std::isfinite(r.at(m).average_sem));  // 3 test viewgrids
  }
  const std::string json = slurp(dir / "results.json");
  CHECK(json.find("\"lookaround\": {") != std::string::npos);
  CHECK(json.find("\"average_sem\": ") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("a run loads another run's one-view stage instead of training its own") {
  const auto dir = fresh_dir("lookaround_shared_one_view");
  const Dataset<XG> data = tiny_data();
  const auto test = tiny_split(2, 3).viewgrids;
  auto s = tiny_settings("first", dir / "T3");
  s.train.episode_length = 3;
  s.sidekicks = false;
  s.one_view_from = dir / "none";
  CHECK_THROWS_WITH(experiment::Experiment<XG>(s).run(data, test),
                    Catch::Contains("no finished one-view stage in"));
  s.one_view_from.clear();
  const auto first = experiment::Experiment<XG>(s).run(data, test);
  auto t = tiny_settings("second", dir / "T4");
  t.sidekicks = false;
  t.train.seed = 99;  // its own draw would differ
  t.one_view_from = dir / "T3";
  experiment::Experiment<XG> second(t);
  const auto r = second.run(data, test);
  CHECK_FALSE(std::filesystem::exists(dir / "T4" / "one_view.done"));
  CHECK(second.seconds().at("one-view") == 0);
  CHECK(r.at("one-view").average == first.at("one-view").average);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the transfer table lists every row of the evaluation, from the one method table") {
  const auto dir = fresh_dir("lookaround_tiny_transfer");
  Dataset<XG> data = tiny_data();
  data.test = tiny_split(2, 5);
  auto s = tiny_settings("tiny", dir);
  s.rnd_rewards = true;
  s.asymmetric_critic = true;
  s.transfer = experiment::TransferSettings::quick();
  s.transfer.head_items = 8;
  s.transfer.supervised_batch = 4;
  experiment::Experiment<XG> ex(s);
  const auto r = ex.run(data, data.test.viewgrids);
  REQUIRE(ex.methods().size() == r.names().size());
  const auto json = parse_json(slurp(dir / "transfer.json"), "transfer.json");
  std::vector<std::string> rows;
  for (const auto& m : json.find("methods")->array) rows.push_back(m.find("name")->string);
  // The evaluation's rows in its order, the supervised policies before the first learned row
  // (Table 1's order), then the pose floor: no evaluated method is left out.
  std::vector<std::string> want = r.names();
  want.insert(std::find(want.begin(), want.end(), "lookaround"), "supervised");
  want.push_back("true viewgrid (pose floor)");
  CHECK(rows == want);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the masked completion model runs the whole protocol, attention-entropy among its rows") {
  using Mae = model::MaskedCompletionModel<XG, paper_actions, float>;
  const auto dir = fresh_dir("lookaround_tiny_mae");
  Dataset<XG> data = tiny_data();
  data.test = tiny_split(2, 5);
  auto s = tiny_settings("tiny", dir);
  s.completion_model = "mae";
  s.transfer = experiment::TransferSettings::quick();
  s.transfer.head_items = 8;
  s.transfer.supervised_batch = 4;
  experiment::Experiment<XG, paper_actions, Mae> ex(s);
  const auto r = ex.run(data, data.test.viewgrids);
  // one-view, rnd-actions, three heuristics, AME's, lookaround and its two sidekicks
  REQUIRE(r.names().size() == 9);
  CHECK(r.names()[5] == "attention-entropy");
  for (const auto& name : r.names()) {
    CAPTURE(name);
    CHECK(std::isfinite(r.at(name).average));
    CHECK(r.at(name).average > 0);
  }
  const auto json = parse_json(slurp(dir / "transfer.json"), "transfer.json");
  std::vector<std::string> rows;
  for (const auto& m : json.find("methods")->array) rows.push_back(m.find("name")->string);
  CHECK(std::count(rows.begin(), rows.end(), "attention-entropy") == 1);
  const auto run = experiment::read_run_record(dir / "run.json");
  CHECK(run.at("settings/completion_model") == "\"mae\"");
  // Its checkpoints are the rival's: it loads them, the 2019 network refuses them by name.
  Mae mae;
  CHECK_NOTHROW(model::load_weights(mae, dir / "lookaround_best.ckpt"));
  model::LookAroundModel<XG> paper;
  CHECK_THROWS_WITH(model::load_weights(paper, dir / "lookaround_best.ckpt"),
                    Catch::Contains("'masked_completion' model's weights"));
  std::filesystem::remove_all(dir);
}
