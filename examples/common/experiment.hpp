// The paper's main experiment over any geometry: pretrain the one-view model, train rnd-actions
// (and optionally each heuristic baseline's own model), lookaround and lookaround+spl (both
// sidekicks) from it, evaluate every method on the test split from every start view, and write
// the run folder (tables, JSON, CSV, plots, pictures, checkpoints).
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <lookaround/evaluation/convergence_plot.hpp>
#include <lookaround/evaluation/episode_picture.hpp>
#include <lookaround/evaluation/error_plot.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/evaluation/results.hpp>
#include <lookaround/policies/horizon_sweep_policy.hpp>
#include <lookaround/policies/large_action_policy.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <lookaround/policies/peek_saliency_policy.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/sidekicks/demonstration_sidekick.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>
#include <lookaround/sidekicks/reward_sidekick.hpp>
#include <lookaround/sidekicks/sidekick_pictures.hpp>
#include <lookaround/training/trainer.hpp>
#include <map>
#include <optional>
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
  /// The first this many rnd-actions epochs are shared: lookaround and lookaround+spl branch off
  /// the rnd-actions run after them (a random-motion curriculum, computed once).
  int warmup_epochs = 1;
  double one_view_lr = 1e-3;
  /// Phase 2 (published 1e-4; the paper's range is 1e-4 to 3e-3). Phase 2 gets ~160 iterations
  /// on scenes: at 1e-4 rnd-actions' LSTM never learned to keep a view through sky glimpses
  /// (large-action rose above one-view); 3e-4 took rnd-actions 12.28 -> 11.57 (scenes, seed 1).
  double lr = 3e-4;
  /// ACT and critic in phase 2: with lr 3e-4, 3e-3 took lookaround 9.42 -> 8.92 (1e-2 collapsed
  /// the policy's entropy and was worse).
  double policy_lr = 3e-3;
  double reward_scale = 1.0;
  double entropy_coeff = 1e-4;
  bool normalize_advantage = false;
  /// Each motion's error reduction: measured on procedural scenes (16 x 16 views) it took
  /// lookaround from 9.15 to 8.84, below peek-saliency; --reward final is the published one.
  training::RewardSignal reward_signal = training::RewardSignal::error_reduction;
  std::vector<int> start_elevations;  ///< training starts (empty: all views)
  std::size_t max_val_items = 0;
  /// Seeded start views per validation viewgrid (0 = all): with one, two equally good epochs
  /// differed by ~0.3 x1000 on 64 scenes, as much as the gaps the best epoch is chosen on.
  int val_starts = 8;
  /// Forget-gate bias the LSTM starts phase 2 with (empty: keep one-view's, as published). One
  /// view gives the recurrence no gradient, so it arrives zeroed and each unit keeps half its
  /// cell per glimpse; measured on scenes (seed 1) the reset took rnd-actions 12.59 -> 12.31.
  /// A bias of 3 (keep ~95 % of the cell) came out a little lower than 1 on all but one row of
  /// both examples' tables, so it is the default.
  std::optional<double> memory_forget_bias = 3.0;
  std::uint64_t seed = 1;
  bool progress = true;
  bool greedy = true;  ///< lookaround acts greedily at test time
  std::size_t max_test_items = 0;
  int episode_pictures = 4;
  bool sidekicks = true;  ///< also train lookaround+spl with each sidekick
  /// On: large-action, peek-saliency and horizon-sweep each train their own model end to end with
  /// their own motions (as rnd-actions does with random ones, and the published code's
  /// demo-actions with the demonstrations), so no baseline is judged on a model that never saw its
  /// trajectories. Off (the prototype's protocol, DESIGN.md section 10): they run on the
  /// rnd-actions model, so the rows differ only in the motions. Measured in README.md.
  bool own_baseline_models = false;
  sidekicks::RewardSidekickOptions reward_sidekick;
  sidekicks::DemonstrationOptions demonstration = default_demonstration();
  /// t_sup in lookaround+spl-demo's first epoch of its own (-1: T - 1, the published start).
  int demo_start = -1;
  /// Epochs per drop of t_sup by one (0: spread so that t_sup reaches 0 within the run; the
  /// paper drops it every 50 of its ~1000 epochs, a schedule a few-epoch run cannot keep).
  int demo_drop_every = 0;

  static sidekicks::DemonstrationOptions default_demonstration() {
    sidekicks::DemonstrationOptions d;
    // Per-target normalisation (the published script's) spreads coverage over every view; the
    // all-pairs one lets a few near-perfect sky views dominate.
    d.normalization = sidekicks::CoverageNormalization::per_target;
    return d;
  }
};

/// Names of the learned methods' rows.
inline const std::string spl_reward = "lookaround+spl-reward";
inline const std::string spl_demo = "lookaround+spl-demo";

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

  /// Phase 2 with random motions: the rnd-actions model. Its state after warmup_epochs epochs is
  /// the branch point of every other phase-2 model.
  void train_rnd_actions(const Dataset<G>& data) {
    rnd_ = one_view_;
    seconds_["rnd-actions"] = timed([&] {
      auto o = base_options("rnd_actions");
      o.epochs = std::min(s_.warmup_epochs, s_.rnd_epochs);
      if (o.epochs > 0) {
        training::Trainer<G, A, float, policies::RandomPolicy> t(rnd_, o);
        t.fit(data);
        branch_ = s_.out / "branch.ckpt";
        branch_epochs_ = o.epochs;
        fs::copy_file(t.last_checkpoint(), branch_, fs::copy_options::overwrite_existing);
        rnd_curve_ = val_curve(t.history());
      }
      // The trainer's history holds only the epochs after the branch.
      for (double v : fit_fixed(data, o, rnd_, policies::RandomPolicy{}, false))
        rnd_curve_.push_back(v);
    });
    curves_.push_back({"rnd-actions", rnd_curve_});
  }

  /// The heuristic baselines' own models (own_baseline_models): each trained end to end with its
  /// own motions from the branch point for as many epochs as rnd-actions.
  void train_baselines(const Dataset<G>& data) {
    if (!s_.own_baseline_models) return;
    for_each_heuristic(data.mean(), [&](const std::string& name, auto policy) {
      Model& m = baselines_[name];
      seconds_[name] =
          timed([&] { fit_fixed(data, base_options(stage_label(name)), m, policy, true); });
    });
  }

  /// Phase 2 with the learned policy: lookaround.
  void train_lookaround(const Dataset<G>& data) {
    train_learned(data, "lookaround", lookaround_, training::NoRewardShaping{},
                  training::NoImitation{});
  }

  /// lookaround+spl: the same training with the reward sidekick, then with the demonstration
  /// sidekick, both built from the one-view model's tables of the training split (cached in the
  /// run folder), plus the paper's Fig. S1 pictures of the first training viewgrid.
  void train_sidekicks(const Dataset<G>& data) {
    const auto& train = data.train.viewgrids;
    sidekicks::OneViewOptions vo;
    vo.progress = s_.progress;
    sidekicks::OneViewTables<G> tables;
    seconds_["one-view tables"] = timed([&] {
      tables = sidekicks::load_or_compute_one_view_tables(one_view_, s_.out / s_.name, "train",
                                                          train, data.mean(), vo);
    });
    const auto scores = sidekicks::view_scores(tables.grid_errors(0, true));
    const auto kept =
        sidekicks::suppress_non_maxima(scores, G::elevations, G::azimuths,
                                       s_.reward_sidekick.neighbourhood, s_.reward_sidekick.keep);
    write_png(s_.out / "sidekick_reward_map.png",
              sidekicks::reward_figure<G>(train, 0, scores, kept));
    write_png(s_.out / "sidekick_coverage.png",
              sidekicks::coverage_figure<G>(tables.coverage(0, s_.demonstration.normalization)));

    if (s_.progress)
      std::fprintf(stderr, "%s: bonus %g per score-1 view, halved every %d phase-2 epoch(s)\n",
                   spl_reward.c_str(), s_.reward_sidekick.scale, s_.reward_sidekick.decay_every);
    spl_reward_.emplace();
    train_learned(data, spl_reward, *spl_reward_,
                  sidekicks::RewardSidekick<G>::from_tables(tables, s_.reward_sidekick),
                  training::NoImitation{});
    const auto d = demonstration_schedule();
    if (s_.progress)
      std::fprintf(stderr, "%s: t_sup %d in its first epoch, one less every %d epoch(s)\n",
                   spl_demo.c_str(), demo_start(), d.drop_every);
    spl_demo_.emplace();
    train_learned(data, spl_demo, *spl_demo_, training::NoRewardShaping{},
                  sidekicks::DemonstrationSidekick<G, A>::from_tables(tables, d));
  }

  /// The demonstration sidekick's options with t_sup's schedule laid over this run's epochs:
  /// t_sup is demo_start (T - 1 unless set) in the first epoch after the branch point and falls
  /// by one every demo_drop_every epochs (unless set: often enough to reach 0 within the run).
  sidekicks::DemonstrationOptions demonstration_schedule() const {
    auto d = s_.demonstration;
    d.episode_length = s_.episode_length;
    const int start = demo_start();
    const int own = std::max(1, s_.lookaround_epochs - branch_epochs_);
    d.drop_every = s_.demo_drop_every > 0 ? s_.demo_drop_every : std::max(1, own / (start + 1));
    // The trainer counts epochs from the start of phase 2, the shared ones included.
    d.initial_supervised_steps = start + branch_epochs_ / d.drop_every;
    return d;
  }

  /// t_sup in lookaround+spl-demo's first epoch after the branch point.
  int demo_start() const { return s_.demo_start < 0 ? s_.episode_length - 1 : s_.demo_start; }

  /// Fig. S3: validation error per epoch of every phase-2 method (convergence.png), and for each
  /// sidekick the first epoch at which it reached lookaround's final validation error.
  void write_convergence() const {
    if (curves_.empty()) return;
    evaluation::write_convergence_plot(s_.out / "convergence.png", curves_);
    std::ofstream csv(s_.out / "convergence.csv");
    csv << "method,epoch,val_error_x1000\n";
    for (const auto& c : curves_)
      for (std::size_t k = 0; k < c.values.size(); ++k)
        csv << c.name << ',' << k + 1 << ',' << c.values[k] << '\n';
  }
  /// Epoch (1-based, the shared random-motion epochs included) at which `name` first reached
  /// lookaround's final validation error, 0 if it never did; -1 if either was not trained.
  int epochs_to_lookaround(const std::string& name) const {
    const auto* a = curve("lookaround");
    const auto* b = curve(name);
    if (!a || !b || a->empty()) return -1;
    return evaluation::first_epoch_at_or_below(*b, a->back());
  }
  const std::vector<evaluation::Curve>& curves() const { return curves_; }
  /// Epochs of the learned methods, the shared random-motion epochs included.
  int learned_epochs() const { return std::max(s_.lookaround_epochs, branch_epochs_ + 1); }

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
    for_each_heuristic(mean, [&](const std::string& name, auto policy) {
      run(name, [&] { return evaluation::evaluate(baseline(name), test, mean, policy, eo); });
    });
    policies::LearnedPolicy learned;
    learned.greedy = s_.greedy;
    run("lookaround", [&] { return evaluation::evaluate(lookaround_, test, mean, learned, eo); });
    if (spl_reward_)
      run(spl_reward, [&] { return evaluation::evaluate(*spl_reward_, test, mean, learned, eo); });
    if (spl_demo_)
      run(spl_demo, [&] { return evaluation::evaluate(*spl_demo_, test, mean, learned, eo); });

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
  /// The model a heuristic baseline (by its row's name) is evaluated with: its own, or
  /// rnd-actions'.
  Model& baseline(const std::string& name) {
    const auto it = baselines_.find(name);
    return it == baselines_.end() ? rnd_ : it->second;
  }
  Model& lookaround() { return lookaround_; }
  /// The lookaround+spl models, null until train_sidekicks() ran.
  Model* spl_reward_model() { return spl_reward_ ? &*spl_reward_ : nullptr; }
  Model* spl_demo_model() { return spl_demo_ ? &*spl_demo_ : nullptr; }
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
    o.val_starts = s_.val_starts;
    o.memory_forget_bias = s_.memory_forget_bias;
    o.run_dir = s_.out;
    o.label = label;
    o.progress = s_.progress;
    return o;
  }
  /// The heuristic baselines in table order, each with its policy: f(row name, policy).
  template <class F>
  static void for_each_heuristic(const std::array<double, G::channels>& mean, F&& f) {
    f("large-action", policies::LargeActionPolicy{});
    f("peek-saliency", policies::PeekSaliencyPolicy({mean.begin(), mean.end()}));
    f("horizon-sweep", policies::HorizonSweepPolicy{});
  }
  /// A method's row name as a file-name stem: "lookaround+spl-demo" -> "lookaround_spl_demo".
  static std::string stage_label(std::string name) {
    for (char& ch : name)
      if (ch == '+' || ch == '-') ch = '_';
    return name;
  }
  static void load_best(Model& m, const fs::path& ck) {
    const auto c = training::load_checkpoint<float>(ck, training::checkpoint_shape<G, A, float>());
    training::restore_tensors(m.parameters(), c);
    training::restore_tensors(m.buffers(), c);
  }

  /// Trains `model` with a fixed exploration policy from the branch point (from the one-view model
  /// when there is none) up to rnd_epochs and loads its best epoch; returns the validation errors
  /// x1000 of the epochs it trained. `new_best`: the branch's validation error (measured with
  /// random motions) does not count as this policy's best.
  template <class Policy>
  std::vector<double> fit_fixed(const Dataset<G>& data, training::TrainOptions o, Model& model,
                                Policy policy, bool new_best) {
    model = one_view_;
    o.epochs = s_.rnd_epochs;
    training::Trainer<G, A, float, Policy> t(model, o, std::move(policy));
    if (!branch_.empty()) {
      t.resume(branch_);
      if (new_best) t.reset_best();
    }
    t.fit(data);
    // No epoch after the branch (rnd_epochs <= warmup_epochs): the model is the branch's.
    if (!t.history().empty()) load_best(model, t.best_checkpoint());
    return val_curve(t.history());
  }

  /// Trains `model` with the learned policy and the given hooks from the branch point (the
  /// rnd-actions state after the shared warm-up) up to lookaround_epochs in all.
  template <class Reward, class Imitate>
  void train_learned(const Dataset<G>& data, const std::string& name, Model& model, Reward reward,
                     Imitate imitate) {
    model = one_view_;
    auto o = base_options(stage_label(name));
    o.epochs = learned_epochs();  // one past the branch at least
    o.policy_lr = s_.policy_lr;
    o.loss.reward_scale = s_.reward_scale;
    o.loss.entropy_coeff = s_.entropy_coeff;
    o.loss.normalize_advantage = s_.normalize_advantage;
    o.loss.reward = s_.reward_signal;
    o.start_elevations = s_.start_elevations;
    o.greedy_validation = s_.greedy;  // choose the best epoch the way the test acts
    std::vector<double> c;
    seconds_[name] = timed([&] {
      training::Trainer<G, A, float, policies::LearnedPolicy, Reward, Imitate> t(
          model, o, {}, std::move(reward), std::move(imitate));
      if (!branch_.empty()) {
        t.resume(branch_);
        t.reset_best();
        c.assign(rnd_curve_.begin(),
                 rnd_curve_.begin() + std::min<std::ptrdiff_t>(t.epochs_done(), rnd_curve_.size()));
      }
      t.fit(data);
      for (const auto& r : t.history()) c.push_back(1000 * r.val_error);
      load_best(model, t.best_checkpoint());
    });
    curves_.push_back({name, c});
  }
  static std::vector<double> val_curve(const std::vector<training::EpochRecord>& h) {
    std::vector<double> v;
    for (const auto& r : h) v.push_back(1000 * r.val_error);
    return v;
  }
  const std::vector<double>* curve(const std::string& name) const {
    for (const auto& c : curves_)
      if (c.name == name) return &c.values;
    return nullptr;
  }

  ExperimentSettings s_;
  Model one_view_, rnd_, lookaround_;
  std::optional<Model> spl_reward_, spl_demo_;
  std::map<std::string, Model> baselines_;  ///< the heuristics' own models, by row name
  fs::path branch_;  ///< the rnd-actions checkpoint the learned methods start from
  int branch_epochs_ = 0;
  std::vector<double> rnd_curve_;
  std::vector<evaluation::Curve> curves_;
  std::map<std::string, double> seconds_;
};

}  // namespace lookaround::examples
