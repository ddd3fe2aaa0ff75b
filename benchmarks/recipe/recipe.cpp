// lookaround_recipe: the sun360 example's experiment on procedural scenes at 16 x 16 views
// (sun360_16), about four times cheaper, so training recipes can be compared over several seeds.
// Takes every flag of lookaround_sun360.
#include "../../examples/common/scene_data.hpp"

using namespace lookaround;

int main(int argc, char** argv) {
  const examples::ExampleSizes full{1024, 64, 64, 10, 5, 5, 32};
  const examples::ExampleSizes quick{64, 16, 8, 1, 1, 1, 16};
  return examples::run_example<sun360_16>(
      argc, argv, "recipe",
      "The sun360 experiment at 16 x 16 views (sun360_16 geometry) on procedural scenes, for\n"
      "comparing training recipes quickly.",
      full, quick, examples::ExperimentSettings{},
      examples::procedural_scenes<sun360_16>("procedural scenes at 16 x 16"),
      examples::scene_flags);
}
