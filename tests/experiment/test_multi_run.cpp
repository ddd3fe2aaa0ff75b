// run_seeds and run_budgets with a fake run_one: the settings each run gets (seed, folder,
// budget, shared one-view), the summary files, the printed text, and rank 0 alone writing them.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/experiment/multi_run.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace lookaround;
namespace fs = std::filesystem;
using experiment::ExperimentSettings;

namespace {

std::string mr_read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path mr_fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

// A rank other than 0 of a two-process job, with nothing to exchange (the fake runs make no
// collective calls).
class SecondRank final : public Communicator {
 public:
  int rank() const override { return 1; }
  int size() const override { return 2; }
  void all_gather(std::span<const float>, std::span<float>, std::size_t) override {}
  void all_gather(std::span<const double>, std::span<double>, std::size_t) override {}
  void all_gather(std::span<const std::uint64_t>, std::span<std::uint64_t>, std::size_t) override {}
  void broadcast(std::span<float>) override {}
  void broadcast(std::span<double>) override {}
  void broadcast(std::span<std::uint64_t>) override {}
  void barrier() override {}
};

// Stands in for a whole run: records the settings it was given, makes its folder as a run
// would, and returns a table that differs by seed and budget.
struct FakeRuns {
  std::vector<ExperimentSettings> seen;
  bool make_folder = true;
  evaluation::Results operator()(const ExperimentSettings& s) {
    seen.push_back(s);
    if (make_folder) {
      fs::create_directories(s.out);
      std::ofstream(s.out / "results.md") << "run\n";
    }
    const double e = 0.01 * static_cast<double>(s.train.seed % 7) + 0.001 * s.train.episode_length;
    std::vector<double> per_t;
    for (int t = 1; t <= s.eval_episode_length(); ++t) per_t.push_back(0.1 / t + e);
    evaluation::Results r;
    r.set("one-view", evaluation::MethodResult(0.2, 0.3, {0.2}));
    r.set("rnd-actions", evaluation::MethodResult(per_t.back() + 0.01, 0.2, per_t));
    r.set("lookaround", evaluation::MethodResult(per_t.back(), 0.15, per_t));
    return r;
  }
};

}  // namespace

TEST_CASE("run_seeds: one folder per seed, then seeds.md and seeds.json", "[multi_run]") {
  ExperimentSettings base;
  base.out = mr_fresh_dir("lookaround_test_run_seeds");
  base.train.seed = 5;
  base.eval_glimpses = 3;
  FakeRuns fake;
  std::ostringstream printed;
  const auto runs = experiment::run_seeds(base, 3, [&](ExperimentSettings s) { return fake(s); },
                                          {&local_communicator(), &printed});

  REQUIRE(fake.seen.size() == 3);
  REQUIRE(runs.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const std::uint64_t seed = 5 + k;
    CHECK(fake.seen[k].train.seed == seed);
    CHECK(fake.seen[k].out == base.out / ("seed_" + std::to_string(seed)));
    CHECK(fake.seen[k].one_view_from.empty());
    CHECK(fake.seen[k].eval_glimpses == 3);  // untouched
    CHECK(fs::is_directory(fake.seen[k].out));
    CHECK(runs[k].first == seed);
  }
  CHECK(fs::is_directory(base.out / "seed_7"));
  CHECK_FALSE(fs::exists(base.out / "seed_8"));
  const std::string md = mr_read(base.out / "seeds.md");
  CHECK(md.rfind("Errors x1000 over 3 seeds", 0) == 0);
  CHECK(md.find("lookaround") != std::string::npos);
  CHECK(mr_read(base.out / "seeds.json").rfind("{\"seeds\": [5, 6, 7], ", 0) == 0);
  // The text the example programs print: a heading naming the folder, then the summary.
  std::ostringstream summary;
  evaluation::print_seed_summary(summary, runs);
  CHECK(printed.str() == "\nover 3 seeds (" + base.out.string() + "/seeds.md):\n" + summary.str());
  fs::remove_all(base.out);
}

TEST_CASE("run_seeds: every rank runs, rank 0 alone writes and prints", "[multi_run]") {
  ExperimentSettings base;
  base.out = mr_fresh_dir("lookaround_test_run_seeds_rank1");
  FakeRuns fake;
  fake.make_folder = false;
  SecondRank rank1;
  std::ostringstream printed;
  const auto runs = experiment::run_seeds(base, 2, [&](ExperimentSettings s) { return fake(s); },
                                          {&rank1, &printed});
  CHECK(fake.seen.size() == 2);
  CHECK(runs.size() == 2);
  CHECK_FALSE(fs::exists(base.out / "seeds.md"));
  CHECK(printed.str().empty());
  // Nothing printed without a stream, and no run without a count.
  const auto quiet = experiment::run_seeds(base, 1, [&](ExperimentSettings s) { return fake(s); });
  CHECK(quiet.size() == 1);
  CHECK(fs::exists(base.out / "seeds.md"));
  CHECK_THROWS_WITH(experiment::run_seeds(base, 0, [&](ExperimentSettings s) { return fake(s); }),
                    Catch::Contains("at least 1, got 0"));
  fs::remove_all(base.out);
}

TEST_CASE("run_budgets: one run per T, the later ones loading the first one's one-view",
          "[multi_run]") {
  ExperimentSettings base;
  base.out = mr_fresh_dir("lookaround_test_run_budgets");
  base.train.seed = 2;
  FakeRuns fake;
  fake.make_folder = false;  // the summary makes base.out itself
  std::ostringstream printed;
  const std::vector<int> budgets = {2, 4, 1};
  const auto runs =
      experiment::run_budgets(base, budgets, [&](ExperimentSettings s) { return fake(s); },
                              {&local_communicator(), &printed});

  REQUIRE(fake.seen.size() == 3);
  REQUIRE(runs.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const ExperimentSettings& s = fake.seen[k];
    CHECK(runs[k].first == budgets[k]);
    CHECK(s.train.episode_length == budgets[k]);
    CHECK(s.eval_glimpses == 4);  // the longest budget, so every curve has the same length
    CHECK(s.train.seed == 2);
    CHECK(s.out == base.out / ("T" + std::to_string(budgets[k])));
    if (k == 0)
      CHECK(s.one_view_from.empty());
    else
      CHECK(s.one_view_from == base.out / "T2");
  }
  const auto table = evaluation::budget_results(runs, {"rnd-actions", "lookaround"});
  CHECK(table.names().size() == 7);  // one-view, then 2 methods x 3 budgets
  CHECK(mr_read(base.out / "budgets.md") == evaluation::markdown_table(table));
  CHECK(mr_read(base.out / "budgets.json").find("lookaround T=4") != std::string::npos);
  CHECK(fs::file_size(base.out / "budgets.png") > 0);
  std::ostringstream expected;
  expected << "\nerror after each glimpse per trained T (" << base.out.string()
           << "/budgets.md):\n";
  evaluation::print_table(expected, table);
  CHECK(printed.str() == expected.str());

  // A longer eval_glimpses stays; rank 1 runs every budget and writes nothing.
  base.eval_glimpses = 6;
  base.out = mr_fresh_dir("lookaround_test_run_budgets_rank1");
  fake.seen.clear();
  SecondRank rank1;
  experiment::run_budgets(base, {3, 1}, [&](ExperimentSettings s) { return fake(s); }, {&rank1});
  REQUIRE(fake.seen.size() == 2);
  CHECK(fake.seen[0].eval_glimpses == 6);
  CHECK(fake.seen[1].one_view_from == base.out / "T3");
  CHECK_FALSE(fs::exists(base.out));
  CHECK_THROWS_WITH(
      experiment::run_budgets(base, {}, [&](ExperimentSettings s) { return fake(s); }),
      Catch::Contains("no budgets"));
  fs::remove_all(mr_fresh_dir("lookaround_test_run_budgets"));
}
