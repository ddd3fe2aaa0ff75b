// lookaround_sun360: the paper's main experiment on 360-degree scenes (sun360 geometry, 4 x 8
// views of 3 x 32 x 32, 60-degree camera) with procedural scenes or a dataset file.
#include "../common/scene_data.hpp"

using namespace lookaround;

int main(int argc, char** argv) {
  // 12 epochs of rnd-actions and of lookaround (was 5): every error falls with training, and
  // the faster kernels pay for it within 23 minutes. rnd-actions trains as long as lookaround,
  // since the heuristics run on its model.
  const examples::ExampleSizes full{1024, 64, 128, 10, 12, 12, 32};
  const examples::ExampleSizes quick{64, 16, 8, 1, 1, 1, 16};
  examples::ExperimentSettings defaults;
  // The pole prior (README): without it the policy spent 55-77 % of glimpses 2-4 on the plain
  // pole rows, with it 24-48 %, and every learned method's error fell (lookaround 8.43 -> 8.09).
  defaults.model.pole_prior = 2;
  return examples::run_example<sun360>(
      argc, argv, "sun360",
      "Trains one-view, rnd-actions, lookaround and lookaround+spl on 360-degree scenes,\n"
      "evaluates every baseline from every start view, then the transfer tasks.\n"
      "Without --data it uses the library's procedural scenes.",
      full, quick, defaults, examples::procedural_scenes<sun360>("procedural scenes"),
      examples::scene_flags);
}
