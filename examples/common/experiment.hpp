// The paper's main experiment as one function over any geometry: pretrain the one-view model,
// train rnd-actions and lookaround from it, evaluate every baseline on the test split from every
// start view, and write the run folder (table, JSON, CSV, plots, episode pictures, checkpoints).
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <lookaround/evaluation/episode_picture.hpp>
#include <lookaround/evaluation/error_plot.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/evaluation/results.hpp>
#include <lookaround/policies/horizon_sweep_policy.hpp>
#include <lookaround/policies/large_action_policy.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/policies/peek_saliency_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/training/trainer.hpp>
#include <string>

namespace lookaround::examples {

namespace fs = std::filesystem;

struct ExperimentSettings {
  std::string name = "sun360";
  fs::path out = "runs/sun360";
  int episode_length = 4;
  int batch_size = 32;
  int one_view_epochs = 12;
  int rnd_epochs = 5;
  int lookaround_epochs = 5;
  int warmup_epochs = 1;  ///< random-motion epochs before the learned policy acts
  double one_view_lr = 1e-3;
  double lr = 1e-4;         ///< phase 2 (published 1e-4)
  double policy_lr = 1e-3;  ///< ACT and critic in phase 2
  double reward_scale = 1.0;
  double entropy_coeff = 1e-4;
  bool normalize_advantage = false;
  std::vector<int> start_elevations;  ///< training starts (empty: all views)
  std::size_t max_val_items = 0;
  std::uint64_t seed = 1;
  bool progress = true;
  bool greedy = true;  ///< lookaround acts greedily at test time
  std::size_t max_test_items = 0;
  int episode_pictures = 4;
};

/// Wall-clock seconds of a callable.
template <class F>
double timed(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <ViewgridGeometry G, ActionSpaceType A = paper_actions>
class Experiment {
 public:
  using Model = model::LookAroundModel<G, A, float>;

  explicit Experiment(ExperimentSettings s) : s_(std::move(s)) { fs::create_directories(s_.out); }

  /// Phase 1: the one-view model (T = 1, reconstruction only).
  void train_one_view(const Dataset<G>& data) {
    Rng rng(s_.seed);
    one_view_.reset_parameters(rng);
    auto o = base_options("one_view");
    o.episode_length = 1;
    o.epochs = s_.one_view_epochs;
    o.lr = s_.one_view_lr;
    training::Trainer<G, A, float> t(one_view_, o);
    seconds_["one-view"] = timed([&] { t.fit(data); });
    load_best(one_view_, t.best_checkpoint());
  }

  /// Phase 2 with random motions: the rnd-actions model (also the heuristics' model).
  void train_rnd_actions(const Dataset<G>& data) {
    rnd_ = one_view_;
    auto o = base_options("rnd_actions");
    o.epochs = s_.rnd_epochs;
    training::Trainer<G, A, float, policies::RandomPolicy> t(rnd_, o);
    seconds_["rnd-actions"] = timed([&] { t.fit(data); });
    load_best(rnd_, t.best_checkpoint());
  }

  /// Phase 2 with the learned policy: lookaround.
  void train_lookaround(const Dataset<G>& data) {
    lookaround_ = one_view_;
    auto o = base_options("lookaround");
    o.epochs = s_.lookaround_epochs;
    o.random_warmup_epochs = s_.warmup_epochs;
    o.policy_lr = s_.policy_lr;
    o.loss.reward_scale = s_.reward_scale;
    o.loss.entropy_coeff = s_.entropy_coeff;
    o.loss.normalize_advantage = s_.normalize_advantage;
    o.start_elevations = s_.start_elevations;
    training::Trainer<G, A, float, policies::LearnedPolicy> t(lookaround_, o);
    seconds_["lookaround"] = timed([&] { t.fit(data); });
    load_best(lookaround_, t.best_checkpoint());
  }

  /// Every method on the test viewgrids from every start view: the paper's table, written to
  /// results.json, results.csv, error_vs_glimpse.png and episode_*.png in the run folder.
  evaluation::Results evaluate_all(const ViewgridBatch<G, std::uint8_t>& test,
                                   const std::array<double, G::channels>& mean) {
    evaluation::EvaluationOptions eo;
    eo.episode_length = s_.episode_length;
    eo.max_viewgrids = s_.max_test_items;
    eo.seed = s_.seed;
    auto one = eo;
    one.episode_length = 1;
    evaluation::Results r;
    auto run = [&](const std::string& name, auto&& f) {
      const double sec = timed([&] { r.set(name, f()); });
      if (s_.progress) std::fprintf(stderr, "evaluated %-14s in %.0f s\n", name.c_str(), sec);
    };
    run("one-view",
        [&] { return evaluation::evaluate(one_view_, test, mean, policies::RandomPolicy{}, one); });
    run("rnd-actions",
        [&] { return evaluation::evaluate(rnd_, test, mean, policies::RandomPolicy{}, eo); });
    run("large-action",
        [&] { return evaluation::evaluate(rnd_, test, mean, policies::LargeActionPolicy{}, eo); });
    run("peek-saliency", [&] {
      return evaluation::evaluate(rnd_, test, mean,
                                  policies::PeekSaliencyPolicy({mean.begin(), mean.end()}), eo);
    });
    run("horizon-sweep",
        [&] { return evaluation::evaluate(rnd_, test, mean, policies::HorizonSweepPolicy{}, eo); });
    policies::LearnedPolicy learned;
    learned.greedy = s_.greedy;
    run("lookaround", [&] { return evaluation::evaluate(lookaround_, test, mean, learned, eo); });

    evaluation::print_table(std::cout, r);
    evaluation::write_json(s_.out / "results.json", r);
    evaluation::write_csv(s_.out / "results.csv", r);
    evaluation::write_error_plot(s_.out / "error_vs_glimpse.png", r);
    // Episode pictures (Fig. 4): the first few test viewgrids from a horizon start.
    std::vector<std::size_t> items;
    std::vector<GridPosition> starts;
    for (int k = 0; k < s_.episode_pictures && static_cast<std::size_t>(k) < test.size(); ++k) {
      items.push_back(static_cast<std::size_t>(k));
      starts.push_back({G::elevations / 2, (3 * k) % G::azimuths});
    }
    const auto records =
        evaluation::record_episodes(lookaround_, test, items, starts, mean, learned, eo);
    for (std::size_t k = 0; k < records.size(); ++k)
      evaluation::write_episode_png(s_.out / ("episode_" + std::to_string(k) + ".png"), records[k]);
    return r;
  }

  Model& one_view() { return one_view_; }
  Model& rnd_actions() { return rnd_; }
  Model& lookaround() { return lookaround_; }
  const std::map<std::string, double>& seconds() const { return seconds_; }
  const ExperimentSettings& settings() const { return s_; }

 private:
  training::TrainOptions base_options(const std::string& label) const {
    // A fresh stage: metrics from an earlier run in the same folder would be appended to.
    for (const char* ext : {".csv", "_last.ckpt", "_best.ckpt"}) fs::remove(s_.out / (label + ext));
    training::TrainOptions o;
    o.episode_length = s_.episode_length;
    o.batch_size = s_.batch_size;
    o.lr = s_.lr;
    o.seed = s_.seed;
    o.max_val_items = s_.max_val_items;
    o.run_dir = s_.out;
    o.label = label;
    o.progress = s_.progress;
    return o;
  }
  static void load_best(Model& m, const fs::path& ck) {
    const auto c = training::load_checkpoint<float>(ck, training::checkpoint_shape<G, A, float>());
    training::restore_tensors(m.parameters(), c);
    training::restore_tensors(m.buffers(), c);
  }

  ExperimentSettings s_;
  Model one_view_, rnd_, lookaround_;
  std::map<std::string, double> seconds_;
};

}  // namespace lookaround::examples
