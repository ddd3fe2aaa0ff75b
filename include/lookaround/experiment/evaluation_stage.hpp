// The experiment's evaluation stage: every method on the test viewgrids from every start view
// (the paper's table; or settings.eval_starts' start views, for settings.eval_glimpses glimpses),
// printed and written to results.json, results.csv, trajectories.json, error_vs_glimpse.png and
// episode_*.png in the run folder.
#pragma once

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "lookaround/evaluation/episode_picture.hpp"
#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/evaluation/evaluator.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/evaluation/trajectories.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/experiment/run_record.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/policies/random_policy.hpp"

namespace lookaround::experiment {

/// Ex: an Experiment (its models and settings). Returns the table.
template <class Ex, ViewgridGeometry G>
evaluation::Results evaluate_methods(Ex& ex, const ViewgridBatch<G, std::uint8_t>& test,
                                     const std::array<double, G::channels>& mean) {
  const auto& s = ex.settings();
  evaluation::EvaluationOptions eo;
  eo.episode_length = s.eval_episode_length();
  eo.max_viewgrids = s.max_test_items;
  eo.seed = s.train.seed;
  eo.communicator = &ex.communicator();  // its batches spread over the processes
  eo.starts = s.eval_starts;
  auto one = eo;
  one.episode_length = 1;
  evaluation::Results r;
  evaluation::MethodEpisodes episodes;  // every episode, for trajectories.json
  auto run = [&](const std::string& name, auto&& f) {
    const double sec = timed([&] {
      episodes.emplace_back(name, f());
      r.set(name, evaluation::summarize(episodes.back().second));
    });
    if (s.train.progress) std::fprintf(stderr, "evaluated %-14s in %.0f s\n", name.c_str(), sec);
  };
  run("one-view", [&] {
    return evaluation::evaluate_errors(ex.one_view(), test, mean, policies::RandomPolicy{}, one);
  });
  run("rnd-actions", [&] {
    return evaluation::evaluate_errors(ex.rnd_actions(), test, mean, policies::RandomPolicy{}, eo);
  });
  for_each_heuristic<G>(mean, [&](const std::string& name, auto policy) {
    run(name,
        [&] { return evaluation::evaluate_errors(ex.baseline(name), test, mean, policy, eo); });
  });
  policies::LearnedPolicy learned;
  learned.greedy = s.greedy;
  run("lookaround",
      [&] { return evaluation::evaluate_errors(ex.lookaround(), test, mean, learned, eo); });
  if (auto* m = ex.spl_reward_model())
    run(spl_reward, [&] { return evaluation::evaluate_errors(*m, test, mean, learned, eo); });
  if (auto* m = ex.spl_demo_model())
    run(spl_demo, [&] { return evaluation::evaluate_errors(*m, test, mean, learned, eo); });
  if (auto* m = ex.asymmetric_model())  // its critic is not run: the same path as lookaround's
    run(asymm_ac, [&] { return evaluation::evaluate_errors(*m, test, mean, learned, eo); });
  if (auto* m = ex.rnd_rewards_model())
    run(rnd_rewards, [&] { return evaluation::evaluate_errors(*m, test, mean, learned, eo); });

  if (!ex.communicator().root()) return r;  // rank 0 alone prints and writes
  evaluation::print_table(std::cout, r);
  evaluation::write_json(s.out / "results.json", r, version_fields());
  evaluation::write_csv(s.out / "results.csv", r);
  evaluation::write_error_plot(s.out / "error_vs_glimpse.png", r);
  evaluation::write_trajectories<G, typename Ex::Model::actions>(s.out / "trajectories.json",
                                                                 episodes);
  // Episode pictures (Fig. 4): the first few test viewgrids from a horizon start.
  std::vector<std::size_t> items;
  std::vector<GridPosition> starts;
  for (int k = 0; k < s.episode_pictures && static_cast<std::size_t>(k) < test.size(); ++k) {
    items.push_back(static_cast<std::size_t>(k));
    starts.push_back({G::elevations / 2, (3 * k) % G::azimuths});
  }
  const auto records =
      evaluation::record_episodes(ex.lookaround(), test, items, starts, mean, learned, eo);
  for (std::size_t k = 0; k < records.size(); ++k)
    evaluation::write_episode_png(s.out / ("episode_" + std::to_string(k) + ".png"), records[k]);
  return r;
}

}  // namespace lookaround::experiment
