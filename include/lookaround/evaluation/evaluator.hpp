// The paper's evaluation protocol: every viewgrid of a split explored from every one of its N*M
// start views (or another StartViews choice) by one model and any exploration policy, with seen
// views pasted into each prediction; the error after every glimpse, summarised as average /
// adversarial / per-glimpse.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/piece_buffer.hpp"
#include "lookaround/evaluation/episode_errors.hpp"
#include "lookaround/evaluation/start_views.hpp"
#include "lookaround/policies/random_policy.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/rollout/rollout.hpp"
#include "lookaround/viewgrid/transforms.hpp"

namespace lookaround::evaluation {

/// How the evaluation runs: batch, glimpses, start views, test items.
struct EvaluationOptions {
  /// T glimpses per episode; may exceed the T the model was trained for (1 = one-view).
  int episode_length = 4;
  /// Episodes per forward pass (the model runs in evaluation mode, so this changes speed only).
  std::size_t batch_size = 64;
  /// Evaluate the first this many viewgrids (0 = all).
  std::size_t max_viewgrids = 0;
  /// Paste seen views into the predictions ("memorize views", as published).
  bool memorize = true;
  /// Seeds the draws of sampling policies (the learned one unless greedy, random motion) and of
  /// random start views.
  std::uint64_t seed = 1;
  /// The start views of each viewgrid (every: all N*M, the paper's protocol).
  StartViews starts = StartViews::every;
  /// Called after every batch with (episodes done, episodes in all), e.g. for a progress bar.
  std::function<void(std::size_t, std::size_t)> progress;
  /// Null: one process, one random stream through all batches. Set: the batches are spread
  /// over its processes, each batch drawing from its own stream (seeded by seed and its index),
  /// and every process receives every episode's errors. The errors are then the same for any
  /// number of processes (a LocalCommunicator included).
  Communicator* communicator = nullptr;
};

/// Every episode's error after each glimpse: viewgrid v of `viewgrids` from start slot s of
/// options.starts (every: view s = e * M + a; otherwise start_view_list's s-th), with `mean` the
/// per-channel mean the model's inputs are centred with. Leaves the model in evaluation mode. Any
/// policies::ExplorationPolicy plugs in, and any model::CompletionModel.
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
EpisodeErrors evaluate_errors(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                              const std::array<double, G::channels>& mean, Policy&& policy,
                              const EvaluationOptions& options = {}) {
  using Env = LookAroundEnv<G, A, S>;
  using P = std::remove_cvref_t<Policy>;
  static_assert(policies::ExplorationPolicy<P, Env, S>,
                "evaluate: the policy must satisfy lookaround::policies::ExplorationPolicy");
  if (options.episode_length < 1)
    throw std::invalid_argument("evaluate: episode_length must be >= 1, got " +
                                std::to_string(options.episode_length));
  if (options.batch_size < 1) throw std::invalid_argument("evaluate: batch_size must be >= 1");
  for (double m : mean)
    if (!std::isfinite(m)) throw std::invalid_argument("evaluate: the channel mean is not finite");
  const std::size_t n =
      options.max_viewgrids ? std::min(options.max_viewgrids, viewgrids.size()) : viewgrids.size();
  if (n == 0) throw std::invalid_argument("evaluate: no viewgrids to evaluate");
  const int T = options.episode_length;
  const auto work = start_view_work<G>(options.starts, n);
  const auto per = static_cast<int>(work.starts_per_viewgrid());
  EpisodeErrors errors(n, per, T);
  model.set_training(false);
  Rng rng(options.seed);
  rollout::Rollout<G, A, S, M> episode;
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.memorize = options.memorize;
  ro.keep_caches = false;  // measured, never backpropagated
  // One process: one random stream through every batch. Over a communicator: batch c draws
  // from its own stream (seed, c) and runs on one process, and every process receives every
  // episode's errors, so they are the same for any number of processes.
  Communicator* comm = options.communicator;
  std::vector<std::size_t> firsts;  // batch c's first episode (batches do not cross passes)
  work.for_each_batch(options.batch_size,
                      [&](const rollout::WorkBatch& b) { firsts.push_back(b.first); });
  const std::size_t batches = firsts.size();
  // Row r of a piece: T errors, the start view, T - 1 actions (exact in a double).
  const auto row = static_cast<std::size_t>(2 * T);
  const std::size_t stride = options.batch_size * row;
  PieceBuffer<double> buffer(comm, batches, stride);
  std::size_t index = 0;
  ViewgridBatch<G, S> batch;  // one buffer for every batch
  work.for_each_batch(options.batch_size, [&](const rollout::WorkBatch& b) {
    const std::size_t c = index++;
    if (!buffer.owns(c)) return;
    preprocess_into(viewgrids, b.items, mean, batch);
    Env env(batch);
    Rng own = comm ? derived_rng(options.seed, c) : Rng(0);
    Rng& draws = comm ? own : rng;
    if (b.drawn())
      env.reset(draws);  // random start views
    else
      env.reset(b.starts);
    episode.run(model, env, policy, draws, ro);
    double* values = buffer.piece(c);
    for (std::size_t r = 0; r < b.items.size(); ++r) {
      double* out = values + r * row;
      for (int t = 0; t < T; ++t)
        out[t] = static_cast<double>(
            episode.errors[static_cast<std::size_t>(t)](static_cast<Eigen::Index>(r), 0));
      const GridPosition start = env.start(r);
      out[T] = start.elevation * G::azimuths + start.azimuth;
      for (int t = 0; t + 1 < T; ++t)
        out[T + 1 + t] = episode.actions[static_cast<std::size_t>(t)][r];
    }
    if (options.progress) options.progress(b.first + b.items.size(), work.size());
  });
  const std::vector<double> all = std::move(buffer).gather();
  errors.start_views.assign(errors.viewgrids * static_cast<std::size_t>(per), 0);
  errors.actions.assign(errors.start_views.size() * static_cast<std::size_t>(T - 1), 0);
  // Row r of batch c is episode firsts[c] + r; a short batch's padding is never read.
  for (std::size_t c = 0; c < batches; ++c) {
    const std::size_t size = (c + 1 < batches ? firsts[c + 1] : work.size()) - firsts[c];
    for (std::size_t r = 0; r < size; ++r) {
      const auto [v, slot] = start_view_episode(options.starts, firsts[c] + r, n, per);
      const double* in = all.data() + c * stride + r * row;
      const std::size_t k = errors.episode(v, slot);
      errors.start_views[k] = static_cast<int>(in[T]);
      for (int t = 0; t + 1 < T; ++t)
        errors.actions[k * static_cast<std::size_t>(T - 1) + static_cast<std::size_t>(t)] =
            static_cast<int>(in[T + 1 + t]);
      for (int t = 0; t < T; ++t) {
        const double e = in[t];
        if (!std::isfinite(e))
          throw std::runtime_error("evaluate: the model's error is " + std::to_string(e) +
                                   " on viewgrid " + std::to_string(v));
        errors.at(v, slot, t) = e;
      }
    }
  }
  return errors;
}

/// The summary (x 1000) of evaluate_errors.
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
MethodResult evaluate(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                      const std::array<double, G::channels>& mean, Policy&& policy,
                      const EvaluationOptions& options = {}) {
  return summarize(evaluate_errors(model, viewgrids, mean, std::forward<Policy>(policy), options));
}

/// The `one-view` result: the same protocol with T = 1 (no motion, so no policy).
template <model::CompletionModel M, ViewgridGeometry G = typename M::geometry>
MethodResult evaluate_one_view(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                               const std::array<double, G::channels>& mean,
                               EvaluationOptions options = {}) {
  options.episode_length = 1;
  return evaluate(model, viewgrids, mean, policies::RandomPolicy{}, options);
}

}  // namespace lookaround::evaluation
