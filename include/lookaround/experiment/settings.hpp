// ExperimentSettings: everything the paper's protocol (experiment/experiment.hpp) is run with.
// The phase-2 trainer's options and the sidekicks' are embedded as they are, not copied field by
// field; the stages derive their own TrainOptions from `train`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/start_views.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/sidekicks/demonstration_sidekick.hpp"
#include "lookaround/sidekicks/reward_sidekick.hpp"
#include "lookaround/training/trainer.hpp"

namespace lookaround::experiment {

namespace fs = std::filesystem;

/// The transfer stage (the paper's Table 1), run after the evaluation.
struct TransferSettings {
  bool run = true;
  std::size_t head_items = 0;  ///< training viewgrids model A's heads learn from (0 = all)
  std::size_t episodes_per_item = 2;
  int head_epochs = 40;
  int supervised_iterations = 100;      ///< per task (REINFORCE batches)
  int pose_supervised_iterations = 30;  ///< the pose reward decodes every episode: costly
  int supervised_batch = 32;
  std::size_t max_test_items = 0;   ///< test viewgrids of the task columns (0 = all)
  std::size_t max_pose_items = 32;  ///< test viewgrids of the pose columns (0 = all)
  int start_stride = 4;      ///< every 4th start view of each viewgrid, rotating over the split
  std::optional<bool> pose;  ///< unset: scenes only (data without "light" labels)

  /// A smoke test of every path in seconds (the examples' --quick).
  static TransferSettings quick() {
    TransferSettings t;
    t.head_items = 48;
    t.episodes_per_item = 1;
    t.head_epochs = 5;
    t.supervised_iterations = 2;
    t.pose_supervised_iterations = 1;
    t.supervised_batch = 8;
    t.max_test_items = 4;
    t.max_pose_items = 1;
    t.start_stride = 1;
    return t;
  }
};

/// The GAN refinement (the paper's Fig. 5 / Fig. S6, experiment/gan_stage.hpp), run after every
/// other stage when `run`: one pix2pix per method (lookaround, rnd-actions) maps its final
/// reconstructions of training viewgrids to the truth. Its own generator: nothing else changes.
struct GanSettings {
  bool run = false;
  std::size_t train_items = 1024;  ///< training viewgrids it learns from (0 = all)
  std::size_t test_items = 64;     ///< test viewgrids of gan.md's table (0 = all)
  int epochs = 3;
  int filters = 16;  ///< the U-Net's and the PatchGAN's first-level channels (pix2pix: 64)
  int pictures = 4;  ///< gan_<k>.png
  std::uint64_t seed = 50;

  static GanSettings quick() {
    GanSettings g;
    g.train_items = 32;
    g.test_items = 8;
    g.epochs = 1;
    g.filters = 4;
    g.pictures = 1;
    return g;
  }
};

/// Stopping at an error threshold (experiment/stopping_stage.hpp), run after the evaluation when
/// `run`: an error head fitted on the frozen lookaround agent, then lookaround stopping at each
/// threshold. Adds stopping.md/.json/.png and changes no other figure.
struct StoppingSettings {
  bool run = false;
  bool automatic = false;          ///< thresholds from the fixed-T lookaround's errors
  std::vector<double> thresholds;  ///< x1000 (the tables' unit), unless automatic
  int episodes_per_viewgrid = 4;   ///< training episodes (random starts) per viewgrid for the head
  int head_epochs = 30;            ///< Adam epochs of the error head

  /// The flag's text, for run.json: "off", "auto" or the list.
  std::string describe() const {
    if (!run) return "off";
    if (automatic) return "auto";
    std::string t;
    for (double v : thresholds) {
      std::string x = std::to_string(v);
      x.erase(x.find_last_not_of('0') + 1);
      if (!x.empty() && x.back() == '.') x.pop_back();
      t += (t.empty() ? "" : ",") + x;
    }
    return t;
  }
};

/// What a program adds to the run folder's run.json beyond ExperimentSettings
/// (experiment/run_record.hpp). Entries are (name, JSON value) pairs.
struct ProgramRecord {
  /// What made the data and is in no setting (sizes, file, the data's own flags): compared on
  /// --resume like the settings, under these names.
  std::vector<std::pair<std::string, std::string>> data;
  /// Each flag's value as the program read it, defaults included (null: the program's default,
  /// which the settings hold resolved); for the reader, not compared.
  std::vector<std::pair<std::string, std::string>> flags;
  std::string command;  ///< the command line
};

/// Everything one run of the protocol is made with; run.json in the run folder records it all.
struct ExperimentSettings {
  std::string name = "sun360";  ///< names the run (tables, the one-view cache)
  std::filesystem::path out = "runs/sun360";
  /// A stage whose outputs the run folder already holds (its `<label>.done` record and best
  /// checkpoint) is loaded instead of trained again; the evaluation and transfer always run.
  /// The folder's run.json must name the same settings (those that can change a result,
  /// experiment/run_record.hpp): otherwise the run stops before any work, naming the first that
  /// differs. A folder without run.json (made before it existed) resumes with a warning.
  bool resume = false;
  /// With resume: settings may differ from run.json's (each difference is printed and recorded
  /// in run.json's "changed"); finished stages load as they are, so delete the `<label>.done` of
  /// every stage the change affects.
  bool resume_changed = false;
  /// A checkpoint (model/model_io.hpp) the one-view stage starts from instead of a random draw.
  fs::path init_from;
  /// A run folder whose finished one-view stage this run loads instead of training its own
  /// (runs that differ only after phase 1, e.g. Fig. S4's budgets, share it).
  fs::path one_view_from;

  /// Phase 2 as the learned methods train it: T, batch, rates, loss, validation, the memory's
  /// forget bias, start elevations, seed and progress. Each stage copies it and sets its own
  /// epochs, run_dir and label; one-view sets T = 1 and its rate; the fixed-policy stages drop
  /// the policy's rate, loss options and start elevations (as published).
  training::TrainOptions train = paper_phase2();
  /// The network's switches (e.g. what ACT sees), shared by every model of the run.
  model::ModelOptions model;
  /// Which completion model every row trains: "2019" (the paper's network,
  /// model::LookAroundModel) or "mae" (model::MaskedCompletionModel, the masked-autoencoder
  /// rival). The program instantiates the Experiment for it; Experiment checks they agree.
  std::string completion_model = "2019";
  int one_view_epochs = 12;
  double one_view_lr = 1e-3;
  int rnd_epochs = 5;
  int lookaround_epochs = 5;
  /// The first this many rnd-actions epochs are shared: lookaround and lookaround+spl branch off
  /// the rnd-actions run after them (a random-motion curriculum, computed once).
  int warmup_epochs = 1;
  bool greedy = true;  ///< lookaround acts greedily at test time (and picks its best epoch so)
  /// Glimpses of a test episode (0: train.episode_length, the trained budget T); more than T
  /// evaluates past the budget (the paper's Fig. S4). The transfer tasks keep T.
  int eval_glimpses = 0;
  /// The start views of each test viewgrid (every: all N*M, the paper's tables).
  evaluation::StartViews eval_starts = evaluation::StartViews::every;
  std::size_t max_test_items = 0;
  int episode_pictures = 4;
  bool sidekicks = true;  ///< also train lookaround+spl with each sidekick
  /// Also train lookaround+rnd-rewards (needs sidekicks): the reward sidekick's control, its
  /// bonus spread evenly over every view (sidekicks::RewardSidekick::uniform_from_tables).
  bool rnd_rewards = false;
  /// Also train asymm-ac (the sidekicks paper's asymmetric actor-critic, published
  /// --critic_full_obs): lookaround whose critic also sees the whole viewgrid in training.
  bool asymmetric_critic = false;
  /// On: large-action, peek-saliency and horizon-sweep each train their own model end to end with
  /// their own motions (as rnd-actions does with random ones, and the published code's
  /// demo-actions with the demonstrations), so no baseline is judged on a model that never saw its
  /// trajectories. Off (the prototype's protocol): they run on the rnd-actions model, so the rows
  /// differ only in the motions. Measured in docs/results-history.md.
  bool own_baseline_models = false;
  sidekicks::RewardSidekickOptions reward_sidekick;
  sidekicks::DemonstrationOptions demonstration = default_demonstration();
  /// t_sup in lookaround+spl-demo's first epoch of its own (-1: T - 1, the published start;
  /// above T - 1 counts as T - 1).
  int demo_start = -1;
  /// Epochs per drop of t_sup by one (0: spread so that t_sup reaches 0 within the run; the
  /// paper drops it every 50 of its ~1000 epochs, a schedule a few-epoch run cannot keep).
  int demo_drop_every = 0;
  TransferSettings transfer;
  GanSettings gan;
  StoppingSettings stopping;
  ProgramRecord program;  ///< the program's own part of run.json (empty: a library caller's)

  int episode_length() const { return train.episode_length; }
  int eval_episode_length() const { return eval_glimpses > 0 ? eval_glimpses : episode_length(); }

  /// The phase-2 options measured best here (each departure from the published value says why).
  static training::TrainOptions paper_phase2() {
    training::TrainOptions o;
    /// Published 1e-4 (the paper's range is 1e-4 to 3e-3). Phase 2 gets ~160 iterations on
    /// scenes: at 1e-4 rnd-actions' LSTM never learned to keep a view through sky glimpses
    /// (large-action rose above one-view); 3e-4 took rnd-actions 12.28 -> 11.57 (scenes, seed 1).
    o.lr = 3e-4;
    /// ACT and critic: with lr 3e-4, 3e-3 took lookaround 9.42 -> 8.92 (1e-2 collapsed the
    /// policy's entropy and was worse).
    o.policy_lr = 3e-3;
    /// Each motion's error reduction: measured on procedural scenes (16 x 16 views) it took
    /// lookaround from 9.15 to 8.84, below peek-saliency; RewardSignal::final_error is published.
    o.loss.reward = training::RewardSignal::error_reduction;
    /// With one seeded start per validation viewgrid, two equally good epochs differed by ~0.3
    /// x1000 on 64 scenes, as much as the gaps the best epoch is chosen on.
    o.val_starts = 8;
    /// One view gives the recurrence no gradient, so it arrives zeroed and each unit keeps half
    /// its cell per glimpse; measured on scenes (seed 1) a re-draw took rnd-actions 12.59 ->
    /// 12.31. A bias of 3 (keep ~95 % of the cell) came out a little lower than 1 on all but one
    /// row of both examples' tables.
    o.memory_forget_bias = 3.0;
    return o;
  }
  static sidekicks::DemonstrationOptions default_demonstration() {
    sidekicks::DemonstrationOptions d;
    // Per-target normalisation (the published script's) spreads coverage over every view; the
    // all-pairs one lets a few near-perfect sky views dominate.
    d.normalization = sidekicks::CoverageNormalization::per_target;
    return d;
  }
};

}  // namespace lookaround::experiment
