// lookaround_recipe: the sun360 example's experiment on procedural scenes at 16 x 16 views
// (sun360_16), about four times cheaper, so training recipes can be compared over several seeds.
// Takes every flag of lookaround_sun360.
#include "../../examples/common/scene_data.hpp"

using namespace lookaround;

int main(int argc, char** argv) {
  // The scenes recipe of lookaround_sun360 at its own sizes: 64 test scenes, 5 epochs.
  experiment::Recipe recipe = experiment::scenes();
  recipe.full = experiment::example_sizes(64, 5);
  return examples::run_example<sun360_16>(
      argc, argv, "recipe",
      "The sun360 experiment at 16 x 16 views (sun360_16 geometry) on procedural scenes, for\n"
      "comparing training recipes quickly.",
      recipe, examples::procedural_scenes<sun360_16>("procedural scenes at 16 x 16"),
      examples::scene_flags);
}
