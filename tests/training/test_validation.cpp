// Validation: from every start view it is the evaluator's average; its options are checked.
#include <catch2/catch.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/policies/large_action_policy.hpp>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;

namespace validation_test {
using G = Geometry<4, 8, 8, 8, 3>;
using Model = model::LookAroundModel<G, paper_actions, float>;

training::TrainOptions options(int val_starts) {
  training::TrainOptions o;
  o.episode_length = 3;
  o.batch_size = 8;
  o.val_starts = val_starts;
  o.greedy_validation = true;
  o.progress = false;
  return o;
}

// The evaluator's final errors of the episodes starting on `elevations` (all if empty), averaged.
template <class Policy>
double evaluator_mean(Model& m, const Dataset<G>& data, Policy policy,
                      const std::vector<int>& elevations = {}) {
  evaluation::EvaluationOptions eo;
  eo.episode_length = 3;
  const auto e = evaluation::evaluate_errors(m, data.val.viewgrids, data.mean(), policy, eo);
  double sum = 0;
  int count = 0;
  for (std::size_t v = 0; v < e.viewgrids; ++v)
    for (int s = 0; s < e.starts; ++s) {
      const int elevation = s / G::azimuths;
      if (!elevations.empty() &&
          std::find(elevations.begin(), elevations.end(), elevation) == elevations.end())
        continue;
      sum += e.at(v, s, e.glimpses - 1);
      ++count;
    }
  return sum / count;
}

TEST_CASE("validation from every start view is the evaluator's average", "[training]") {
  const auto data = testing::scene_splits<G>(16, 12, 5);
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);

  SECTION("the greedy learned policy") {
    training::Trainer<G> t(m, options(0));
    t.set_mean(data.mean());
    policies::LearnedPolicy greedy;
    greedy.greedy = true;
    CHECK(t.validate(data.val) == Approx(evaluator_mean(m, data, greedy)).epsilon(1e-5));
  }
  SECTION("a fixed policy, starts restricted to two elevations") {
    auto o = options(0);
    o.start_elevations = {1, 2};
    training::Trainer<G, paper_actions, float, policies::LargeActionPolicy> t(m, o);
    t.set_mean(data.mean());
    const double restricted = evaluator_mean(m, data, policies::LargeActionPolicy{}, {1, 2});
    CHECK(t.validate(data.val) == Approx(restricted).epsilon(1e-5));
    // The restriction matters: from every start the mean is another number.
    CHECK(evaluator_mean(m, data, policies::LargeActionPolicy{}) !=
          Approx(restricted).epsilon(1e-3));
  }
}

TEST_CASE("several seeded starts per viewgrid are the same episodes every time", "[training]") {
  const auto data = testing::scene_splits<G>(16, 12, 5);
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  auto value = [&](int starts) {
    training::Trainer<G> t(m, options(starts));
    t.set_mean(data.mean());
    return t.validate(data.val);
  };
  const double all = value(0), one = value(1), many = value(16);
  CHECK(value(16) == many);  // seeded: every epoch is judged on the same episodes
  CHECK(value(1) == one);
  CHECK(many != one);
  CHECK(many != all);
}

TEST_CASE("validation options are checked", "[training]") {
  Model m;
  CHECK_THROWS_WITH(training::Trainer<G>(m, options(-1)),
                    Catch::Contains("val_starts must lie in 0 (every start view) to"));
  // More seeded passes than a viewgrid has views: refused, naming the bound.
  CHECK_THROWS_WITH(
      training::Trainer<G>(m, options(G::views + 1)),
      Catch::Contains("to " + std::to_string(G::views) + " (the views of a viewgrid)"));
  CHECK_NOTHROW(training::check_options<G>(options(G::views)));
  auto o = options(1);
  o.start_elevations = {4};
  CHECK_THROWS_WITH(training::Trainer<G>(m, o), Catch::Contains("start elevation 4 outside 0..3"));
}

}  // namespace validation_test
