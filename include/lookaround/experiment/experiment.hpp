// Experiment: the paper's protocol over any geometry. Its methods are a table (methods.hpp),
// declared once in the constructor: the one-view model, rnd-actions (whose random-motion
// warm-up is every learned method's branch point), the heuristic baselines, lookaround and its
// variants. run() trains them in table order, evaluates every row on the test split from every
// start view, runs the transfer tasks on every row, and writes the run folder (tables, JSON,
// CSV, plots, pictures, checkpoints); a run folder resumes stage by stage.
#pragma once

#include <cstdio>
#include <deque>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/experiment/evaluation_stage.hpp"
#include "lookaround/experiment/gan_stage.hpp"
#include "lookaround/experiment/stages.hpp"
#include "lookaround/experiment/stopping_stage.hpp"
#include "lookaround/experiment/transfer_stage.hpp"
#include "lookaround/sidekicks/one_view_cache.hpp"
#include "lookaround/sidekicks/sidekick_pictures.hpp"

namespace lookaround::experiment {

/// The paper's whole protocol on one geometry and one completion model M: train every method,
/// evaluate, transfer, write the run folder.
template <ViewgridGeometry G, ActionSpaceType A = paper_actions,
          class M = model::LookAroundModel<G, A, float>>
class Experiment : public Stages<G, A, M> {
  using Base = Stages<G, A, M>;
  using Base::s_;

 public:
  using Model = typename Base::Model;
  using Row = Method<Model, Dataset<G>>;

  explicit Experiment(ExperimentSettings s)
      : Base(std::move(s)), rnd_(s_.model), lookaround_(s_.model) {}

  /// Every stage in order, then the evaluation (results.*) and, when settings.transfer.run, the
  /// transfer stage on `transfer_data()` (unset: `data`, whose test split then needs labels).
  evaluation::Results run(const Dataset<G>& data, const ViewgridBatch<G, std::uint8_t>& test,
                          const std::function<Dataset<G>()>& transfer_data = {}) {
    mean_ = data.mean();  // peek-saliency scores views against it
    declare_methods();
    this->start_record();
    for (Row& m : methods_)
      if (m.train) m.train(data);
    this->write_convergence();
    evaluation::Results r;
    this->seconds_["evaluation"] = timed([&] { r = evaluate_methods(*this, test, mean_); });
    if (s_.stopping.run)  // after the fixed-T evaluation, whose errors it is set beside
      this->seconds_["stopping"] = timed([&] { run_stopping_stage(*this, data, test, mean_, r); });
    if (s_.sidekicks && this->comm_->root()) {
      std::printf("\nepochs to reach lookaround's final validation error (of %d):",
                  this->learned_epochs());
      for (const std::string& m : {spl_reward, spl_demo, rnd_rewards}) {
        if (!find(m)) continue;
        const int e = this->epochs_to_lookaround(m);
        std::printf(" %s %s", m.c_str(), e > 0 ? std::to_string(e).c_str() : "never");
      }
      std::printf("\n");
    }
    if (s_.transfer.run)
      this->seconds_["transfer"] = timed([&] {
        std::optional<Dataset<G>> made;
        if (transfer_data) made = transfer_data();
        run_transfer(*this, made ? *made : data, mean_, s_.transfer);
      });
    // Last, on its own generators: nothing above depends on whether it runs.
    if (s_.gan.run)
      this->seconds_["gan refinement"] =
          timed([&] { run_gan_refinement(*this, data, test, mean_); });
    this->end_record();
    return r;
  }

  /// The rows of the last run(), in table order (the evaluation's and the transfer table's).
  const std::vector<Row>& methods() const { return methods_; }
  /// A row by name, null when this run has no such row.
  const Row* find(const std::string& name) const {
    for (const Row& m : methods_)
      if (m.name == name) return &m;
    return nullptr;
  }
  /// The model a row is evaluated with, null when this run has no such row.
  Model* model(const std::string& name) const {
    const Row* m = find(name);
    return m ? m->model : nullptr;
  }

  Model& rnd_actions() { return rnd_; }
  Model& lookaround() { return lookaround_; }
  /// The model a heuristic baseline (by its row's name) is evaluated with: its own, or
  /// rnd-actions'.
  Model& baseline(const std::string& name) {
    Model* m = model(name);
    return m ? *m : rnd_;
  }
  /// asymm-ac's model, null unless settings.asymmetric_critic.
  Model* asymmetric_model() const { return model(asymm_ac); }

 private:
  // The table. A new method is one row here: its name, kind, model, policy and training stage.
  void declare_methods() {
    methods_.clear();
    own_.clear();
    policies::LearnedPolicy learned;
    learned.greedy = s_.greedy;
    const auto add = [&](std::string name, MethodKind kind, Model& m, MethodPolicy p,
                         std::function<void(const Dataset<G>&)> train) {
      methods_.push_back({std::move(name), kind, &m, std::move(p), 0, true, std::move(train)});
    };
    add("one-view", MethodKind::one_view, this->one_view_, policies::RandomPolicy{},
        [this](const Dataset<G>& d) { this->train_one_view(d); });
    methods_.back().glimpses = 1;
    add("rnd-actions", MethodKind::random, rnd_, policies::RandomPolicy{},
        [this](const Dataset<G>& d) { this->train_rnd_actions(d, rnd_); });
    for (auto& [name, policy] : heuristics<G, M>(mean_)) {
      if (!s_.own_baseline_models) {  // moves its own way on rnd-actions' model
        add(name, MethodKind::heuristic, rnd_, policy, {});
        continue;
      }
      Model& m = own_.emplace_back(s_.model);
      add(name, MethodKind::heuristic, m, policy,
          [this, &m, label = stage_label(name), name = name, policy = policy](const Dataset<G>& d) {
            std::visit([&](auto p) { this->train_fixed(d, name, label, m, p); }, policy);
          });
    }
    add("lookaround", MethodKind::learned, lookaround_, learned, [this](const Dataset<G>& d) {
      this->train_learned(d, "lookaround", lookaround_, training::NoRewardShaping{},
                          training::NoImitation{});
    });
    if (s_.sidekicks) {
      Model& reward = own_.emplace_back(s_.model);
      add(spl_reward, MethodKind::learned, reward, learned, [this, &reward](const Dataset<G>& d) {
        const auto& t = tables(d);
        if (s_.train.progress)
          std::fprintf(stderr, "%s: bonus %g per score-1 view, halved every %d phase-2 epoch(s)\n",
                       spl_reward.c_str(), s_.reward_sidekick.scale,
                       s_.reward_sidekick.decay_every);
        this->train_learned(d, spl_reward, reward,
                            sidekicks::RewardSidekick<G>::from_tables(t, s_.reward_sidekick),
                            training::NoImitation{});
      });
      Model& demo = own_.emplace_back(s_.model);
      add(spl_demo, MethodKind::learned, demo, learned, [this, &demo](const Dataset<G>& d) {
        const auto& t = tables(d);
        const auto schedule = this->demonstration_schedule();
        if (s_.train.progress)
          std::fprintf(stderr, "%s: t_sup %d in its first epoch, one less every %d epoch(s)\n",
                       spl_demo.c_str(), this->demo_start(), schedule.drop_every);
        this->train_learned(d, spl_demo, demo, training::NoRewardShaping{},
                            sidekicks::DemonstrationSidekick<G, A>::from_tables(t, schedule));
      });
    }
    if (s_.asymmetric_critic) {
      model::ModelOptions mo = s_.model;
      mo.critic_full_observation = true;
      Model& m = own_.emplace_back(mo);
      add(asymm_ac, MethodKind::learned, m, learned,
          [this, &m](const Dataset<G>& d) { this->train_asymmetric(d, m); });
    }
    if (s_.sidekicks && s_.rnd_rewards) {
      Model& m = own_.emplace_back(s_.model);
      add(rnd_rewards, MethodKind::learned, m, learned, [this, &m](const Dataset<G>& d) {
        this->train_learned(
            d, rnd_rewards, m,
            sidekicks::RewardSidekick<G>::uniform_from_tables(tables(d), s_.reward_sidekick),
            training::NoImitation{});
      });
    }
  }

  // The sidekicks' one-view tables of the training split (cached in the run folder), made once
  // for the rows that need them, with the paper's Fig. S1 pictures of the first viewgrid.
  const sidekicks::OneViewTables<G>& tables(const Dataset<G>& data) {
    if (tables_) return *tables_;
    const auto& train = data.train.viewgrids;
    sidekicks::OneViewOptions vo;
    vo.progress = s_.train.progress;
    vo.communicator = this->comm_;  // the ranks share the viewgrids; rank 0 alone writes the cache
    this->seconds_["one-view tables"] = timed([&] {
      tables_ = sidekicks::load_or_compute_one_view_tables(this->one_view_, s_.out / s_.name,
                                                           "train", train, data.mean(), vo);
    });
    const auto scores = sidekicks::view_scores(tables_->grid_errors(0, true));
    const auto kept =
        sidekicks::suppress_non_maxima(scores, G::elevations, G::azimuths,
                                       s_.reward_sidekick.neighbourhood, s_.reward_sidekick.keep);
    if (this->comm_->root()) {
      write_png(s_.out / "sidekick_reward_map.png",
                sidekicks::reward_figure<G>(train, 0, scores, kept));
      write_png(s_.out / "sidekick_coverage.png", sidekicks::coverage_figure<G>(tables_->coverage(
                                                      0, s_.demonstration.normalization)));
    }
    return *tables_;
  }

  Model rnd_, lookaround_;
  std::deque<Model> own_;  ///< the other rows' own models (stable addresses for the table)
  std::array<double, G::channels> mean_{};
  std::vector<Row> methods_;
  std::optional<sidekicks::OneViewTables<G>> tables_;
};

}  // namespace lookaround::experiment
