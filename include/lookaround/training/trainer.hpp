// Trainer: epochs of batched episodes with Adam, gradient clipping, validation every epoch, the
// best and last checkpoints, a metrics CSV and a progress bar. One-view pretraining is the same
// trainer with episode_length 1; the exploration policy and the sidekick hooks are template
// parameters (policy classes), so `rnd-actions`, `lookaround` and `lookaround+spl` share it.
#pragma once

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/shuffle.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/optim/clip_grad_norm.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/training/actor_critic_loss.hpp"
#include "lookaround/training/model_state.hpp"
#include "lookaround/training/piece_steps.hpp"
#include "lookaround/training/progress.hpp"
#include "lookaround/training/reward_baseline.hpp"
#include "lookaround/training/train_options.hpp"
#include "lookaround/training/trainer_hooks.hpp"

namespace lookaround::training {

/// One epoch's training and validation figures.
struct EpochRecord {
  int epoch = 0;  ///< 1-based
  long iterations = 0;
  double loss = 0, train_error = 0, entropy = 0, val_error = 0, seconds = 0;
};

/// Epochs of batched episodes with Adam, validation, checkpoints, metrics and progress. M: any
/// model::CompletionModel of the geometry, actions and scalar (default: the 2019 model).
template <ViewgridGeometry G, ActionSpaceType A = paper_actions, class S = float,
          class Explore = policies::LearnedPolicy, class Reward = NoRewardShaping,
          class Imitate = NoImitation, class M = model::LookAroundModel<G, A, S>>
class Trainer {
 public:
  static_assert(model::CompletionModel<M>,
                "Trainer: M must satisfy lookaround::model::CompletionModel");
  static_assert(!model::CompletionModel<M> || model::CompletionModelOf<M, G, A, S>,
                "Trainer: the model's geometry, actions and Scalar must be the trainer's");
  using Model = M;
  using Env = LookAroundEnv<G, A, S>;
  static_assert(policies::ExplorationPolicy<Explore, Env, S>,
                "Trainer: Explore must satisfy lookaround::policies::ExplorationPolicy");
  static_assert(RewardShaper<Reward, Env>, "Trainer: Reward must satisfy RewardShaper");
  static_assert(Imitation<Imitate, Env>, "Trainer: Imitate must satisfy Imitation");

  Trainer(Model& model, TrainOptions options, Explore explore = {}, Reward reward = {},
          Imitate imitate = {})
      : model_(model),
        o_(std::move(options)),
        explore_(std::move(explore)),
        reward_(std::move(reward)),
        imitate_(std::move(imitate)),
        rng_(o_.seed) {
    check_options<G>(o_);
    // The demonstration hook owns the cross-entropy scale of its steps.
    if constexpr (Imitate::active) o_.loss.imitation_weight = imitate_.weight();
    const bool phase2 = o_.episode_length > 1 && o_.freeze_sense_fuse;
    model_.set_frozen(model::Part::sense, phase2);
    model_.set_frozen(model::Part::fuse, phase2);
    adam_.emplace(model_.parameters(), o_.lr, 0.9, 0.999, 1e-8, o_.weight_decay);
    if (o_.policy_lr > 0) {
      adam_->set_lr("act.", o_.policy_lr);
      adam_->set_lr("critic.", o_.policy_lr);
      if (model_.options().critic_full_observation) adam_->set_lr("critic_fuse.", o_.policy_lr);
    }
  }

  Explore& exploration() { return explore_; }
  Reward& reward_shaper() { return reward_; }
  Imitate& imitation() { return imitate_; }
  optim::Adam<S>& optimizer() { return *adam_; }
  Rng& rng() { return rng_; }
  const std::vector<EpochRecord>& history() const { return history_; }
  int epochs_done() const { return epochs_done_; }
  double best_val_error() const { return best_val_; }
  /// Spreads the steps' pieces (options.micro_batches) and validation over the communicator's
  /// processes; only its rank 0 writes files. It must outlive the trainer.
  void set_communicator(Communicator& comm) {
    if (comm.size() > 1 && o_.micro_batches == 0)
      throw std::invalid_argument("Trainer: training over " + std::to_string(comm.size()) +
                                  " processes needs options.micro_batches >= 1 (pieces per batch)");
    comm_ = &comm;
  }
  Communicator& communicator() const { return *comm_; }
  /// The per-channel mean inputs are centred with (fit() sets it from the training split).
  void set_mean(const std::array<double, G::channels>& mean) { mean_ = mean; }

  /// Trains until options.epochs epochs are done (continuing after a resume()).
  void fit(const Dataset<G>& data) {
    if (data.train.size() < static_cast<std::size_t>(o_.batch_size))
      throw std::invalid_argument("Trainer: the training split has fewer viewgrids than a batch");
    mean_ = data.mean();
    // Every rank starts from rank 0's parameters, whatever its own initialisation.
    if (comm_->size() > 1) broadcast_state();
    if (o_.memory_forget_bias && o_.episode_length > 1 && epochs_done_ == 0 && iterations_ == 0)
      model_.reset_memory(*o_.memory_forget_bias, rng_);
    const long batches = static_cast<long>(data.train.size()) / o_.batch_size;
    Progress progress(o_.label, batches * (o_.epochs - epochs_done_), o_.progress && comm_->root());
    long done = 0;
    for (int epoch = epochs_done_; epoch < o_.epochs; ++epoch) {
      const double t0 = progress.seconds();
      EpochRecord rec;
      rec.epoch = epoch + 1;
      const std::vector<std::size_t> order = shuffled_order(data.train.size(), rng_);
      model_.set_training(true);
      for (long b = 0; b < batches; ++b) {
        const std::vector<std::size_t> items(order.begin() + b * o_.batch_size,
                                             order.begin() + (b + 1) * o_.batch_size);
        const LossStats s = iteration(data.train, items, epoch);
        rec.loss += s.total() / batches;
        rec.train_error += s.final_error / batches;
        rec.entropy += s.entropy / batches;
        ++iterations_;
        progress.update(++done, epoch + 1, o_.epochs, b + 1, batches, s.total(),
                        history_.empty() ? -1.0 : history_.back().val_error);
      }
      rec.iterations = iterations_;
      rec.val_error = validate(data.val.size() ? data.val : data.train);
      rec.seconds = progress.seconds() - t0;
      history_.push_back(rec);
      epochs_done_ = epoch + 1;
      const bool best = rec.val_error < best_val_;
      if (best) best_val_ = rec.val_error, best_epoch_ = epochs_done_;
      write_outputs(rec, best);
    }
    // Rank 0's checkpoints are on disk before any rank goes on to read them.
    if (comm_->size() > 1) comm_->barrier();
  }

  /// One optimisation step on the given training items; returns the loss terms. The whole batch
  /// is one piece (micro_batches 0) or micro_batches pieces spread over the communicator; both
  /// run backward_piece and apply().
  LossStats iteration(const DatasetSplit<G>& split, const std::vector<std::size_t>& items,
                      int epoch) {
    rollout::RolloutOptions ro;
    ro.glimpses = o_.episode_length;
    ro.learn_policy = o_.episode_length > 1 && Explore::learned;
    ro.random_motion = epoch < o_.random_warmup_epochs;
    ro.epoch = epoch;
    ro.eager_reconstruction_weight = o_.loss.lambda_rec;
    const std::vector<double> baseline = baseline_values();
    const auto piece = [&](const std::vector<std::size_t>& its, Rng& rng) {
      return backward_piece(split, its, rng, ro, baseline);
    };
    if (o_.micro_batches == 0) return apply(piece(items, rng_), items.size());
    // One replicated draw per step seeds every piece's stream: piece c draws the same numbers
    // on whichever process computes it.
    const std::uint64_t step_seed = rng_();
    const auto transitions = static_cast<std::size_t>(std::max(o_.episode_length - 1, 0));
    return apply(pieces_.combine(*comm_, model_.parameters(), model_.buffers(),
                                 static_cast<std::size_t>(o_.micro_batches), items, step_seed,
                                 transitions, piece),
                 items.size());
  }

  /// Mean final error (with seen views pasted in) over the split, from seeded start views (or
  /// every allowed one, options.val_starts = 0), with the model in evaluation mode. With
  /// micro_batches, each batch of episodes is a piece with its own stream (any process count
  /// gives the same figure); without, one stream runs through the batches.
  double validate(const DatasetSplit<G>& split) {
    model_.set_training(false);
    Explore eval = explore_;
    if constexpr (requires { eval.greedy; }) eval.greedy = o_.greedy_validation;
    const std::size_t n =
        o_.max_val_items ? std::min(o_.max_val_items, split.size()) : split.size();
    std::vector<std::optional<GridPosition>> passes = validation_passes();
    const std::size_t npasses = passes.size();
    // Seen views pasted in; only the final error is read, so DECODE, most of an episode's cost,
    // runs once, not T times; nothing backward.
    rollout::RolloutOptions ro;
    ro.glimpses = o_.episode_length;
    ro.memorize = true;
    ro.decode = rollout::Decode::last_step;
    ro.keep_caches = false;
    const std::uint64_t seed = o_.seed ^ 0x76616c6964ULL;
    const auto work = rollout::EpisodeWork<G>::passes(n, std::move(passes));
    const auto bs = static_cast<std::size_t>(o_.batch_size);
    double sum = 0;
    if (o_.micro_batches > 0) {
      sum =
          pieces_.validation_sum(*comm_, work, bs, seed, [&](const rollout::WorkBatch& b, Rng& r) {
            const auto batch = preprocess<S>(split.viewgrids.select(b.items), mean_);
            Env env(batch);
            if (b.drawn())
              reset(env, r);
            else
              env.reset(b.starts);
            episode_.run(model_, env, eval, r, ro);
            return static_cast<double>(episode_.errors.back().sum());
          });
    } else {
      Rng vrng(seed);
      rollout::for_each_environment<A, S>(
          work, split.viewgrids, mean_, bs, [&](const rollout::WorkBatch& b, Env& env) {
            if (b.drawn()) reset(env, vrng);
            episode_.run(model_, env, eval, vrng, ro);
            sum += static_cast<double>(episode_.errors.back().sum());
          });
    }
    model_.set_training(true);
    return n ? sum / static_cast<double>(n * npasses) : 0.0;
  }

  /// Everything needed to continue exactly: model, optimizer, RNG, counters, the data's mean.
  model::Checkpoint<S> checkpoint() const {
    model::Checkpoint<S> ck = model::weights_checkpoint(model_);
    store_optimizer(*adam_, ck);
    ck.meta["rng"] = rng_state(rng_);
    ck.meta["epochs_done"] = std::to_string(epochs_done_);
    ck.meta["iterations"] = std::to_string(iterations_);
    ck.meta["best_val_error"] = exact(best_val_);
    ck.meta["best_epoch"] = std::to_string(best_epoch_);
    model::store_mean(mean_, ck);
    ck.meta["episode_length"] = std::to_string(o_.episode_length);
    if (o_.loss.advantage == Advantage::average) ck.meta["reward_baseline"] = baseline_.to_string();
    return ck;
  }
  /// Continues a run from a checkpoint written by checkpoint() / fit().
  void resume(const std::filesystem::path& path) {
    const auto ck = model::load_weights(model_, path);
    restore_optimizer(*adam_, ck);
    restore_rng(rng_, ck.value("rng"));
    epochs_done_ = std::stoi(ck.value("epochs_done"));
    iterations_ = std::stol(ck.value("iterations"));
    best_val_ = std::stod(ck.value("best_val_error"));
    best_epoch_ = std::stoi(ck.value("best_epoch"));
    // A checkpoint of another advantage (e.g. the random-motion branch) starts the averages anew.
    const auto b = ck.meta.find("reward_baseline");
    baseline_ = b == ck.meta.end() ? RewardBaseline{} : RewardBaseline::parse(b->second);
  }
  /// The average-reward baseline's running sums (Advantage::average).
  const RewardBaseline& reward_baseline() const { return baseline_; }

  /// Starts a fresh choice of the best checkpoint: after resuming from another run's
  /// checkpoint (a branch), that run's best must not stand in for this one's.
  void reset_best() {
    best_val_ = std::numeric_limits<double>::infinity();
    best_epoch_ = 0;
  }

  std::filesystem::path last_checkpoint() const { return o_.run_dir / (o_.label + "_last.ckpt"); }
  std::filesystem::path best_checkpoint() const { return o_.run_dir / (o_.label + "_best.ckpt"); }

 private:
  // Doubles in checkpoint metadata round-trip exactly.
  static std::string exact(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  void reset(Env& env, Rng& rng) const {
    if (o_.start_elevations.empty()) return env.reset(rng);
    std::vector<GridPosition> starts(env.size());
    for (auto& s : starts)
      s = {o_.start_elevations[uniform_index(rng, o_.start_elevations.size())],
           uniform_int(rng, G::azimuths)};
    env.reset(starts);
  }
  // The baseline a step uses counts the episodes of the steps before it only, so every piece of
  // the step (on any process) subtracts the same b_t; the published code counts its batch too.
  std::vector<double> baseline_values() const {
    if (o_.loss.advantage != Advantage::average) return {};
    return baseline_.values(static_cast<std::size_t>(std::max(o_.episode_length - 1, 0)));
  }
  void count_rewards(std::span<const double> sums, std::size_t episodes) {
    if (o_.loss.advantage == Advantage::average) baseline_.add(sums, static_cast<double>(episodes));
  }
  void write_outputs(const EpochRecord& r, bool best) {
    if (o_.run_dir.empty() || !comm_->root()) return;
    std::filesystem::create_directories(o_.run_dir);
    const auto csv = o_.run_dir / (o_.label + ".csv");
    const bool fresh = !std::filesystem::exists(csv);
    std::ofstream out(csv, std::ios::app);
    if (fresh) out << "epoch,iterations,loss,train_error,entropy,val_error,seconds\n";
    out << r.epoch << ',' << r.iterations << ',' << r.loss << ',' << r.train_error << ','
        << r.entropy << ',' << r.val_error << ',' << r.seconds << '\n';
    const auto ck = checkpoint();
    model::save_checkpoint(last_checkpoint(), ck);
    if (best) model::save_checkpoint(best_checkpoint(), ck);
  }

  // The step on one piece of a batch (the whole batch, or a micro-batch): gradients zeroed
  // before the run (its eager DECODE backward accumulates), episodes, backward of the loss.
  LossStats backward_piece(const DatasetSplit<G>& split, const std::vector<std::size_t>& items,
                           Rng& rng, const rollout::RolloutOptions& ro,
                           const std::vector<double>& baseline) {
    batch_ = preprocess<S>(split.viewgrids.select(items), mean_);
    Env env(batch_);
    reset(env, rng);
    adam_->zero_grad();
    episode_.run(model_, env, explore_, rng, ro, reward_, imitate_, items);
    return backpropagate(model_, episode_, o_.loss, baseline);
  }
  // The one place a step changes the model: the baseline counts the step's rewards, a
  // non-finite loss stops the run, then clipping and Adam.
  LossStats apply(LossStats s, std::size_t episodes) {
    count_rewards(s.reward_sums, episodes);
    if (!std::isfinite(s.total()))
      throw std::runtime_error("Trainer: the loss became " + std::to_string(s.total()) +
                               " at iteration " + std::to_string(iterations_ + 1));
    optim::clip_grad_norm(model_.parameters(), o_.max_grad_norm);
    adam_->step();
    return s;
  }

  // Every allowed start view, or val_starts passes of seeded ones (nullopt: draw them).
  std::vector<std::optional<GridPosition>> validation_passes() const {
    std::vector<std::optional<GridPosition>> passes;
    if (o_.val_starts == 0) {
      for (int e = 0; e < G::elevations; ++e)
        if (o_.start_elevations.empty() ||
            std::find(o_.start_elevations.begin(), o_.start_elevations.end(), e) !=
                o_.start_elevations.end())
          for (int a = 0; a < G::azimuths; ++a) passes.push_back(GridPosition{e, a});
    } else {
      passes.assign(static_cast<std::size_t>(o_.val_starts), std::nullopt);
    }
    return passes;
  }
  void broadcast_state() {
    for (auto* p : model_.parameters())
      comm_->broadcast(std::span<S>(p->value.data(), static_cast<std::size_t>(p->value.size())));
    for (auto* b : model_.buffers())
      comm_->broadcast(std::span<S>(b->value.data(), static_cast<std::size_t>(b->value.size())));
  }

  Model& model_;
  TrainOptions o_;
  Communicator* comm_ = &local_communicator();
  PieceSteps<S> pieces_;
  Explore explore_;
  Reward reward_;
  Imitate imitate_;
  Rng rng_;
  std::optional<optim::Adam<S>> adam_;
  std::array<double, G::channels> mean_{};
  ViewgridBatch<G, S> batch_;
  rollout::Rollout<G, A, S, M> episode_;
  std::vector<EpochRecord> history_;
  int epochs_done_ = 0, best_epoch_ = 0;
  long iterations_ = 0;
  double best_val_ = std::numeric_limits<double>::infinity();
  RewardBaseline baseline_;
};

// Trainer t(model, options[, explore[, reward, imitate]]) deduces the model, its geometry,
// actions and scalar, and the hooks from its arguments (the 2019 model's Trainer<G, A, S, ...>).
template <model::CompletionModel M>
Trainer(M&, TrainOptions) -> Trainer<typename M::geometry, typename M::actions, typename M::Scalar,
                                     policies::LearnedPolicy, NoRewardShaping, NoImitation, M>;
template <model::CompletionModel M, class Explore>
Trainer(M&, TrainOptions, Explore)
    -> Trainer<typename M::geometry, typename M::actions, typename M::Scalar, Explore,
               NoRewardShaping, NoImitation, M>;
template <model::CompletionModel M, class Explore, class Reward, class Imitate>
Trainer(M&, TrainOptions, Explore, Reward, Imitate)
    -> Trainer<typename M::geometry, typename M::actions, typename M::Scalar, Explore, Reward,
               Imitate, M>;

}  // namespace lookaround::training
