// What the evaluator records of each episode (start view, actions) and trajectories.json, and
// the mean and spread over seeds (seeds.md / seeds.json).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/evaluation/multi_run.hpp>
#include <lookaround/evaluation/trajectories.hpp>
#include <random>
#include <sstream>

using namespace lookaround;

namespace trajectories_test {
using G = Geometry<2, 3, 8, 8, 1>;
using Model = model::LookAroundModel<G, paper_actions, float>;
using Env = LookAroundEnv<G, paper_actions, float>;
constexpr std::array<double, 1> mean{128.0};

// Moves by (+1, +1) at the first step and (0, -2) after: known actions, one clamped elevation.
struct Scripted {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  void choose(const policies::Choice<Env, float>& c, std::span<int> actions, Rng&) {
    for (int& a : actions) a = paper_actions::index(c.t == 0 ? Motion{1, 1} : Motion{0, -2});
  }
};

ViewgridBatch<G, std::uint8_t> grids(std::size_t n) {
  ViewgridBatch<G, std::uint8_t> b(n);
  Rng rng(3);
  for (std::size_t k = 0; k < n * G::grid_size; ++k)
    b.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return b;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() /
                 ("lookaround_traj_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace trajectories_test

namespace tt = trajectories_test;

TEST_CASE("the evaluator records each episode's start view and actions", "[evaluation]") {
  tt::Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  const auto data = tt::grids(2);
  evaluation::EvaluationOptions o;
  o.episode_length = 3;
  o.batch_size = 4;  // 12 episodes in 3 batches
  const auto e = evaluation::evaluate_errors(m, data, tt::mean, tt::Scripted{}, o);
  REQUIRE(e.start_views.size() == 2 * tt::G::views);
  REQUIRE(e.actions.size() == 2 * tt::G::views * 2);
  for (std::size_t v = 0; v < 2; ++v)
    for (int s = 0; s < tt::G::views; ++s) {
      const std::size_t k = e.episode(v, s);
      CHECK(e.start_views[k] == s);  // every: slot s starts at view s
      CHECK(e.actions[2 * k] == paper_actions::index({1, 1}));
      CHECK(e.actions[2 * k + 1] == paper_actions::index({0, -2}));
    }

  // Start (1, 2): +1 elevation clamps at 1, azimuth 2 + 1 wraps to 0, then 0 - 2 wraps to 1.
  const auto dir = tt::temp_dir();
  evaluation::write_trajectories<tt::G, paper_actions>(dir / "t.json", {{"scripted", e}});
  const std::string json = tt::read(dir / "t.json");
  CHECK_THAT(json, Catch::Contains("\"elevations\": 2, \"azimuths\": 3"));
  CHECK_THAT(json, Catch::Contains("\"scripted\": {\"glimpses\": 3"));
  const std::string want =
      "{\"viewgrid\": 1, \"start\": [1, 2], \"motions\": [[1, 1], [0, -2]], "
      "\"views\": [[1, 2], [1, 0], [1, 1]], \"error\": [";
  CHECK_THAT(json, Catch::Contains(want));
  // Errors x1000 in glimpse order: the first of viewgrid 1, start 5.
  const std::size_t at = json.find(want) + want.size();
  CHECK(std::stod(json.substr(at)) == Approx(1000 * e.at(1, 5, 0)).epsilon(1e-4));
  // An EpisodeErrors made by hand carries no records: refused, not written as garbage.
  evaluation::EpisodeErrors bare(1, 1, 2);
  CHECK_THROWS_WITH(
      (evaluation::write_trajectories<tt::G, paper_actions>(dir / "u.json", {{"bare", bare}})),
      Catch::Contains("bare's episodes carry no start views"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("seeds: mean and sample deviation per method, over the runs that have it",
          "[evaluation]") {
  evaluation::Results a, b, c;
  a.set("rnd", {10, 20, {10}});
  b.set("rnd", {12, 26, {12}});
  c.set("rnd", {14, 20, {14}});
  a.set("lookaround", {8, 15, {8}});
  c.set("lookaround", {9, 17, {9}});
  const evaluation::SeedRuns runs{{1, a}, {2, b}, {3, c}};
  const auto rnd = evaluation::method_spread(runs, "rnd", false);
  CHECK(rnd.mean == Approx(12));
  CHECK(rnd.sd == Approx(2));  // sqrt((4 + 0 + 4) / 2)
  CHECK(evaluation::method_spread(runs, "rnd", true).sd == Approx(std::sqrt(12.0)));
  const auto look = evaluation::method_spread(runs, "lookaround", false);
  CHECK(look.values.size() == 2);
  CHECK(look.mean == Approx(8.5));
  CHECK(std::isnan(evaluation::spread({5}).sd));
  CHECK(evaluation::seed_methods(runs) == std::vector<std::string>{"rnd", "lookaround"});

  const auto dir = tt::temp_dir();
  evaluation::write_seed_summary(dir, runs);
  const std::string md = tt::read(dir / "seeds.md");
  CHECK_THAT(md, Catch::Contains("| rnd | 12.00 ± 2.00 | 22.00 ± 3.46 | 10.00 | 12.00 | 14.00 |"));
  CHECK_THAT(md, Catch::Contains("| lookaround | 8.50 ± 0.71 | 16.00 ± 1.41 | 8.00 | - | 9.00 |"));
  const std::string json = tt::read(dir / "seeds.json");
  CHECK_THAT(json, Catch::Contains("\"seeds\": [1, 2, 3]"));
  CHECK_THAT(json, Catch::Contains("\"rnd\": {\"average\": {\"mean\": 12, \"sd\": 2, \"values\": "
                                   "[10, 12, 14]}"));
  std::filesystem::remove_all(dir);
}
