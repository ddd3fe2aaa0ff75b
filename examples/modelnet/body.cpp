// lookaround_modelnet: the paper's main experiment on objects (modelnet geometry, 6 x 10
// grayscale views of 32 x 32): train on one group of categories, test on held-out categories.
#include <lookaround/objects/object_dataset.hpp>

#include "../common/run_example.hpp"

namespace lookaround::examples {

int modelnet_program(int argc, char** argv, ExampleHost* host) {
  // 32 epochs of rnd-actions and of lookaround, in bf16 (docs/recipe.md): on objects the policy's
  // lead over the heuristics grows with training (8 epochs: 0 to 6.6 %, 60: 8.8 to 13.1 %), and
  // bf16 DECODE pays for 32 within 30 minutes. rnd-actions trains as long, since the heuristics run
  // on its model.
  const ExampleSizes full{1024, 64, 96, 10, 32, 32, 32};
  const ExampleSizes quick{64, 16, 6, 1, 1, 1, 16};
  ExperimentSettings defaults;
  defaults.model.precision = nn::Precision::bf16;
  // The revisit prior (docs/experiments/revisit-prior.md): without it the policies of seeds 2 and 3
  // spent 6-9 % of glimpses 2-4 on views they had just seen; with 4, lookaround's three-seed
  // mean went 21.01 -> 20.88, 4.8 -> 5.4 % below the best heuristic.
  defaults.model.revisit_prior = 4;
  // A third of the published reward bonus (0.0255: both sidekicks 0.7 above lookaround at 40
  // epochs, seed 1), halved every 16 epochs, and the published t_sup = T - 1 dropping by one
  // every 5 (docs/experiments/sidekick-schedules.md, three seeds each): halved
  // every 4 / 8 / 16 / 32 epochs the reward sidekick ended at 21.04 / 20.98 / 20.76 / 20.82
  // against lookaround's 20.88; t_sup = 2 lost 3 of 9 transfer columns, t_sup = 3 none.
  defaults.reward_sidekick.scale = 0.0085;
  defaults.reward_sidekick.decay_every = 16;
  defaults.demo_start = -1;  // T - 1, which follows --glimpses
  defaults.demo_drop_every = 5;
  // The paper's reward sidekick on ModelNet keeps 6 views and suppresses a radius of 2 (SUN360:
  // 4 and 1, the defaults).
  defaults.reward_sidekick.keep = 6;
  defaults.reward_sidekick.neighbourhood = 2;
  // Objects keep the published phase-2 rates (scenes: 3e-4 and 3e-3). Measured (seed 1, whole
  // runs): at scenes' rates rnd-actions went 23.92 -> 23.65 but lookaround 22.32 -> 22.81, 3.6 %
  // below rnd-actions instead of 6.7 %; objects have no pole row for random motion to learn.
  defaults.train.lr = 1e-4;
  defaults.train.policy_lr = 1e-3;
  return run_example<modelnet>(
      argc, argv, "modelnet",
      "Trains one-view, rnd-actions, lookaround and lookaround+spl on procedural objects of\n"
      "the training categories, evaluates every baseline on objects of held-out categories\n"
      "from every start view (the paper's ModelNet protocol), then the transfer tasks.\n"
      "Without --data it uses procedural objects.",
      full, quick, defaults,
      [](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed,
         const adapters::ExperimentFlags& flags) {
        ObjectDatasetOptions seen;
        seen.train = train;
        seen.val = val;
        seen.test = 0;
        seen.seed = seed;
        ObjectDatasetOptions unseen;
        unseen.train = 0;
        unseen.val = 0;
        unseen.test = test;
        unseen.seed = seed + 1000;
        ExampleData<modelnet> d;
        d.train = make_object_dataset<modelnet>(ObjectGroup::training, seen);
        d.test = make_object_dataset<modelnet>(ObjectGroup::heldout, unseen).test.viewgrids;
        d.test_description = "objects of held-out categories";
        // Transfer: the held-out group again with the test's seed (its first `test` objects are
        // the evaluation's, now with their labels; each object is drawn from its own index) and
        // training objects for model A from the group's own train stream. More test objects than
        // the evaluation's 96: a recognition column over 96 objects moves 2-3 points by chance,
        // as much as the gaps between methods (docs/experiments/transfer-sizes.md).
        // Both read now (0: not given), so a bad value stops the run at once.
        const auto read = [&flags](const char* name) -> std::size_t {
          if (!flags.given(name)) return 0;
          return static_cast<std::size_t>(
              adapters::flag_values::integer_in(name, flags.value(name), 1, 100000));
        };
        const std::size_t test_objects = read("transfer-test"),
                          head_objects = read("transfer-train");
        d.transfer = [seed, test, test_objects, head_objects](bool quick) {
          ObjectDatasetOptions o;
          o.train = head_objects > 0 ? head_objects : quick ? 48 : 384;
          o.val = quick ? 0 : 64;
          o.test = test_objects > 0 ? test_objects
                   : quick          ? test
                                    : std::max<std::size_t>(test, 384);
          o.seed = seed + 1000;
          return make_object_dataset<modelnet>(ObjectGroup::heldout, o);
        };
        return d;
      },
      [](adapters::ExperimentFlags& flags) {
        flags.option("transfer-test", "",
                     "held-out objects the transfer columns test on, the evaluation's test "
                     "objects first (default the larger of 384 and --test; --quick: --test)");
        flags.option("transfer-train", "",
                     "held-out-group training objects model A's heads and the supervised "
                     "policies learn from (default 384, --quick 48)");
      },
      host);
}

}  // namespace lookaround::examples
