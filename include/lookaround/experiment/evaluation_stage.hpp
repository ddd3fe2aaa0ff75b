// The experiment's evaluation stage: every method on the test viewgrids from every start view
// (the paper's table; or settings.eval_starts' start views, for settings.eval_glimpses glimpses),
// printed and written to results.json, results.csv, trajectories.json, error_vs_glimpse.png,
// behaviour.md/.json/.png and episode_*.png (with episodes.md) in the run folder.
#pragma once

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "lookaround/evaluation/behaviour.hpp"
#include "lookaround/evaluation/behaviour_plot.hpp"
#include "lookaround/evaluation/episode_picture.hpp"
#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/evaluation/evaluator.hpp"
#include "lookaround/evaluation/motion_cost_table.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/evaluation/trajectories.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/experiment/run_record.hpp"
#include "lookaround/policies/learned_policy.hpp"

namespace lookaround::experiment {

/// The episode pictures (Fig. 4), chosen by a rule rather than by hand: of the test viewgrids
/// explored from the centre start view (N/2, M/2 - 1; published start_view 1), the
/// settings.episode_pictures whose final lookaround error is nearest lookaround's median there
/// (nearest first), each drawn under lookaround beside the same episode under the heuristic with
/// the lowest average error. episode_<k>.png and episodes.md (the rule and the picks). The errors
/// come from the evaluation when its start views hold the centre one, else from an evaluation of
/// lookaround from it; the pictures' own episodes run on their own generator (numbers unchanged).
template <class Ex, ViewgridGeometry G, class Policy>
void write_episode_pictures(Ex& ex, const ViewgridBatch<G, std::uint8_t>& test,
                            const std::array<double, G::channels>& mean, Policy& learned,
                            const evaluation::EvaluationOptions& eo,
                            const evaluation::MethodEpisodes& episodes,
                            const evaluation::Results& r) {
  const auto& s = ex.settings();
  if (s.episode_pictures <= 0 || test.empty()) return;
  const GridPosition centre = *evaluation::start_view_list<G>(evaluation::StartViews::centre)[0];
  const evaluation::EpisodeErrors* look = nullptr;
  for (const auto& [name, e] : episodes)
    if (name == "lookaround") look = &e;
  if (!look) return;
  const auto list = evaluation::start_view_list<G>(s.eval_starts);
  int slot = -1;
  for (std::size_t k = 0; k < list.size(); ++k)
    if (list[k] && *list[k] == centre) slot = static_cast<int>(k);
  evaluation::EpisodeErrors from_centre;
  if (slot < 0) {  // the evaluation did not start there: lookaround from the centre alone
    auto one = eo;
    one.starts = evaluation::StartViews::centre;
    one.communicator = nullptr;  // rank 0 alone draws the pictures: no collective here
    from_centre = evaluation::evaluate_errors(ex.lookaround(), test, mean, learned, one);
    look = &from_centre;
    slot = 0;
  }
  std::vector<double> final_errors;
  for (std::size_t v = 0; v < look->viewgrids; ++v)
    final_errors.push_back(1000.0 * look->at(v, slot, look->glimpses - 1));
  const double median = evaluation::median(final_errors);
  const auto items =
      evaluation::nearest_median(final_errors, static_cast<std::size_t>(s.episode_pictures));
  const std::vector<GridPosition> starts(items.size(), centre);
  const typename Ex::Row* rival_row = nullptr;  // the heuristic of lowest average error
  for (const auto& m : ex.methods())
    if (m.kind == MethodKind::heuristic && r.contains(m.name) &&
        (!rival_row || r.at(m.name).average < r.at(rival_row->name).average))
      rival_row = &m;
  const std::string best = rival_row ? rival_row->name : std::string();
  const auto records =
      evaluation::record_episodes(ex.lookaround(), test, items, starts, mean, learned, eo);
  std::vector<evaluation::EpisodeRecord<G>> rival;
  if (rival_row)
    rival = with_policy(*rival_row, [&](auto& policy) {
      return evaluation::record_episodes(*rival_row->model, test, items, starts, mean, policy, eo);
    });
  const std::string rule =
      "test viewgrids explored from the centre start view (elevation " +
      std::to_string(centre.elevation) + ", azimuth " + std::to_string(centre.azimuth) +
      "), the ones whose final lookaround error is nearest lookaround's median there (" +
      evaluation::format_number(median) + " x1000 over " + std::to_string(final_errors.size()) +
      " viewgrids), nearest first";
  std::string md = "# Episode pictures\n\nChosen by rule, not by hand: " + rule +
                   ". Each is drawn under lookaround" +
                   (best.empty() ? std::string()
                                 : " and, beside it, under " + best +
                                       " (the heuristic of lowest average error)") +
                   ". Rows: the truth, then the prediction after each glimpse (red: the "
                   "glimpse, yellow: earlier ones), error x1000. The table gives each drawn "
                   "episode's final error x1000.\n\n| picture | viewgrid | lookaround | " +
                   (best.empty() ? std::string("-") : best) + " |\n|---|---:|---:|---:|\n";
  for (std::size_t k = 0; k < records.size(); ++k) {
    const std::string file = "episode_" + std::to_string(k) + ".png";
    std::vector<std::pair<std::string, Image>> pictures{
        {"lookaround", evaluation::episode_picture(records[k])}};
    if (k < rival.size()) pictures.emplace_back(best, evaluation::episode_picture(rival[k]));
    const std::string caption =
        "test viewgrid " + std::to_string(items[k]) + " from the centre start (e" +
        std::to_string(centre.elevation) + ", a" + std::to_string(centre.azimuth) +
        "): lookaround's final error " + evaluation::format_number(final_errors[items[k]]) +
        " x1000,\nrank " + std::to_string(k + 1) + " by distance to its median there (" +
        evaluation::format_number(median) + " over " + std::to_string(final_errors.size()) +
        " viewgrids)" + (best.empty() ? std::string() : "; beside it the best heuristic, " + best);
    write_png(s.out / file, evaluation::side_by_side(pictures, caption));
    md += "| " + file + " | " + std::to_string(items[k]) + " | " +
          evaluation::format_number(1000.0 * records[k].errors.back()) + " | " +
          (k < rival.size() ? evaluation::format_number(1000.0 * rival[k].errors.back()) : "-") +
          " |\n";
  }
  std::ofstream(s.out / "episodes.md") << md;
}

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
  for (const auto& m : ex.methods())  // asymm-ac's critic is not run: the path is lookaround's
    run(m.name, [&] {
      return with_policy(m, [&](auto& policy) {
        return evaluation::evaluate_errors(*m.model, test, mean, policy,
                                           m.glimpses == 1 ? one : eo);
      });
    });
  // The pictures' lookaround episodes move as its row does.
  auto learned = std::get<policies::LearnedPolicy>(ex.find("lookaround")->policy);

  if (!ex.communicator().root()) return r;  // rank 0 alone prints and writes
  evaluation::print_table(std::cout, r);
  evaluation::write_json(s.out / "results.json", r, version_fields());
  evaluation::write_csv(s.out / "results.csv", r);
  evaluation::write_error_plot(s.out / "error_vs_glimpse.png", r);
  const auto trajectories = evaluation::trajectory_set<G, typename Ex::Model::actions>(episodes);
  evaluation::write_trajectories(s.out / "trajectories.json", trajectories);
  // What the motions did: behaviour.md, behaviour.json and behaviour.png.
  const auto behaviour = evaluation::behaviour(trajectories);
  evaluation::write_behaviour_tables(s.out, behaviour);
  if (!behaviour.methods.empty())
    evaluation::write_behaviour_png(s.out / "behaviour.png", behaviour);
  // A run trained with a motion cost: what each method's motions cost beside its error.
  if (s.train.loss.motion_cost.active())
    std::ofstream(s.out / "motion_cost.md")
        << evaluation::motion_cost_markdown(r, behaviour, s.train.loss.motion_cost);
  write_episode_pictures(ex, test, mean, learned, eo, episodes, r);
  return r;
}

}  // namespace lookaround::experiment
