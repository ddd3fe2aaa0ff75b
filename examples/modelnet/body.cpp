// lookaround_modelnet: the paper's main experiment on objects (modelnet geometry, 6 x 10
// grayscale views of 32 x 32): train on one group of categories, test on held-out categories.
#include <lookaround/objects/object_dataset.hpp>

#include "../common/run_example.hpp"

namespace lookaround::examples {

int modelnet_program(int argc, char** argv, ExampleHost* host) {
  // The recipe and its reasons: experiment::objects() (experiment/recipes.hpp).
  return run_example<modelnet>(
      argc, argv, "modelnet",
      "Trains one-view, rnd-actions, lookaround and lookaround+spl on procedural objects of\n"
      "the training categories, evaluates every baseline on objects of held-out categories\n"
      "from every start view (the paper's ModelNet protocol), then the transfer tasks.\n"
      "Without --data it uses procedural objects.",
      experiment::objects(),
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
