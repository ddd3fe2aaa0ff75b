// The recipes a run trains with, as named values: the published one, and the two the example
// programs default to (scenes, objects), each departure from the published recipe a named field
// with its reason and the page in docs/ that measured it.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include "lookaround/experiment/settings.hpp"
#include "lookaround/geometry/geometry.hpp"

namespace lookaround::experiment {

/// How much a run trains and tests on: viewgrids per split, epochs per stage, the batch.
struct RunSizes {
  std::size_t train = 1024, val = 64, test = 128;  ///< viewgrids
  int one_view_epochs = 10, rnd_epochs = 16, lookaround_epochs = 16;
  int batch = 32;
};

/// A run's settings and the sizes of its default and its --quick run.
struct Recipe {
  std::string name;  ///< "published", "scenes", "objects"
  ExperimentSettings settings;
  RunSizes full, quick;
};

/// The sizes both datasets' runs share; the paper's budget (1,000 epochs of 6,174 viewgrids)
/// takes 13-20 hours here, so every recipe trains a few epochs of 1,024 viewgrids.
inline RunSizes example_sizes(std::size_t test, int epochs) {
  return {.train = 1024,
          .val = 64,
          .test = test,
          .one_view_epochs = 10,
          .rnd_epochs = epochs,
          .lookaround_epochs = epochs,
          .batch = 32};
}
/// A run of a few minutes that goes through every stage (--quick).
inline RunSizes quick_sizes(std::size_t test) {
  return {.train = 64,
          .val = 16,
          .test = test,
          .one_view_epochs = 1,
          .rnd_epochs = 1,
          .lookaround_epochs = 1,
          .batch = 16};
}

/// A recipe named `name` at ExperimentSettings' defaults, training `epochs` a learned stage and
/// testing on `test` viewgrids (`quick_test` under --quick).
inline Recipe recipe(std::string name, std::size_t test, int epochs, std::size_t quick_test) {
  Recipe r;
  r.name = std::move(name);
  r.full = example_sizes(test, epochs);
  r.quick = quick_sizes(quick_test);
  return r;
}

/// True for the paper's ModelNet grid (6 x 10), whose published reward sidekick differs.
template <ViewgridGeometry G>
constexpr bool objects_grid = (G::elevations == modelnet::elevations) &&
                              (G::azimuths == modelnet::azimuths);

/// The published recipe (the paper and its code, srama2512/sidekicks): phase 2 at lr 1e-4 for
/// every module, the final error as the reward, one seeded validation start, the LSTM as phase 1
/// left it, entropy bonus 1e-4, the full reward bonus and t_sup = T - 1; on ModelNet the reward
/// sidekick keeps 6 views and suppresses a radius of 2 (SUN360: 4 and 1). Sizes as the example
/// of the same dataset, so `--recipe published` differs from the default in the recipe alone.
template <ViewgridGeometry G>
Recipe published() {
  Recipe r = objects_grid<G> ? recipe("published", 96, 32, 6) : recipe("published", 128, 16, 8);
  r.settings.train = training::TrainOptions{};
  if constexpr (objects_grid<G>) {
    r.settings.reward_sidekick.keep = 6;
    r.settings.reward_sidekick.neighbourhood = 2;
  }
  return r;
}

/// What lookaround_sun360 trains with (docs/recipe.md): ExperimentSettings' phase 2
/// (ExperimentSettings::paper_phase2, each departure explained there) and these.
inline Recipe scenes() {
  // 16 epochs of rnd-actions and of lookaround (docs/experiments/scenes-16-epochs.md). Alone they
  // did not widen lookaround's lead over the best heuristic (three seeds: 9.2 % at 12 epochs,
  // 8.9 % at 16); with the entropy bonus below it is 10.8 %. rnd-actions trains as long as
  // lookaround, since the heuristics run on its model.
  Recipe r = recipe("scenes", 128, 16, 8);
  ExperimentSettings& s = r.settings;
  // The pole prior (docs/experiments/pole-prior.md): without it the policy spent 55-77 % of
  // glimpses 2-4 on the plain pole rows, with it 24-48 %, and every learned method's error fell
  // (lookaround 8.43 -> 8.09).
  s.model.pole_prior = 2;
  // An entropy bonus ten times the published one (docs/experiments/entropy-bonus.md): lookaround
  // alone lower on each of three seeds (mean lead over peek-saliency 8.9 -> 10.8 %).
  s.train.loss.entropy_coeff = 1e-3;
  // Gentler sidekicks than published, as on objects: a third of the reward bonus and
  // demonstrations that lead t_sup = 2 steps (published T - 1 = 3). With the published ones
  // and this bonus both ended above lookaround (seed 1: 7.53 and 7.22 against 7.15).
  s.reward_sidekick.scale = 0.0085;
  s.demo_start = 2;
  return r;
}

/// What lookaround_modelnet trains with (docs/recipe.md): ExperimentSettings' phase 2 and these.
inline Recipe objects() {
  // 32 epochs of rnd-actions and of lookaround, in bf16 (docs/recipe.md): on objects the policy's
  // lead over the heuristics grows with training (8 epochs: 0 to 6.6 %, 60: 8.8 to 13.1 %), and
  // bf16 DECODE pays for 32 within 30 minutes. rnd-actions trains as long, since the heuristics
  // run on its model. 96 test objects; the transfer columns test on more (the example's flags).
  Recipe r = recipe("objects", 96, 32, 6);
  ExperimentSettings& s = r.settings;
  s.model.precision = nn::Precision::bf16;
  // The revisit prior (docs/experiments/revisit-prior.md): without it the policies of seeds 2
  // and 3 spent 6-9 % of glimpses 2-4 on views they had just seen; with 4, lookaround's
  // three-seed mean went 21.01 -> 20.88, 4.8 -> 5.4 % below the best heuristic.
  s.model.revisit_prior = 4;
  // A third of the published reward bonus (0.0255: both sidekicks 0.7 above lookaround at 40
  // epochs, seed 1), halved every 16 epochs, and the published t_sup = T - 1 dropping by one
  // every 5 (docs/experiments/sidekick-schedules.md, three seeds each): halved every 4 / 8 / 16
  // / 32 epochs the reward sidekick ended at 21.04 / 20.98 / 20.76 / 20.82 against lookaround's
  // 20.88; t_sup = 2 lost 3 of 9 transfer columns, t_sup = 3 none.
  s.reward_sidekick.scale = 0.0085;
  s.reward_sidekick.decay_every = 16;
  s.demo_start = -1;  // T - 1, which follows --glimpses
  s.demo_drop_every = 5;
  // The paper's reward sidekick on ModelNet keeps 6 views and suppresses a radius of 2 (SUN360:
  // 4 and 1, the defaults).
  s.reward_sidekick.keep = 6;
  s.reward_sidekick.neighbourhood = 2;
  // Objects keep the published phase-2 rates (scenes: 3e-4 and 3e-3). Measured (seed 1, whole
  // runs): at scenes' rates rnd-actions went 23.92 -> 23.65 but lookaround 22.32 -> 22.81, 3.6 %
  // below rnd-actions instead of 6.7 %; objects have no pole row for random motion to learn.
  s.train.lr = 1e-4;
  s.train.policy_lr = 1e-3;
  return r;
}

}  // namespace lookaround::experiment
