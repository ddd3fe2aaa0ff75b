// lookaround_recipe: the sun360 example's experiment on procedural scenes at 16 x 16 views
// (sun360_16), about four times cheaper, so training recipes can be compared over several seeds.
// Takes every flag of lookaround_sun360.
#include <lookaround/scenes/scene_dataset.hpp>

#include "../../examples/common/run_example.hpp"

using namespace lookaround;

int main(int argc, char** argv) {
  const examples::ExampleSizes full{1024, 64, 64, 10, 5, 5, 32};
  const examples::ExampleSizes quick{64, 16, 8, 1, 1, 1, 16};
  return examples::run_example<sun360_16>(
      argc, argv, "recipe",
      "The sun360 experiment at 16 x 16 views (sun360_16 geometry) on procedural scenes, for\n"
      "comparing training recipes quickly.",
      full, quick, examples::ExperimentSettings{},
      [](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed) {
        SceneDatasetOptions so;
        so.train = train;
        so.val = val;
        so.test = test;
        so.seed = seed;
        examples::ExampleData<sun360_16> d;
        d.train = make_scene_dataset<sun360_16>(so);
        d.test = d.train.test.viewgrids;
        d.test_description = "procedural scenes at 16 x 16";
        return d;
      });
}
