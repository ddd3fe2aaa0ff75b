// PieceSteps: the trainer's steps and validation cut into canonical pieces (micro-batches,
// validation batches) that a Communicator spreads over processes, gathered and combined in
// piece order, so a run gives the same numbers on any number of processes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/training/actor_critic_loss.hpp"

namespace lookaround::training {

/// Trainer is the lookaround::training::Trainer this serves (it is its friend).
///
/// BatchNorm: each piece normalises with its own batch statistics (per piece, not
/// synchronised). Synchronising would put a collective inside every forward and backward of
/// every glimpse; per piece keeps the one gather per step, and since the pieces do not depend
/// on the process count neither do the results. The running statistics after a step are the
/// mean over pieces of each piece's update from the same starting values (so every process
/// holds the same ones).
template <class Trainer>
class PieceSteps {
  using Buffer = std::vector<typename Trainer::Scalar>;

 public:
  LossStats iteration(Trainer& t, const auto& split, const std::vector<std::size_t>& items,
                      int epoch) {
    using S = typename Trainer::Scalar;
    auto& comm = *t.comm_;
    auto& model = t.model_;
    const auto k = static_cast<std::size_t>(t.o_.micro_batches);
    const std::size_t per = items.size() / k;
    if (per * k != items.size())
      throw std::invalid_argument("Trainer: a batch of " + std::to_string(items.size()) +
                                  " does not cut into " + std::to_string(k) + " pieces");
    // One replicated draw per step seeds every piece's stream: piece c draws the same numbers
    // on whichever process computes it.
    const std::uint64_t step_seed = t.rng_();
    auto params = model.parameters();
    auto buffers = model.buffers();
    std::erase_if(params, [](const auto* p) { return p->frozen; });
    std::size_t width = 0;
    for (auto* p : params) width += static_cast<std::size_t>(p->grad.size());
    for (auto* b : buffers) width += static_cast<std::size_t>(b->value.size());
    start_.clear();
    for (auto* b : buffers)
      start_.insert(start_.end(), b->value.data(), b->value.data() + b->value.size());

    const auto range = comm.range(k);
    const std::size_t lo = range.first, hi = range.second;
    // The loss terms, then each transition's reward sum (the average baseline's counts).
    const auto transitions = static_cast<std::size_t>(std::max(t.o_.episode_length - 1, 0));
    const std::size_t stats_width = loss_terms + transitions;
    const std::vector<double> baseline = t.baseline_values();
    mine_.assign((hi - lo) * width, 0);
    mine_stats_.assign((hi - lo) * stats_width, 0);
    rollout::RolloutOptions ro;
    ro.glimpses = t.o_.episode_length;
    ro.learn_policy = t.o_.episode_length > 1 && Trainer::exploration_learned;
    ro.random_motion = epoch < t.o_.random_warmup_epochs;
    ro.epoch = epoch;
    ro.eager_reconstruction_weight = t.o_.loss.lambda_rec;
    for (std::size_t c = lo; c < hi; ++c) {
      restore(buffers, start_.data());
      const std::vector<std::size_t> piece(
          items.begin() + static_cast<std::ptrdiff_t>(c * per),
          items.begin() + static_cast<std::ptrdiff_t>((c + 1) * per));
      Rng rng = derived_rng(step_seed, c);
      t.batch_ = preprocess<S>(split.viewgrids.select(piece), t.mean_);
      typename Trainer::Env env(t.batch_);
      t.reset(env, rng);
      t.adam_->zero_grad();  // before the run: its eager DECODE backward accumulates
      t.episode_.run(model, env, t.explore_, rng, ro, t.reward_, t.imitate_, piece);
      const LossStats s = backpropagate(model, t.episode_, t.o_.loss, baseline);
      S* out = mine_.data() + (c - lo) * width;
      for (auto* p : params) out = std::copy(p->grad.data(), p->grad.data() + p->grad.size(), out);
      for (auto* b : buffers)
        out = std::copy(b->value.data(), b->value.data() + b->value.size(), out);
      double* st = mine_stats_.data() + (c - lo) * stats_width;
      st[0] = s.reconstruction, st[1] = s.final_error, st[2] = s.policy, st[3] = s.critic;
      st[4] = s.imitation, st[5] = s.entropy, st[6] = s.entropy_bonus;
      std::copy(s.reward_sums.begin(), s.reward_sums.end(), st + loss_terms);
    }
    all_.resize(k * width);
    all_stats_.resize(k * stats_width);
    comm.all_gather(std::span<const S>(mine_), std::span<S>(all_), k);
    comm.all_gather(std::span<const double>(mine_stats_), std::span<double>(all_stats_), k);

    // Pieces combine in piece order (in double), the same sums on every process.
    sum_.assign(width, 0.0);
    for (std::size_t c = 0; c < k; ++c) {
      const S* in = all_.data() + c * width;
      for (std::size_t j = 0; j < width; ++j) sum_[j] += static_cast<double>(in[j]);
    }
    const double inv = 1.0 / static_cast<double>(k);
    std::size_t j = 0;
    for (auto* p : params)
      for (Eigen::Index q = 0; q < p->grad.size(); ++q)
        p->grad.data()[q] = static_cast<S>(sum_[j++] * inv);
    for (auto* b : buffers)
      for (Eigen::Index q = 0; q < b->value.size(); ++q)
        b->value.data()[q] = static_cast<S>(sum_[j++] * inv);
    LossStats s;
    std::vector<double> acc(stats_width, 0.0);
    for (std::size_t c = 0; c < k; ++c)
      for (std::size_t q = 0; q < stats_width; ++q) acc[q] += all_stats_[c * stats_width + q];
    s.reward_sums.assign(acc.begin() + loss_terms, acc.end());
    t.count_rewards(s.reward_sums, items.size());
    s.reconstruction = acc[0] * inv, s.final_error = acc[1] * inv, s.policy = acc[2] * inv;
    s.critic = acc[3] * inv, s.imitation = acc[4] * inv, s.entropy = acc[5] * inv;
    s.entropy_bonus = acc[6] * inv;
    if (!std::isfinite(s.total()))
      throw std::runtime_error("Trainer: the loss became " + std::to_string(s.total()) +
                               " at iteration " + std::to_string(t.iterations_ + 1));
    optim::clip_grad_norm(model.parameters(), t.o_.max_grad_norm);
    t.adam_->step();
    return s;
  }

  /// The trainer's validation with each batch of episodes a piece: its own random stream
  /// (seeded by its index), computed by one process, its error sum gathered.
  double validate(Trainer& t, const auto& split) {
    auto& comm = *t.comm_;
    t.model_.set_training(false);
    auto eval = t.explore_;
    if constexpr (requires { eval.greedy; }) eval.greedy = t.o_.greedy_validation;
    const std::size_t n =
        t.o_.max_val_items ? std::min(t.o_.max_val_items, split.size()) : split.size();
    const auto passes = t.validation_passes();
    const std::size_t npasses = passes.size();
    const auto work = rollout::EpisodeWork<typename Trainer::Geometry>::passes(n, passes);
    const auto bs = static_cast<std::size_t>(t.o_.batch_size);
    std::size_t batches = 0;
    work.for_each_batch(bs, [&](const rollout::WorkBatch&) { ++batches; });
    if (batches == 0) {
      t.model_.set_training(true);
      return 0.0;
    }
    const auto range = comm.range(batches);
    const std::size_t lo = range.first, hi = range.second;
    std::vector<double> mine, all(batches);
    const rollout::RolloutOptions ro = t.validation_rollout();
    std::size_t index = 0;
    const std::uint64_t seed = t.o_.seed ^ 0x76616c6964ULL;
    work.for_each_batch(bs, [&](const rollout::WorkBatch& b) {
      const std::size_t c = index++;
      if (c < lo || c >= hi) return;
      const auto batch =
          preprocess<typename Trainer::Scalar>(split.viewgrids.select(b.items), t.mean_);
      typename Trainer::Env env(batch);
      Rng rng = derived_rng(seed, c);
      if (b.drawn())
        t.reset(env, rng);
      else
        env.reset(b.starts);
      t.episode_.run(t.model_, env, eval, rng, ro);
      mine.push_back(static_cast<double>(t.episode_.errors.back().sum()));
    });
    comm.all_gather(std::span<const double>(mine), std::span<double>(all), batches);
    double sum = 0;
    for (double v : all) sum += v;
    t.model_.set_training(true);
    return sum / static_cast<double>(n * npasses);
  }

 private:
  static constexpr std::size_t loss_terms = 7;
  template <class List, class T>
  static void restore(List& buffers, const T* from) {
    for (auto* b : buffers) {
      std::copy(from, from + b->value.size(), b->value.data());
      from += b->value.size();
    }
  }
  Buffer start_, mine_, all_;
  std::vector<double> mine_stats_, all_stats_, sum_;
};

}  // namespace lookaround::training
