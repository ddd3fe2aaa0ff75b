// The transfer harness: every test viewgrid explored from every start view by an agent (model B)
// with any exploration policy while the task model (model A) sees the same glimpses and predicts;
// scores per task, and pose estimation from the agent's own reconstruction; its batches optionally
// spread over a communicator's processes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/piece_buffer.hpp"
#include "lookaround/rollout/episode_work.hpp"
#include "lookaround/rollout/rollout.hpp"
#include "lookaround/transfer/pose_estimation.hpp"
#include "lookaround/transfer/task_model.hpp"
#include "lookaround/transfer/transfer_metrics.hpp"

namespace lookaround::transfer {

/// How the transfer evaluation runs: batch, start views, test items.
struct TransferOptions {
  int episode_length = 4;         ///< T glimpses; model A's heads for T glimpses predict
  std::size_t batch_size = 64;    ///< episodes per forward pass (speed only)
  std::size_t max_viewgrids = 0;  ///< the first this many test viewgrids (0 = all)
  /// Every start view (1), or every k-th: viewgrid i starts from views i, i + k, i + 2k, ...
  /// (mod N*M), so the starts stay uniform over the grid across the split at 1/k of the cost.
  int start_stride = 1;
  /// Estimate the pose of every view of the true viewgrid from the agent's reconstruction
  /// after the last glimpse (needs the agent's DECODE, the costly part).
  bool pose = false;
  bool memorize = true;    ///< paste seen views into the reconstruction (as the evaluation does)
  std::uint64_t seed = 1;  ///< draws of sampling policies
  std::function<void(std::size_t, std::size_t)> progress;
  /// Null: one process, one random stream through all batches. Set: the batches are spread over
  /// its processes, batch c drawing from its own stream (seed, c), and every process receives
  /// every episode's predictions, so the scores are the same for any number of processes (a
  /// LocalCommunicator included), as in evaluation::EvaluationOptions.
  Communicator* communicator = nullptr;
};

/// Scores by name: each task's ("recognition" accuracy %, "surface_area" RMSE x 100, ...) and
/// "pose_azimuth" / "pose_elevation" (mean absolute error, degrees) when pose was asked for;
/// beside each, "<name>_sem": its jackknife standard error over viewgrids (NaN for one).
struct TransferScores {
  std::map<std::string, double> scores;
  std::size_t episodes = 0;
  double at(const std::string& name) const {
    const auto it = scores.find(name);
    if (it == scores.end()) throw std::out_of_range("TransferScores: no score '" + name + "'");
    return it->second;
  }
};

/// A task's score from its predictions: accuracy (%) for classes, RMSE x 100 of the relative
/// error for regressed values.
inline double task_score(const TaskSpec& task, std::span<const float> predicted,
                         std::span<const float> truth) {
  return task.kind == TaskKind::classification ? accuracy_percent(predicted, truth)
                                               : relative_rmse_x100(predicted, truth);
}

/// Runs the harness. `task` may be null (pose only); its heads for options.episode_length
/// glimpses predict every task whose label the test split has. Leaves the models in evaluation
/// mode.
template <model::CompletionModel M, class Policy, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
TransferScores evaluate_transfer(M& agent, Policy&& policy,
                                 std::type_identity_t<TaskModel<G, A, S, M>>* task,
                                 const DatasetSplit<G>& test,
                                 const std::array<double, G::channels>& mean,
                                 const TransferOptions& o = {}) {
  using Env = LookAroundEnv<G, A, S>;
  const int T = o.episode_length;
  if (T < 1) throw std::invalid_argument("evaluate_transfer: episode_length must be >= 1");
  if (o.batch_size < 1) throw std::invalid_argument("evaluate_transfer: batch_size must be >= 1");
  if (o.start_stride < 1 || o.start_stride > G::views)
    throw std::invalid_argument("evaluate_transfer: start_stride must be in [1, N*M], got " +
                                std::to_string(o.start_stride));
  if (!task && !o.pose) throw std::invalid_argument("evaluate_transfer: no task and no pose");
  const std::size_t n = o.max_viewgrids ? std::min(o.max_viewgrids, test.size()) : test.size();
  if (n == 0) throw std::invalid_argument("evaluate_transfer: no test viewgrids");
  std::vector<std::size_t> tasks;  // the tasks the test split has labels for
  if (task)
    for (std::size_t k = 0; k < task->tasks().size(); ++k)
      if (test.has_label(task->tasks()[k].label)) {
        check_targets(task->tasks()[k], test.label(task->tasks()[k].label));
        task->head(k, T);  // throws when model A has no head for T glimpses
        tasks.push_back(k);
      }
  agent.set_training(false);
  if (task) task->trunk().set_training(false);
  Rng rng(o.seed);
  M* trunk = task ? &task->trunk() : &agent;
  rollout::Rollout<G, A, S, M> ep;
  ep.observer = trunk == &agent ? nullptr : trunk;  // model A's trunk sees the same glimpses
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.decode = o.pose ? rollout::Decode::last_step : rollout::Decode::never;
  ro.memorize = o.pose && o.memorize;
  ro.errors = false;
  const auto work = rollout::EpisodeWork<G>::every_start(n, o.start_stride, true);
  const std::size_t episodes = work.size();
  // Batch c's episodes are computed by the process whose range(batches) holds c, into `stride`
  // values per batch: per episode, each task's prediction then the two pose errors. Floats and
  // doubles round-trip through double exactly, so gathering changes no score.
  Communicator* comm = o.communicator;
  std::size_t batches = 0;
  work.for_each_batch(o.batch_size, [&](const rollout::WorkBatch&) { ++batches; });
  const std::size_t per = tasks.size() + (o.pose ? 2 : 0), stride = o.batch_size * per;
  PieceBuffer<double> buffer(comm, batches, stride);
  nn::Tensor<S> out, targets, absolute;
  std::size_t index = 0;
  work.for_each_batch(o.batch_size, [&](const rollout::WorkBatch& b) {
    const std::size_t c = index++;
    if (!buffer.owns(c)) return;
    const auto batch = preprocess<S>(test.viewgrids.select(b.items), mean);
    Env env(batch);
    env.reset(b.starts);  // every_start: no batch draws its start views
    Rng own_rng = comm ? derived_rng(o.seed, c) : Rng(0);
    ep.run(agent, env, policy, comm ? own_rng : rng, ro);
    double* values = buffer.piece(c);
    for (std::size_t j = 0; task && j < tasks.size(); ++j) {
      task->outputs(tasks[j], T, ep.state(T - 1), out);
      const auto p = task_predictions(task->tasks()[tasks[j]], out);
      for (std::size_t r = 0; r < p.size(); ++r) values[r * per + j] = static_cast<double>(p[r]);
    }
    if (o.pose) {
      const auto& rec = ep.steps.back().prediction;  // seen views pasted in when memorize
      targets.resize(static_cast<Eigen::Index>(env.size()), G::grid_size);
      env.targets(targets.data());
      // While the elevation is unknown the agent's frame is rolled cyclically in elevation and
      // elevation errors are not cyclic: match in absolute coordinates then.
      const bool unroll = !env.known_elevation();
      if (unroll) {
        absolute.resize(static_cast<Eigen::Index>(env.size()), G::grid_size);
        for (std::size_t r = 0; r < env.size(); ++r) {
          const auto row = static_cast<Eigen::Index>(r);
          env.to_absolute(r, rec.row(row).data(), absolute.row(row).data());
          const auto truth = env.viewgrids().grid(r);
          std::copy(truth.data(), truth.data() + G::grid_size, targets.row(row).data());
        }
      }
      const nn::Tensor<S>& matched = unroll ? absolute : rec;
      for (Eigen::Index r = 0; r < targets.rows(); ++r) {
        const PoseError e = mean_pose_error<G>(matched.row(r).data(), targets.row(r).data());
        double* at = values + static_cast<std::size_t>(r) * per + tasks.size();
        at[0] = e.azimuth_deg;
        at[1] = e.elevation_deg;
      }
    }
    if (o.progress) o.progress(b.first + b.items.size(), episodes);
  });
  const std::vector<double> all = std::move(buffer).gather();
  // Every process rebuilds the episodes' lists in episode order (a short batch's padding is
  // never read), so every process throws alike on a non-finite pose error.
  std::vector<std::vector<float>> predicted(tasks.size()), truth(tasks.size());
  std::vector<std::size_t> task_items, pose_items;  // each episode's viewgrid
  std::vector<double> pose_azimuth, pose_elevation;
  index = 0;
  work.for_each_batch(o.batch_size, [&](const rollout::WorkBatch& b) {
    const double* values = all.data() + index++ * stride;
    for (std::size_t r = 0; r < b.items.size(); ++r, values += per) {
      for (std::size_t j = 0; task && j < tasks.size(); ++j) {
        predicted[j].push_back(static_cast<float>(values[j]));
        truth[j].push_back(test.label(task->tasks()[tasks[j]].label)[b.items[r]]);
      }
      if (task) task_items.push_back(b.items[r]);
      if (o.pose) {
        const double az = values[tasks.size()], el = values[tasks.size() + 1];
        if (!std::isfinite(az) || !std::isfinite(el))
          throw std::runtime_error("evaluate_transfer: a non-finite pose error");
        pose_azimuth.push_back(az);
        pose_elevation.push_back(el);
        pose_items.push_back(b.items[r]);
      }
    }
  });
  TransferScores r;
  r.episodes = episodes;
  for (std::size_t j = 0; task && j < tasks.size(); ++j) {
    const TaskSpec& spec = task->tasks()[tasks[j]];
    r.scores[spec.name] = task_score(spec, predicted[j], truth[j]);
    r.scores[spec.name + "_sem"] =
        jackknife_standard_error(task_items, [&](const std::vector<std::size_t>& keep) {
          std::vector<float> p, g;
          for (std::size_t k : keep) {
            p.push_back(predicted[j][k]);
            g.push_back(truth[j][k]);
          }
          return task_score(spec, p, g);
        });
  }
  const auto mean_of = [](const std::vector<double>& x) {
    return [&x](const std::vector<std::size_t>& keep) {
      double sum = 0;
      for (std::size_t k : keep) sum += x[k];
      return sum / static_cast<double>(keep.size());
    };
  };
  if (o.pose)
    for (const auto& [name, x] :
         {std::pair{"pose_azimuth", &pose_azimuth}, std::pair{"pose_elevation", &pose_elevation}}) {
      std::vector<std::size_t> all(x->size());
      for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
      r.scores[name] = mean_of(*x)(all);
      r.scores[std::string(name) + "_sem"] = jackknife_standard_error(pose_items, mean_of(*x));
    }
  return r;
}

}  // namespace lookaround::transfer
