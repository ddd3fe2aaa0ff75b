// The experiment's stopping stage (settings.stopping, the paper's Discussion: move until the
// reconstruction error falls under a threshold): after the fixed-T evaluation, an error head is
// fitted on the frozen lookaround agent's episodes of training viewgrids, lookaround is evaluated
// on the test split stopping at each threshold, and stopping.md, stopping.json and stopping.png
// set it beside the fixed-T lookaround's and rnd-actions' per-glimpse errors.
#pragma once

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/experiment/run_record.hpp"
#include "lookaround/stopping/fit_error_head.hpp"
#include "lookaround/stopping/stopping_plot.hpp"

namespace lookaround::experiment {

/// --stopping auto: the fixed-T lookaround's mean error after each glimpse t = 2 .. T_max, then
/// 0.9, 0.8, 0.7, 0.6 and 0.5 of its error at T_max (an estimate under the mean error at T_max
/// still stops easy episodes early: on scenes the thresholds down to 0.7 all stopped too early
/// to reach the fixed-T error), largest first, x1000.
inline std::vector<double> automatic_thresholds(const evaluation::MethodResult& lookaround) {
  std::vector<double> t;
  const auto& p = lookaround.per_t;
  for (std::size_t k = 1; k < p.size(); ++k) t.push_back(p[k]);
  if (!p.empty())
    for (double f : {0.9, 0.8, 0.7, 0.6, 0.5}) t.push_back(f * p.back());
  std::sort(t.begin(), t.end(), std::greater<>());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

/// Ex: an Experiment. Runs on rank 0 alone (its own generator, derived from the seed: the run's
/// other streams are untouched); `r` holds the fixed-T evaluation.
template <class Ex, ViewgridGeometry G>
void run_stopping_stage(Ex& ex, const Dataset<G>& data, const ViewgridBatch<G, std::uint8_t>& test,
                        const std::array<double, G::channels>& mean, const evaluation::Results& r) {
  if (!ex.communicator().root()) return;
  const auto& s = ex.settings();
  const auto& st = s.stopping;
  const auto* row = ex.find("lookaround");
  if (!row || !r.contains("lookaround"))
    throw std::logic_error("--stopping: the run has no evaluated lookaround row");
  const int budget = s.eval_episode_length();
  const auto policy = std::get<policies::LearnedPolicy>(row->policy);
  auto& model = *row->model;
  std::vector<double> x1000 =
      st.automatic ? automatic_thresholds(r.at("lookaround")) : st.thresholds;
  if (x1000.empty()) throw std::invalid_argument("--stopping: no thresholds");
  std::vector<double> mse;
  for (double v : x1000) mse.push_back(stopping::check_threshold(v, "--stopping threshold") / 1000);
  Rng rng = derived_rng(s.train.seed, 0x5709'0000ULL);  // the stopping stage's own stream
  const auto samples = stopping::collect_error_samples(model, data.train.viewgrids, mean, policy,
                                                       budget, st.episodes_per_viewgrid, rng);
  stopping::ErrorHead<typename Ex::Model::Scalar> head(
      stopping::error_feature_width<typename Ex::Model>);
  stopping::FitOptions fo;
  fo.epochs = st.head_epochs;
  stopping::StoppingReport report;
  report.budget = budget;
  report.fit = stopping::fit_error_head(head, samples, rng, fo);
  if (s.train.progress)
    std::fprintf(
        stderr,
        "stopping: error head on %zu glimpses of %zu training viewgrids, loss %.4f -> %.4f\n",
        report.fit.samples, data.train.viewgrids.size(), report.fit.initial_loss,
        report.fit.final_loss);
  stopping::StoppingOptions so;
  so.budget = budget;
  so.max_viewgrids = s.max_test_items;
  so.seed = s.train.seed;  // the evaluation's: episodes move as its lookaround's until they stop
  so.starts = s.eval_starts;
  const auto episodes = stopping::evaluate_stopping(model, head, test, mean, policy, mse, so);
  report.points = stopping::summarize_stopping(episodes);
  report.thresholds_from =
      st.automatic ? "auto (the fixed-T lookaround's mean error after each glimpse t = 2 .. T_max, "
                     "and 0.9 to 0.5 of it at T_max)"
                   : "given (--stopping)";
  for (const std::string name : {"lookaround", "rnd-actions"})
    if (r.contains(name)) report.fixed.emplace_back(name, r.at(name));
  std::ofstream(s.out / "stopping.md") << stopping::stopping_markdown(report);
  std::ofstream(s.out / "stopping.json") << stopping::stopping_json(report, version_fields());
  stopping::write_stopping_plot(s.out / "stopping.png", report);
  if (s.train.progress)
    std::fprintf(stderr, "stopping: %s\n", stopping::stopping_verdict(report).c_str());
}

}  // namespace lookaround::experiment
