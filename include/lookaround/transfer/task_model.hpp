// TaskModel (the paper's model A): task heads on a look-around trunk's aggregated state, trained
// on the glimpses of random motions. One head per task and per glimpse count t = 1..T, so the
// same model A scores a one-glimpse agent and a T-glimpse one.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/shuffle.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/optim/adam.hpp"
#include "lookaround/policies/random_policy.hpp"
#include "lookaround/rollout/rollout.hpp"
#include "lookaround/transfer/task_head.hpp"
#include "lookaround/transfer/task_loss.hpp"

namespace lookaround::transfer {

/// The trunk's states after each glimpse of random-motion episodes over a split.
template <class S>
struct CollectedStates {
  std::vector<nn::Tensor<S>> h;    ///< per glimpse t: (episodes, hidden)
  std::vector<std::size_t> items;  ///< the split item of each episode
};

/// Runs `episodes_per_item` random-motion episodes (random start views) from every item of
/// `split` through `trunk` in evaluation mode and keeps h after every glimpse.
template <model::CompletionModel M, ViewgridGeometry G = typename M::geometry,
          ActionSpaceType A = typename M::actions, class S = typename M::Scalar>
CollectedStates<S> collect_states(M& trunk, const DatasetSplit<G>& split,
                                  const std::array<double, G::channels>& mean, int T,
                                  std::size_t episodes_per_item, std::uint64_t seed,
                                  std::size_t batch_size = 64) {
  if (episodes_per_item < 1 || batch_size < 1)
    throw std::invalid_argument("collect_states: episodes_per_item and batch_size must be >= 1");
  using Env = LookAroundEnv<G, A, S>;
  trunk.set_training(false);
  Rng rng(seed);
  policies::RandomPolicy random;
  rollout::Rollout<G, A, S, M> ep;
  rollout::RolloutOptions ro;
  ro.glimpses = T;
  ro.decode = rollout::Decode::never;
  ro.errors = false;
  CollectedStates<S> out;
  const std::size_t n = split.size() * episodes_per_item;
  out.h.assign(static_cast<std::size_t>(T), nn::Tensor<S>(static_cast<Eigen::Index>(n), M::hidden));
  for (std::size_t lo = 0; lo < n; lo += batch_size) {
    const std::size_t hi = std::min(n, lo + batch_size);
    std::vector<std::size_t> items;
    for (std::size_t k = lo; k < hi; ++k) items.push_back(k % split.size());
    const auto batch = preprocess<S>(split.viewgrids.select(items), mean);
    Env env(batch);
    env.reset(rng);
    ep.run(trunk, env, random, rng, ro);
    for (int t = 0; t < T; ++t)
      out.h[static_cast<std::size_t>(t)].middleRows(
          static_cast<Eigen::Index>(lo), static_cast<Eigen::Index>(hi - lo)) = ep.state(t);
    out.items.insert(out.items.end(), items.begin(), items.end());
  }
  return out;
}

/// How model A's task heads are trained.
struct HeadTrainingOptions {
  int episode_length = 4;             ///< T: heads for 1..T glimpses
  std::size_t episodes_per_item = 2;  ///< random-motion episodes per training viewgrid
  int hidden = 128;
  int epochs = 40;
  int batch_size = 64;
  double lr = 1e-3;
  double weight_decay = 1e-4;
  std::uint64_t seed = 1;
};

/// The paper's model A: task heads on a look-around trunk.
template <ViewgridGeometry G, ActionSpaceType A = paper_actions, class S = float,
          class M = model::LookAroundModel<G, A, S>>
class TaskModel {
 public:
  static_assert(model::CompletionModel<M>,
                "TaskModel: M must satisfy lookaround::model::CompletionModel");
  static_assert(!model::CompletionModel<M> || model::CompletionModelOf<M, G, A, S>,
                "TaskModel: the trunk's geometry, actions and Scalar must be the task model's");
  using Model = M;
  using Tensor = nn::Tensor<S>;

  /// `trunk` (not owned, must outlive this) is the random-motion model whose state the heads
  /// read: the paper's rnd-actions model.
  TaskModel(Model& trunk, std::vector<TaskSpec> tasks) : trunk_(&trunk), tasks_(std::move(tasks)) {
    if (tasks_.empty()) throw std::invalid_argument("TaskModel: no tasks");
  }

  Model& trunk() { return *trunk_; }
  const std::vector<TaskSpec>& tasks() const { return tasks_; }
  int episode_length() const { return static_cast<int>(heads_.empty() ? 0 : heads_[0].size()); }
  std::size_t task_index(const std::string& name) const {
    for (std::size_t k = 0; k < tasks_.size(); ++k)
      if (tasks_[k].name == name) return k;
    throw std::out_of_range("TaskModel: no task named '" + name + "'");
  }
  /// The head of task k for states after `glimpses` glimpses (1..T).
  TaskHead<S>& head(std::size_t k, int glimpses) {
    if (k >= heads_.size() || glimpses < 1 || glimpses > episode_length())
      throw std::out_of_range("TaskModel: no head for task " + std::to_string(k) + " after " +
                              std::to_string(glimpses) + " glimpses (trained for 1.." +
                              std::to_string(episode_length()) + ")");
    return heads_[k][static_cast<std::size_t>(glimpses - 1)];
  }
  /// Validation loss of every head after fit(), [task][t - 1] (training loss without a val split).
  const std::vector<std::vector<double>>& fit_losses() const { return losses_; }

  /// Trains every head on states of random-motion episodes over `train` (the trunk is frozen:
  /// its state already aggregates the glimpses, and the CPU budget goes to the evaluation). With a
  /// non-empty `val`, each head keeps the epoch of lowest validation loss.
  void fit(const DatasetSplit<G>& train, const DatasetSplit<G>& val,
           const std::array<double, G::channels>& mean, const HeadTrainingOptions& o) {
    if (train.size() == 0) throw std::invalid_argument("TaskModel::fit: no training viewgrids");
    for (const auto& task : tasks_) {
      check_targets(task, train.label(task.label));
      if (val.size()) check_targets(task, val.label(task.label));
    }
    const auto tr =
        collect_states(*trunk_, train, mean, o.episode_length, o.episodes_per_item, o.seed);
    CollectedStates<S> va;
    if (val.size()) va = collect_states(*trunk_, val, mean, o.episode_length, 1, o.seed + 1);
    heads_.assign(tasks_.size(), {});
    losses_.assign(tasks_.size(), {});
    Rng rng(o.seed ^ 0x7461736bULL);
    for (std::size_t k = 0; k < tasks_.size(); ++k) {
      const TaskSpec& task = tasks_[k];
      const auto train_y = gather(train.label(task.label), tr.items);
      const auto val_y = val.size() ? gather(val.label(task.label), va.items) : train_y;
      for (int t = 0; t < o.episode_length; ++t) {
        TaskHead<S> h(Model::hidden, o.hidden, task.outputs(),
                      task.name + "_t" + std::to_string(t + 1));
        h.reset_parameters(nn::Init::pytorch, rng);
        const auto& vx =
            val.size() ? va.h[static_cast<std::size_t>(t)] : tr.h[static_cast<std::size_t>(t)];
        losses_[k].push_back(
            fit_head(h, task, tr.h[static_cast<std::size_t>(t)], train_y, vx, val_y, o, rng));
        heads_[k].push_back(std::move(h));
      }
    }
  }

  /// Task k's outputs (logits or the regressed value) from states after `glimpses` glimpses.
  void outputs(std::size_t k, int glimpses, const Tensor& h, Tensor& y) {
    head(k, glimpses).forward(h, y);
  }

 private:
  static std::vector<float> gather(const std::vector<float>& labels,
                                   const std::vector<std::size_t>& items) {
    std::vector<float> out;
    out.reserve(items.size());
    for (std::size_t i : items) out.push_back(labels.at(i));
    return out;
  }
  static double mean_loss(TaskHead<S>& h, const TaskSpec& task, const Tensor& x,
                          const std::vector<float>& y) {
    Tensor out;
    h.forward(x, out);
    return static_cast<double>(task_loss(task, out, y).mean());
  }
  // Adam on minibatches of (state, target); the parameters of the best epoch are kept.
  static double fit_head(TaskHead<S>& h, const TaskSpec& task, const Tensor& x,
                         const std::vector<float>& y, const Tensor& vx,
                         const std::vector<float>& vy, const HeadTrainingOptions& o, Rng& rng) {
    optim::Adam<S> adam(h.parameters(), o.lr, 0.9, 0.999, 1e-8, o.weight_decay);
    std::vector<std::size_t> order(static_cast<std::size_t>(x.rows()));
    std::iota(order.begin(), order.end(), std::size_t{0});
    typename TaskHead<S>::Cache cache;
    Tensor xb, out, d;
    std::vector<float> yb;
    double best = std::numeric_limits<double>::infinity();
    std::vector<Tensor> best_values;
    const auto bs = static_cast<std::size_t>(std::max(1, o.batch_size));
    for (int epoch = 0; epoch < o.epochs; ++epoch) {
      shuffle(order, rng);
      for (std::size_t lo = 0; lo < order.size(); lo += bs) {
        const std::size_t hi = std::min(order.size(), lo + bs);
        xb.resize(static_cast<Eigen::Index>(hi - lo), x.cols());
        yb.clear();
        for (std::size_t r = lo; r < hi; ++r) {
          xb.row(static_cast<Eigen::Index>(r - lo)) = x.row(static_cast<Eigen::Index>(order[r]));
          yb.push_back(y[order[r]]);
        }
        adam.zero_grad();
        h.forward(xb, out, cache);
        task_loss(task, out, yb, &d);
        h.backward(d, nullptr, cache);
        adam.step();
      }
      const double v = mean_loss(h, task, vx, vy);
      if (v < best) {
        best = v;
        best_values.clear();
        for (auto* p : h.parameters()) best_values.push_back(p->value);
      }
    }
    if (!best_values.empty()) {
      auto params = h.parameters();
      for (std::size_t k = 0; k < params.size(); ++k) params[k]->value = best_values[k];
    }
    return best;
  }

  Model* trunk_;
  std::vector<TaskSpec> tasks_;
  std::vector<std::vector<TaskHead<S>>> heads_;
  std::vector<std::vector<double>> losses_;
};

}  // namespace lookaround::transfer
