// Episodes that may stop early: one batch run glimpse by glimpse with the error head's estimate
// after each glimpse and, per threshold, the glimpse each episode stops at; the same over an
// evaluation's (viewgrid, start view) episodes; and the features the error head is fitted on.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/env/look_around_env.hpp"
#include "lookaround/evaluation/start_views.hpp"
#include "lookaround/model/completion_model.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/nn/mse_loss.hpp"
#include "lookaround/policies/exploration_policy.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/rollout/model_inputs.hpp"
#include "lookaround/stopping/error_head.hpp"
#include "lookaround/stopping/stopping_rule.hpp"
#include "lookaround/viewgrid/transforms.hpp"

namespace lookaround::stopping {

/// The error head's input after glimpse t (0-based): [h, proprio, t], what ACT sees (the fused
/// LSTM state, (d_elev, d_azim, elevation) and the glimpse index), whatever ACT's switches hide.
template <class S>
void error_features(const nn::Tensor<S>& h, const nn::Tensor<S>& proprio, int t,
                    nn::Tensor<S>& out) {
  if (proprio.rows() != h.rows() || proprio.cols() < 3)
    throw std::invalid_argument("error_features: proprio must be (batch, >= 3) beside h");
  out.resize(h.rows(), h.cols() + 4);
  out.leftCols(h.cols()) = h;
  out.middleCols(h.cols(), 3) = proprio.leftCols(3);
  out.rightCols(1).setConstant(static_cast<S>(t));
}
/// The error head's input width for a model type.
template <class Model>
constexpr int error_feature_width = Model::hidden + 4;

/// What one batch of episodes did, glimpse by glimpse.
struct BatchEpisodes {
  int budget = 0;  ///< T_max
  int ran = 0;     ///< glimpses the batch ran: it ends once every episode has stopped
  /// [item][t]: the error (MSE, seen views pasted) and the head's estimate after glimpse t + 1,
  /// for t < ran (estimates empty without a head).
  std::vector<std::vector<double>> errors, estimates;
  std::vector<std::vector<int>> actions;  ///< [item]: the motions after glimpses 1 .. ran - 1
  std::vector<std::vector<int>> stops;    ///< [threshold][item]: the glimpse it stops at
};

/// Runs one batch (env reset) of episodes of at most `budget` glimpses with `policy`, in
/// evaluation mode, judging each glimpse's estimate (`head`; null: no estimate, every episode
/// runs the budget) against every threshold (MSE units). The batch steps as one, so it runs
/// until its last episode stops; what follows an episode's stop belongs to no episode and is
/// never read: its record (episode_of) ends at the stop. `features`, when given, receives every
/// glimpse's error_features row (glimpse-major: rows t * batch + item) for fitting.
template <ViewgridGeometry G, ActionSpaceType A, class S, class Policy, model::CompletionModel M>
void run_batch(M& model, const ErrorHead<S>* head, LookAroundEnv<G, A, S>& env, Policy& policy,
               Rng& rng, int budget, const std::vector<double>& thresholds, BatchEpisodes& out,
               bool memorize = true, nn::Tensor<S>* features = nullptr) {
  using Tensor = nn::Tensor<S>;
  static_assert(policies::ExplorationPolicy<Policy, LookAroundEnv<G, A, S>, S>,
                "run_batch: the policy must satisfy lookaround::policies::ExplorationPolicy");
  if (budget < 1)
    throw std::invalid_argument("run_batch: the budget must be >= 1 glimpse, got " +
                                std::to_string(budget));
  for (double thr : thresholds) check_threshold(thr);
  if (!thresholds.empty() && !head)
    throw std::invalid_argument("run_batch: thresholds need an error head");
  env.set_known_elevation(model.options().known_elevation);
  const std::size_t B = env.size();
  const auto rows = static_cast<Eigen::Index>(B);
  out.budget = budget;
  out.ran = 0;
  out.errors.assign(B, {});
  out.estimates.assign(B, {});
  out.actions.assign(B, {});
  out.stops.assign(thresholds.size(), std::vector<int>(B, 0));
  Tensor targets(rows, G::grid_size), views(rows, G::view_size), proprio, x, y;
  env.targets(targets.data());
  typename M::StepCache caches[2];
  const auto zero = model.zero_state(rows);
  std::vector<int> act(B, 0);
  if (features) features->resize(0, 0);
  std::size_t open = thresholds.size() * B;  // (threshold, item) pairs not yet stopped
  for (int t = 0; t < budget; ++t) {
    auto& c = caches[t % 2];
    env.glimpses(views.data());
    rollout::proprio_tensor(env, proprio);
    const bool last = t == budget - 1;
    const bool logits = !last && Policy::needs_logits;
    model.step(views, proprio, t, t == 0 ? zero : caches[(t + 1) % 2].state, c,
               {true, logits, false, false});
    if (memorize) rollout::paste_seen_views(env, c.prediction);
    const Tensor e = nn::mse_per_row(c.prediction, targets);
    out.ran = t + 1;
    for (std::size_t i = 0; i < B; ++i)
      out.errors[i].push_back(static_cast<double>(e(static_cast<Eigen::Index>(i), 0)));
    if (head || features) error_features(c.state.h, proprio, t, x);
    if (features) {
      features->conservativeResize((t + 1) * rows, x.cols());
      features->bottomRows(rows) = x;
    }
    if (head) {
      head->forward(x, y);
      for (std::size_t i = 0; i < B; ++i) {
        const double estimate = std::exp(static_cast<double>(y(static_cast<Eigen::Index>(i), 0)));
        out.estimates[i].push_back(estimate);
        for (std::size_t k = 0; k < thresholds.size(); ++k)
          if (out.stops[k][i] == 0 && (estimate <= thresholds[k] || last)) {
            out.stops[k][i] = t + 1;
            --open;
          }
      }
    }
    // Every episode has stopped: the batch ends, no motion and no glimpse follow.
    if (last || (!thresholds.empty() && open == 0)) break;
    const Tensor* scores = nullptr;  // every glimpse decodes: the model's view scores, if any
    if constexpr (model::HasViewScores<M>) scores = &c.view_scores;
    const policies::Choice<LookAroundEnv<G, A, S>, S> choice{env, logits ? &c.logits : nullptr, t,
                                                             budget, scores};
    policy.choose(choice, std::span<int>(act), rng);
    for (std::size_t i = 0; i < B; ++i) out.actions[i].push_back(act[i]);
    env.step(act);
  }
}

/// One episode as it ended under one threshold.
struct StoppedEpisode {
  int start_view = 0;             ///< e * M + a
  int glimpses = 0;               ///< glimpses taken, 1 .. T_max: the stop
  double error = 0;               ///< the reconstruction error (MSE) at the stop, the final one
  std::vector<int> actions;       ///< the glimpses - 1 motions before the stop
  std::vector<double> estimates;  ///< the head's estimate after each glimpse up to the stop
};

/// Item i of a batch under threshold k: its record ends at its stop.
inline StoppedEpisode episode_of(const BatchEpisodes& b, std::size_t k, std::size_t i,
                                 int start_view) {
  const int t = b.stops.at(k).at(i);
  if (t < 1 || t > b.ran) throw std::logic_error("episode_of: the episode never stopped");
  StoppedEpisode e;
  e.start_view = start_view;
  e.glimpses = t;
  e.error = b.errors.at(i).at(static_cast<std::size_t>(t - 1));
  e.actions.assign(b.actions.at(i).begin(), b.actions.at(i).begin() + (t - 1));
  const auto& est = b.estimates.at(i);
  e.estimates.assign(est.begin(), est.begin() + std::min<std::ptrdiff_t>(t, std::ssize(est)));
  return e;
}

/// How an evaluation with stopping runs: the evaluation's protocol (evaluator.hpp) with a budget.
struct StoppingOptions {
  int budget = 4;  ///< T_max
  std::size_t batch_size = 64;
  std::size_t max_viewgrids = 0;  ///< 0: all
  bool memorize = true;
  /// Batch c draws (policy, random starts) from derived_rng(seed, c), as the evaluator does over
  /// a communicator: episodes then move as the fixed-T evaluation's until they stop.
  std::uint64_t seed = 1;
  evaluation::StartViews starts = evaluation::StartViews::every;
};

/// Every episode under each threshold, viewgrid-major: episodes[k][v * starts + s].
struct StoppingEpisodes {
  std::size_t viewgrids = 0;
  int starts = 0;
  int budget = 0;
  std::vector<double> thresholds;  ///< MSE units
  std::vector<std::vector<StoppedEpisode>> episodes;
};

/// Every (viewgrid, start) episode of `viewgrids` under the evaluation's protocol, stopped by
/// `head` at each of `thresholds` (MSE units; one run serves them all, since an episode moves
/// the same whatever stops it later).
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
StoppingEpisodes evaluate_stopping(M& model, const ErrorHead<S>& head,
                                   const ViewgridBatch<G, std::uint8_t>& viewgrids,
                                   const std::array<double, G::channels>& mean, Policy policy,
                                   const std::vector<double>& thresholds,
                                   const StoppingOptions& o = {}) {
  if (thresholds.empty()) throw std::invalid_argument("evaluate_stopping: no thresholds");
  if (o.batch_size < 1) throw std::invalid_argument("evaluate_stopping: batch_size must be >= 1");
  const std::size_t n =
      o.max_viewgrids ? std::min(o.max_viewgrids, viewgrids.size()) : viewgrids.size();
  if (n == 0) throw std::invalid_argument("evaluate_stopping: no viewgrids");
  const auto work = evaluation::start_view_work<G>(o.starts, n);
  StoppingEpisodes out;
  out.viewgrids = n;
  out.starts = static_cast<int>(work.starts_per_viewgrid());
  out.budget = o.budget;
  out.thresholds = thresholds;
  out.episodes.assign(thresholds.size(), std::vector<StoppedEpisode>(work.size()));
  model.set_training(false);
  ViewgridBatch<G, S> batch;
  BatchEpisodes b;
  std::size_t index = 0;
  work.for_each_batch(o.batch_size, [&](const rollout::WorkBatch& wb) {
    preprocess_into(viewgrids, wb.items, mean, batch);
    LookAroundEnv<G, A, S> env(batch);
    Rng rng = derived_rng(o.seed, index++);
    if (wb.drawn())
      env.reset(rng);
    else
      env.reset(wb.starts);
    run_batch(model, &head, env, policy, rng, o.budget, thresholds, b, o.memorize);
    for (std::size_t r = 0; r < wb.items.size(); ++r) {
      const auto [v, slot] = evaluation::start_view_episode(o.starts, wb.first + r, n, out.starts);
      const GridPosition s = env.start(r);
      for (std::size_t k = 0; k < thresholds.size(); ++k)
        out.episodes[k][v * static_cast<std::size_t>(out.starts) + static_cast<std::size_t>(slot)] =
            episode_of(b, k, r, s.elevation * G::azimuths + s.azimuth);
    }
  });
  return out;
}

/// The error head's training set: one row of error_features per glimpse and its log error.
template <class S>
struct ErrorSamples {
  nn::Tensor<S> features;
  nn::Tensor<S> log_errors;  ///< (rows, 1)
};

/// The episodes the error head learns from: each of `viewgrids` explored by the frozen agent
/// (`policy`) from `episodes_per_viewgrid` random start views for the whole budget, every
/// glimpse a sample. Draws from `rng` alone (the run's other streams are untouched).
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
ErrorSamples<S> collect_error_samples(M& model, const ViewgridBatch<G, std::uint8_t>& viewgrids,
                                      const std::array<double, G::channels>& mean, Policy policy,
                                      int budget, int episodes_per_viewgrid, Rng& rng,
                                      std::size_t batch_size = 64, bool memorize = true) {
  if (viewgrids.empty()) throw std::invalid_argument("collect_error_samples: no viewgrids");
  if (episodes_per_viewgrid < 1)
    throw std::invalid_argument("collect_error_samples: episodes_per_viewgrid must be >= 1");
  const auto work = rollout::EpisodeWork<G>::passes(
      viewgrids.size(),
      std::vector<std::optional<GridPosition>>(static_cast<std::size_t>(episodes_per_viewgrid)));
  model.set_training(false);
  ErrorSamples<S> out;
  const Eigen::Index total = static_cast<Eigen::Index>(work.size()) * budget;
  out.features.resize(total, error_feature_width<M>);
  out.log_errors.resize(total, 1);
  Eigen::Index row = 0;
  ViewgridBatch<G, S> batch;
  BatchEpisodes b;
  nn::Tensor<S> f;
  work.for_each_batch(batch_size, [&](const rollout::WorkBatch& wb) {
    preprocess_into(viewgrids, wb.items, mean, batch);
    LookAroundEnv<G, A, S> env(batch);
    env.reset(rng);
    run_batch(model, static_cast<const ErrorHead<S>*>(nullptr), env, policy, rng, budget, {}, b,
              memorize, &f);
    const auto B = static_cast<Eigen::Index>(wb.items.size());
    out.features.middleRows(row, f.rows()) = f;
    for (int t = 0; t < budget; ++t)
      for (Eigen::Index i = 0; i < B; ++i)
        out.log_errors(row + t * B + i, 0) = static_cast<S>(std::log(
            std::max(b.errors[static_cast<std::size_t>(i)][static_cast<std::size_t>(t)], 1e-10)));
    row += f.rows();
  });
  return out;
}

}  // namespace lookaround::stopping
