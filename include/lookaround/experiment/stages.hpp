// Stages: the experiment's stage mechanics (run a stage or resume it from the run folder, its
// record, run.json) and the training recipes every method's stage is made of: phase 1, the
// random-motion branch point, a fixed policy from the branch, the learned policy with its hooks.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/parallel.hpp"
#include "lookaround/evaluation/convergence_plot.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/experiment/run_record.hpp"
#include "lookaround/experiment/settings.hpp"
#include "lookaround/experiment/stage_record.hpp"
#include "lookaround/model/model_io.hpp"
#include "lookaround/training/trainer.hpp"

namespace lookaround::experiment {

/// The name ExperimentSettings::completion_model gives model type M: its
/// `completion_model_name`, else "2019" (the paper's network).
template <class M>
std::string completion_model_name() {
  if constexpr (requires { M::completion_model_name; })
    return std::string(M::completion_model_name);
  else
    return "2019";
}

/// What every stage of an Experiment shares: the settings, the one-view model (every phase-2
/// model starts from it), the branch point, the curves, the wall times and run.json. M: the
/// completion model every row trains (the 2019 network, or model::MaskedCompletionModel).
template <ViewgridGeometry G, ActionSpaceType A = paper_actions,
          class M = model::LookAroundModel<G, A, float>>
class Stages {
 public:
  using Model = M;

  /// Weights the one-view stage starts from instead of its random draw (e.g. a checkpoint or
  /// another format's file); settings.init_from sets a native checkpoint's.
  void initialize_with(std::function<void(Model&)> f) { initialize_ = std::move(f); }

  /// Spreads the training steps, the evaluation, the one-view tables and the transfer
  /// evaluation over the communicator's processes (they all run the whole experiment; the rest
  /// is computed alike on each). Only its rank 0 writes the
  /// run folder and prints, so the folder must be one every rank reads (a shared file system).
  /// settings.train.micro_batches must be set when there is more than one process.
  void set_communicator(Communicator& comm) {
    if (comm.size() > 1 && s_.train.micro_batches == 0)
      throw std::invalid_argument("Experiment: " + std::to_string(comm.size()) +
                                  " processes need settings.train.micro_batches >= 1");
    comm_ = &comm;
    if (!comm.root()) s_.train.progress = false;
  }
  Communicator& communicator() const { return *comm_; }

  /// The demonstration sidekick's options with t_sup's schedule laid over this run's epochs:
  /// t_sup is demo_start (T - 1 unless set) in the first epoch after the branch point and falls
  /// by one every demo_drop_every epochs (unless set: often enough to reach 0 within the run).
  sidekicks::DemonstrationOptions demonstration_schedule() const {
    auto d = s_.demonstration;
    d.episode_length = s_.episode_length();
    const int start = demo_start();
    const int own = std::max(1, s_.lookaround_epochs - branch_epochs_);
    d.drop_every = s_.demo_drop_every > 0 ? s_.demo_drop_every : std::max(1, own / (start + 1));
    // The sidekick counts epochs from the start of phase 2, the shared ones included.
    d.initial_supervised_steps = start + branch_epochs_ / d.drop_every;
    return d;
  }
  /// t_sup in lookaround+spl-demo's first epoch after the branch point: a start beyond T - 1
  /// (one chosen for a longer T) supervises every step, as T - 1 does.
  int demo_start() const {
    const int last = s_.episode_length() - 1;
    return s_.demo_start < 0 ? last : std::min(s_.demo_start, last);
  }

  /// Fig. S3: validation error per epoch of every phase-2 method (convergence.png and .csv).
  void write_convergence() const {
    if (curves_.empty() || !comm_->root()) return;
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

  Model& one_view() { return one_view_; }
  /// Wall-clock seconds per stage (a resumed stage: the seconds it took when it ran).
  const std::map<std::string, double>& seconds() const { return seconds_; }
  /// Adds a step the caller timed (e.g. making the data) to seconds() and run.json.
  void add_seconds(const std::string& step, double seconds) { seconds_[step] = seconds; }
  /// What run() writes to run.json besides the settings, so far.
  const RunRecord& run_record() const { return record_; }
  const ExperimentSettings& settings() const { return s_; }

 protected:
  explicit Stages(ExperimentSettings s) : s_(std::move(s)), one_view_(s_.model) {
    // Checked before any stage trains, not when the evaluation starts.
    if (s_.episode_length() < 2)
      throw std::invalid_argument("Experiment: T (train.episode_length) must be >= 2, got " +
                                  std::to_string(s_.episode_length()));
    if (s_.eval_glimpses != 0 && s_.eval_glimpses < s_.episode_length())
      throw std::invalid_argument("Experiment: eval_glimpses must be 0 (= T) or >= T = " +
                                  std::to_string(s_.episode_length()) + ", got " +
                                  std::to_string(s_.eval_glimpses));
    training::check_options<G>(s_.train);
    if (s_.completion_model != completion_model_name<M>())
      throw std::invalid_argument("Experiment: the settings name the completion model '" +
                                  s_.completion_model + "', this experiment trains '" +
                                  completion_model_name<M>() + "'");
    resume_ = check_resume(s_);  // a folder made with other settings: refused before any work
    fs::create_directories(s_.out);
    if (!s_.init_from.empty())
      initialize_ = [path = s_.init_from](Model& m) { model::load_weights(m, path); };
  }

  /// run.json's start: the resume warnings and changes said, the record written.
  void start_record() {
    record_.started = utc_time(std::time(nullptr));
    record_.ended.clear();
    record_.changed = merged_changes(resume_.earlier, resume_.changes);
    if (comm_->root()) {
      for (const auto& w : resume_.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      for (const auto& c : resume_.changes)
        std::fprintf(stderr, "--resume-changed: %s was %s, now %s\n", c.setting.c_str(),
                     c.was.c_str(), c.now.c_str());
    }
    write_record();
  }
  void end_record() {
    record_.ended = utc_time(std::time(nullptr));
    write_record();
  }

  /// A fixed policy's own model (own_baseline_models): trained end to end with its own motions
  /// from the branch point for as many epochs as rnd-actions.
  template <class Policy>
  void train_fixed(const Dataset<G>& data, const std::string& name, const std::string& label,
                   Model& m, Policy policy) {
    stage(
        name, label, m,
        [&](StageRecord& rec) {
          rec.curve = fit_fixed(data, fixed_options(label), m, std::move(policy), true, rec);
        },
        false);
  }

  /// Phase 1: the one-view model (T = 1, reconstruction only).
  void train_one_view(const Dataset<G>& data) {
    if (!s_.one_view_from.empty()) {
      const fs::path done = s_.one_view_from / "one_view.done";
      const auto rec = read_stage_record(done);
      if (!rec || rec->checkpoint.empty())
        throw std::runtime_error("Experiment: one_view_from: no finished one-view stage in " +
                                 s_.one_view_from.string() + " (" + done.string() + ")");
      model::load_weights(one_view_, s_.one_view_from / rec->checkpoint);
      seconds_["one-view"] = 0;
      return;
    }
    stage(
        "one-view", "one_view", one_view_,
        [&](StageRecord& rec) {
          Rng rng(s_.train.seed);
          one_view_.reset_parameters(rng);
          if (initialize_) initialize_(one_view_);
          auto o = fixed_options("one_view");
          o.episode_length = 1;
          o.epochs = s_.one_view_epochs;
          o.lr = s_.one_view_lr;
          training::Trainer t(one_view_, o);
          t.set_communicator(*comm_);
          t.fit(data);
          rec.checkpoint = t.best_checkpoint().filename().string();
          model::load_weights(one_view_, t.best_checkpoint());
        },
        false);
  }

  /// Phase 2 with random motions: the rnd-actions model. Its state after warmup_epochs epochs is
  /// the branch point of every other phase-2 model.
  void train_rnd_actions(const Dataset<G>& data, Model& rnd) {
    const StageRecord done = stage("rnd-actions", "rnd_actions", rnd, [&](StageRecord& rec) {
      rnd = one_view_;
      auto o = fixed_options("rnd_actions");
      o.epochs = std::min(s_.warmup_epochs, s_.rnd_epochs);
      if (o.epochs > 0) {
        training::Trainer t(rnd, o, policies::RandomPolicy{});
        t.set_communicator(*comm_);
        t.fit(data);
        if (comm_->root())
          fs::copy_file(t.last_checkpoint(), s_.out / "branch.ckpt",
                        fs::copy_options::overwrite_existing);
        comm_->barrier();  // the others read it next
        rec.branch_epochs = o.epochs;
        rec.curve = val_curve(t.history());
        branch_epochs_ = o.epochs;
      }
      // The trainer's history holds only the epochs after the branch.
      for (double v : fit_fixed(data, o, rnd, policies::RandomPolicy{}, false, rec))
        rec.curve.push_back(v);
    });
    branch_epochs_ = done.branch_epochs;
    rnd_curve_ = done.curve;
  }

  /// asymm-ac (settings.asymmetric_critic): lookaround with a critic that also sees the whole
  /// viewgrid in training. Its critic is wider than the branch checkpoint's, so it starts from
  /// the one-view model (critic drawn afresh) with its own random-motion warm-up of as many
  /// epochs as the shared branch.
  void train_asymmetric(const Dataset<G>& data, Model& m) {
    const std::string label = stage_label(asymm_ac);
    stage(asymm_ac, label, m, [&](StageRecord& rec) {
      Rng rng(s_.train.seed + 1);
      m.reset_parameters(rng);
      model::copy_weights(one_view_, m, {model::Part::critic});
      auto o = learned_options(label);
      o.random_warmup_epochs = branch_epochs_;
      training::Trainer t(m, o, policies::LearnedPolicy{});
      t.set_communicator(*comm_);
      t.fit(data);
      rec.curve = val_curve(t.history());
      model::load_weights(m, t.best_checkpoint());
      rec.checkpoint = t.best_checkpoint().filename().string();
    });
  }

  /// Runs a stage, or loads it from the run folder when resuming and its record is there; the
  /// record is written when it ran. `curve`: its validation curve joins the convergence plot.
  template <class Train>
  StageRecord stage(const std::string& name, const std::string& label, Model& model, Train&& train,
                    bool curve = true) {
    const fs::path done = s_.out / (label + ".done");
    std::optional<StageRecord> rec;
    if (s_.resume) rec = read_stage_record(done);
    if (rec && fs::exists(s_.out / rec->checkpoint)) {
      model::load_weights(model, s_.out / rec->checkpoint);
      record_.resumed_stages.push_back(name);
      if (s_.train.progress)
        std::fprintf(stderr, "%s: resumed from %s\n", name.c_str(),
                     (s_.out / rec->checkpoint).string().c_str());
    } else {
      if (comm_->root()) fs::remove(done);
      rec.emplace();
      rec->seconds = timed([&] { train(*rec); });
      if (comm_->root()) write_stage_record(done, *rec);
    }
    seconds_[name] = rec->seconds;
    if (curve) curves_.push_back({name, rec->curve});
    write_record();
    return *rec;
  }
  /// run.json as far as the run has come (rank 0 writes it).
  void write_record() {
    if (!comm_->root()) return;
    record_.threads = thread_count();
    record_.ranks = comm_->size();
    record_.stage_seconds = seconds_;
    write_run_record(s_, record_);
  }

  /// A fixed-policy stage's options: phase 2's without the policy's own rate and start
  /// elevations. A fresh stage: metrics of an earlier run in the same folder would be appended.
  training::TrainOptions fixed_options(const std::string& label) const {
    if (comm_->root())
      for (const char* ext : {".csv", "_last.ckpt", "_best.ckpt"})
        fs::remove(s_.out / (label + ext));
    comm_->barrier();  // no rank reads a stale one
    training::TrainOptions o = s_.train;
    o.policy_lr = 0;
    o.start_elevations.clear();
    o.greedy_validation = false;
    o.run_dir = s_.out;
    o.label = label;
    return o;
  }
  /// A learned-policy stage's options: phase 2's, for learned_epochs() (one past the branch at
  /// least), its best epoch chosen the way the test acts.
  training::TrainOptions learned_options(const std::string& label) const {
    training::TrainOptions o = fixed_options(label);
    o.epochs = learned_epochs();
    o.policy_lr = s_.train.policy_lr;
    o.start_elevations = s_.train.start_elevations;
    o.greedy_validation = s_.greedy;
    return o;
  }
  fs::path branch() const { return branch_epochs_ > 0 ? s_.out / "branch.ckpt" : fs::path(); }

  /// Trains `model` with a fixed exploration policy from the branch point (from the one-view model
  /// when there is none) up to rnd_epochs and loads its best epoch; returns the validation errors
  /// x1000 of the epochs it trained. `new_best`: the branch's validation error (measured with
  /// random motions) does not count as this policy's best.
  template <class Policy>
  std::vector<double> fit_fixed(const Dataset<G>& data, training::TrainOptions o, Model& model,
                                Policy policy, bool new_best, StageRecord& rec) {
    model = one_view_;
    o.epochs = s_.rnd_epochs;
    training::Trainer t(model, o, std::move(policy));
    t.set_communicator(*comm_);
    if (!branch().empty()) {
      t.resume(branch());
      if (new_best) t.reset_best();
    }
    t.fit(data);
    // No epoch after the branch (rnd_epochs <= warmup_epochs): the model is the branch's.
    if (!t.history().empty()) {
      model::load_weights(model, t.best_checkpoint());
      rec.checkpoint = t.best_checkpoint().filename().string();
    } else {
      rec.checkpoint = branch().filename().string();
    }
    return val_curve(t.history());
  }

  /// Trains `model` with the learned policy and the given hooks from the branch point (the
  /// rnd-actions state after the shared warm-up) up to lookaround_epochs in all.
  template <class Reward, class Imitate>
  void train_learned(const Dataset<G>& data, const std::string& name, Model& model, Reward reward,
                     Imitate imitate) {
    const std::string label = stage_label(name);
    stage(name, label, model, [&](StageRecord& rec) {
      model = one_view_;
      const auto o = learned_options(label);
      training::Trainer t(model, o, policies::LearnedPolicy{}, std::move(reward),
                          std::move(imitate));
      t.set_communicator(*comm_);
      if (!branch().empty()) {
        t.resume(branch());
        t.reset_best();
        rec.curve.assign(
            rnd_curve_.begin(),
            rnd_curve_.begin() + std::min<std::ptrdiff_t>(t.epochs_done(), rnd_curve_.size()));
      }
      t.fit(data);
      for (const auto& r : t.history()) rec.curve.push_back(1000 * r.val_error);
      model::load_weights(model, t.best_checkpoint());
      rec.checkpoint = t.best_checkpoint().filename().string();
    });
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
  Model one_view_;
  int branch_epochs_ = 0;  ///< epochs of the rnd-actions checkpoint the learned methods start from
  std::vector<double> rnd_curve_;
  std::vector<evaluation::Curve> curves_;
  std::map<std::string, double> seconds_;
  ResumeCheck resume_;  ///< what check_resume found in the folder's run.json
  RunRecord record_;
  std::function<void(Model&)> initialize_;
  Communicator* comm_ = &local_communicator();
};

}  // namespace lookaround::experiment
