// lookaround_sun360: the paper's main experiment on 360-degree scenes (sun360 geometry, 4 x 8
// views of 3 x 32 x 32, 60-degree camera) with procedural scenes or a dataset file.
#include <lookaround/scenes/scene_dataset.hpp>

#include "../common/run_example.hpp"

using namespace lookaround;

int main(int argc, char** argv) {
  const examples::ExampleSizes full{1024, 64, 128, 10, 5, 5, 32};
  const examples::ExampleSizes quick{64, 16, 8, 1, 1, 1, 16};
  examples::ExperimentSettings defaults;
  return examples::run_example<sun360>(
      argc, argv, "sun360",
      "Trains one-view, rnd-actions and lookaround on 360-degree scenes and evaluates every\n"
      "baseline from every start view (the paper's Table 1 protocol). Without --data it uses\n"
      "the library's procedural scenes.",
      full, quick, defaults,
      [](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed) {
        SceneDatasetOptions so;
        so.train = train;
        so.val = val;
        so.test = test;
        so.seed = seed;
        examples::ExampleData<sun360> d;
        d.train = make_scene_dataset<sun360>(so);
        d.test = d.train.test.viewgrids;
        d.test_description = "procedural scenes";
        return d;
      });
}
