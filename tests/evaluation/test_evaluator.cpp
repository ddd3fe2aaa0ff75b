// The evaluation protocol end to end on a tiny geometry with an untrained model: every start of
// every viewgrid is run exactly once, memorize makes a fully seen viewgrid's error zero, and the
// first glimpse's error does not depend on the policy or on T.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/policies/horizon_sweep_policy.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/policies/peek_saliency_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <map>
#include <set>
#include <utility>

using namespace lookaround;
using G = Geometry<2, 3, 8, 8, 1>;
using Model = model::LookAroundModel<G, paper_actions, float>;
using Env = LookAroundEnv<G, paper_actions, float>;

namespace {
// Viewgrid i carries its index in its first pixel (10 i + 5); the rest is noise.
ViewgridBatch<G, std::uint8_t> grids(std::size_t n) {
  ViewgridBatch<G, std::uint8_t> b(n);
  Rng rng(9);
  for (std::size_t k = 0; k < n * G::grid_size; ++k)
    b.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  for (std::size_t i = 0; i < n; ++i) b(i, 0, 0, 0, 0, 0) = static_cast<std::uint8_t>(10 * i + 5);
  return b;
}
constexpr std::array<double, 1> mean{128.0};

// Records which (viewgrid, start) each episode explores; moves at random.
struct Spy {
  static constexpr bool learned = false;
  static constexpr bool needs_logits = false;
  std::map<std::pair<int, int>, int>* seen;
  void choose(const policies::Choice<Env, float>& c, std::span<int> actions, Rng& rng) {
    if (c.t == 0)
      for (std::size_t i = 0; i < c.env.size(); ++i) {
        const double first = c.env.viewgrids().view(i, 0, 0)[0] * 255.0 + mean[0];
        const int id = static_cast<int>(std::lround((first - 5) / 10));
        const GridPosition s = c.env.start(i);
        ++(*seen)[{id, G::view_index(s.elevation, s.azimuth)}];
      }
    for (int& a : actions) a = uniform_int(rng, paper_actions::size);
  }
};

Model untrained() {
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  return m;
}
}  // namespace

TEST_CASE("the evaluator runs every start of every viewgrid exactly once", "[evaluation]") {
  Model m = untrained();
  const auto data = grids(3);
  std::map<std::pair<int, int>, int> seen;
  evaluation::EvaluationOptions o;
  o.episode_length = 2;
  o.batch_size = 4;  // 18 episodes: the last batch is partial
  const auto errors = evaluation::evaluate_errors(m, data, mean, Spy{&seen}, o);
  CHECK(errors.viewgrids == 3);
  CHECK(errors.starts == G::views);
  CHECK(errors.glimpses == 2);
  REQUIRE(seen.size() == 3 * G::views);
  for (const auto& [key, count] : seen) {
    INFO("viewgrid " << key.first << " start " << key.second);
    CHECK(count == 1);
  }
  o.max_viewgrids = 2;
  seen.clear();
  CHECK(evaluation::evaluate_errors(m, data, mean, Spy{&seen}, o).viewgrids == 2);
  CHECK(seen.size() == 2 * G::views);
}

TEST_CASE("memorize: a viewgrid whose every view was seen has error zero", "[evaluation]") {
  Model m = untrained();
  const auto data = grids(2);
  evaluation::EvaluationOptions o;
  o.episode_length = G::views;  // longer than any training T; peek-saliency sees all 6 views
  const auto errors =
      evaluation::evaluate_errors(m, data, mean, policies::PeekSaliencyPolicy({128.0}), o);
  for (std::size_t v = 0; v < 2; ++v)
    for (int s = 0; s < G::views; ++s) {
      CHECK(errors.at(v, s, G::views - 1) == 0.0);
      CHECK(errors.at(v, s, 0) > 0.0);
      // One view is still unseen before the last glimpse.
      CHECK(errors.at(v, s, G::views - 2) > 0.0);
    }
  const auto r = evaluation::summarize(errors);
  CHECK(r.average == 0.0);
  CHECK(r.adversarial == 0.0);
  // Without memorize the untrained model's own prediction stands.
  o.memorize = false;
  CHECK(evaluation::evaluate(m, data, mean, policies::PeekSaliencyPolicy({128.0}), o).average >
        0.0);
}

TEST_CASE("one-view is the first glimpse of any policy, adversarial >= average", "[evaluation]") {
  Model m = untrained();
  const auto data = grids(4);
  evaluation::EvaluationOptions one;
  one.episode_length = 1;
  const auto one_view = evaluation::evaluate(m, data, mean, policies::RandomPolicy{}, one);
  REQUIRE(one_view.per_t.size() == 1);
  CHECK(evaluation::evaluate_one_view(m, data, mean).average == one_view.average);
  CHECK(one_view.average == Approx(one_view.per_t[0]));
  evaluation::EvaluationOptions o;
  o.episode_length = 3;
  o.batch_size = 5;
  std::vector<std::size_t> progress;
  o.progress = [&](std::size_t done, std::size_t total) {
    CHECK(total == 4 * G::views);
    progress.push_back(done);
  };
  const auto sweep = evaluation::evaluate(m, data, mean, policies::HorizonSweepPolicy{}, o);
  policies::LearnedPolicy greedy;
  greedy.greedy = true;
  const auto learned = evaluation::evaluate(m, data, mean, greedy, o);
  // 24 episodes in batches of 5, reported after each batch.
  CHECK(progress == std::vector<std::size_t>{5, 10, 15, 20, 24, 5, 10, 15, 20, 24});
  o.progress = nullptr;
  for (const auto* r : {&sweep, &learned}) {
    REQUIRE(r->per_t.size() == 3);
    CHECK(r->per_t[0] == Approx(one_view.per_t[0]).epsilon(1e-6));
    CHECK(r->adversarial >= r->average);
    CHECK(r->average == Approx(r->per_t[2]));
  }
  // The same seed gives the same sampled episodes.
  const auto a = evaluation::evaluate(m, data, mean, policies::LearnedPolicy{}, o);
  const auto b = evaluation::evaluate(m, data, mean, policies::LearnedPolicy{}, o);
  CHECK(a.average == b.average);
  evaluation::EvaluationOptions bad;
  bad.episode_length = 0;
  CHECK_THROWS_WITH(evaluation::evaluate(m, data, mean, policies::RandomPolicy{}, bad),
                    Catch::Contains("episode_length"));
  CHECK_THROWS_WITH(
      evaluation::evaluate(m, ViewgridBatch<G, std::uint8_t>(), mean, policies::RandomPolicy{}),
      Catch::Contains("no viewgrids"));
}

TEST_CASE("start views: avg is the published even grid of N*M/4 starts", "[evaluation]") {
  using evaluation::StartViews;
  const auto even_grid = [](const auto& list, int views) {
    std::set<std::pair<int, int>> distinct;
    for (const auto& s : list) {
      REQUIRE(s);
      CHECK(s->elevation % 2 == 0);
      CHECK(s->azimuth % 2 == 0);
      distinct.insert({s->elevation, s->azimuth});
    }
    CHECK(distinct.size() == list.size());
    CHECK(static_cast<int>(list.size()) * 4 == views);
  };
  even_grid(evaluation::start_view_list<sun360>(StartViews::avg), sun360::views);      // 8
  even_grid(evaluation::start_view_list<modelnet>(StartViews::avg), modelnet::views);  // 15
  CHECK(evaluation::start_view_list<sun360>(StartViews::every).size() == sun360::views);
  CHECK(evaluation::start_view_list<sun360>(StartViews::adversarial).size() == sun360::views);
  const auto centre = evaluation::start_view_list<sun360>(StartViews::centre);
  REQUIRE(centre.size() == 1);
  CHECK(centre[0]->elevation == 2);  // published (N // 2, M // 2 - 1)
  CHECK(centre[0]->azimuth == 3);
  const auto random = evaluation::start_view_list<sun360>(StartViews::random);
  REQUIRE(random.size() == 1);
  CHECK_FALSE(random[0]);
  for (const auto& [value, name] : evaluation::start_views_names())
    CHECK(evaluation::parse_start_views(name) == value);
  CHECK_THROWS_WITH(
      evaluation::parse_start_views("half", "--eval-starts"),
      Catch::Contains("--eval-starts must be one of every, avg") && Catch::Contains("got 'half'"));
}

TEST_CASE("the evaluator runs exactly the chosen start views", "[evaluation]") {
  using evaluation::StartViews;
  Model m = untrained();
  const auto data = grids(3);
  evaluation::EvaluationOptions o;
  o.episode_length = 2;
  o.batch_size = 2;
  const auto starts_of = [&](StartViews s) {
    std::map<std::pair<int, int>, int> seen;
    o.starts = s;
    const auto e = evaluation::evaluate_errors(m, data, mean, Spy{&seen}, o);
    CHECK(e.viewgrids == 3);
    CHECK(static_cast<std::size_t>(e.starts) * 3 == seen.size());
    for (const auto& [key, count] : seen) CHECK(count == 1);
    return seen;
  };
  // 2 x 3 views: avg is elevation 0, azimuths 0 and 2; centre (1, 0).
  std::map<std::pair<int, int>, int> want;
  for (int i = 0; i < 3; ++i) want[{i, 0}] = want[{i, 2}] = 1;
  CHECK(starts_of(StartViews::avg) == want);
  want.clear();
  for (int i = 0; i < 3; ++i) want[{i, G::view_index(1, 0)}] = 1;
  CHECK(starts_of(StartViews::centre) == want);
  CHECK(starts_of(StartViews::adversarial).size() == 3 * G::views);
  const auto drawn = starts_of(StartViews::random);
  CHECK(drawn.size() == 3);
  CHECK(starts_of(StartViews::random) == drawn);  // seeded
  // Without motion the error depends on the start view alone: each avg slot's error is the
  // every-start error of its view.
  o.episode_length = 1;
  o.starts = StartViews::every;
  const auto every = evaluation::evaluate_errors(m, data, mean, policies::RandomPolicy{}, o);
  o.starts = StartViews::avg;
  const auto avg = evaluation::evaluate_errors(m, data, mean, policies::RandomPolicy{}, o);
  REQUIRE(avg.starts == 2);
  for (std::size_t v = 0; v < 3; ++v) {
    CHECK(avg.at(v, 0, 0) == Approx(every.at(v, G::view_index(0, 0), 0)));
    CHECK(avg.at(v, 1, 0) == Approx(every.at(v, G::view_index(0, 2), 0)));
  }
}
