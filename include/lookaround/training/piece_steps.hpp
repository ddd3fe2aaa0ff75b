// PieceSteps: a training step and a validation cut into canonical pieces (micro-batches,
// validation batches) that a Communicator spreads over processes, combined in piece order
// (Communicator::reduce_pieces, all_gather), so a run gives the same numbers on any number of
// processes. The trainer hands it its own one-piece step (Trainer::backward_piece), so the step
// itself is written once.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/nn/tensor.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/training/actor_critic_loss.hpp"

namespace lookaround::training {

/// BatchNorm: each piece normalises with its own batch statistics (per piece, not
/// synchronised). Synchronising would put a collective inside every forward and backward of
/// every glimpse; per piece keeps the one gather per step, and since the pieces do not depend
/// on the process count neither do the results. The running statistics after a step are the
/// mean over pieces of each piece's update from the same starting values (so every process
/// holds the same ones).
template <class S>
class PieceSteps {
 public:
  /// The gradients of one step cut into `k` pieces of `items`: piece c runs
  /// `piece(its items, its Rng)` (which zeroes the gradients, runs the episodes and
  /// accumulates their backward) on the process that owns it, with a stream derived from
  /// `step_seed` and c. On return every process holds the piece-order mean of the gradients of
  /// the unfrozen parameters, of the buffers and of the loss terms; `transitions` is the
  /// length of LossStats::reward_sums (summed, not averaged).
  template <class Piece>
  LossStats combine(Communicator& comm, nn::ParameterList<S> params, nn::ParameterList<S> buffers,
                    std::size_t k, const std::vector<std::size_t>& items, std::uint64_t step_seed,
                    std::size_t transitions, Piece&& piece) {
    const std::size_t per = items.size() / k;
    if (per * k != items.size())
      throw std::invalid_argument("Trainer: a batch of " + std::to_string(items.size()) +
                                  " does not cut into " + std::to_string(k) + " pieces");
    std::erase_if(params, [](const auto* p) { return p->frozen; });
    std::size_t width = 0;
    for (auto* p : params) width += static_cast<std::size_t>(p->grad.size());
    for (auto* b : buffers) width += static_cast<std::size_t>(b->value.size());
    start_.clear();
    for (auto* b : buffers)
      start_.insert(start_.end(), b->value.data(), b->value.data() + b->value.size());

    // Not a structured binding: clang 14 cannot capture one in a lambda.
    const auto range = comm.range(k);
    const std::size_t lo = range.first, hi = range.second;
    // The loss terms, then each transition's reward sum (the average baseline's counts).
    constexpr std::size_t terms = LossStats::terms.size();
    const std::size_t stats_width = terms + transitions;
    mine_.assign((hi - lo) * width, 0);
    mine_stats_.assign((hi - lo) * stats_width, 0);
    for (std::size_t c = lo; c < hi; ++c) {
      restore(buffers, start_.data());
      const std::vector<std::size_t> its(
          items.begin() + static_cast<std::ptrdiff_t>(c * per),
          items.begin() + static_cast<std::ptrdiff_t>((c + 1) * per));
      Rng rng = derived_rng(step_seed, c);
      const LossStats s = piece(its, rng);
      S* out = mine_.data() + (c - lo) * width;
      for (auto* p : params) out = std::copy(p->grad.data(), p->grad.data() + p->grad.size(), out);
      for (auto* b : buffers)
        out = std::copy(b->value.data(), b->value.data() + b->value.size(), out);
      double* st = mine_stats_.data() + (c - lo) * stats_width;
      for (std::size_t q = 0; q < terms; ++q) st[q] = s.*LossStats::terms[q];
      std::copy(s.reward_sums.begin(), s.reward_sums.end(), st + terms);
    }
    // The gradients and buffers: each value's piece-order sum (in double), times 1/k, the same
    // on every process, without gathering every piece everywhere. The loss terms are a few
    // doubles: gathered and summed here alike.
    const double inv = 1.0 / static_cast<double>(k);
    mean_.resize(width);
    comm.reduce_pieces(std::span<const S>(mine_), std::span<S>(mean_), k, inv);
    all_stats_.resize(k * stats_width);
    comm.all_gather(std::span<const double>(mine_stats_), std::span<double>(all_stats_), k);
    const S* in = mean_.data();
    for (auto* p : params) in = copy_to(in, p->grad);
    for (auto* b : buffers) in = copy_to(in, b->value);
    std::vector<double> acc(stats_width, 0.0);
    for (std::size_t c = 0; c < k; ++c)
      for (std::size_t q = 0; q < stats_width; ++q) acc[q] += all_stats_[c * stats_width + q];
    LossStats s;
    for (std::size_t q = 0; q < terms; ++q) s.*LossStats::terms[q] = acc[q] * inv;
    s.reward_sums.assign(acc.begin() + static_cast<std::ptrdiff_t>(terms), acc.end());
    return s;
  }

  /// A validation with each batch of episodes a piece: `run(batch, its Rng)` returns the batch's
  /// error sum, computed by the process that owns the batch with a stream seeded by `seed` and
  /// its index; returns the sum over every batch, the same on every process.
  template <ViewgridGeometry G, class Run>
  double validation_sum(Communicator& comm, const rollout::EpisodeWork<G>& work,
                        std::size_t batch_size, std::uint64_t seed, Run&& run) {
    std::size_t batches = 0;
    work.for_each_batch(batch_size, [&](const rollout::WorkBatch&) { ++batches; });
    if (batches == 0) return 0.0;
    const auto range = comm.range(batches);
    const std::size_t lo = range.first, hi = range.second;  // captured below: no binding
    std::vector<double> mine, all(batches);
    std::size_t index = 0;
    work.for_each_batch(batch_size, [&](const rollout::WorkBatch& b) {
      const std::size_t c = index++;
      if (c < lo || c >= hi) return;
      Rng rng = derived_rng(seed, c);
      mine.push_back(run(b, rng));
    });
    comm.all_gather(std::span<const double>(mine), std::span<double>(all), batches);
    double sum = 0;
    for (double v : all) sum += v;
    return sum;
  }

 private:
  static void restore(nn::ParameterList<S>& buffers, const S* from) {
    for (auto* b : buffers) {
      std::copy(from, from + b->value.size(), b->value.data());
      from += b->value.size();
    }
  }
  static const S* copy_to(const S* from, nn::Tensor<S>& to) {
    std::copy(from, from + to.size(), to.data());
    return from + to.size();
  }
  std::vector<S> start_, mine_, mean_;
  std::vector<double> mine_stats_, all_stats_;
};

}  // namespace lookaround::training
