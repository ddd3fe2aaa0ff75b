// lookaround_sun360: the paper's main experiment on 360-degree scenes (sun360 geometry, 4 x 8
// views of 3 x 32 x 32, 60-degree camera) with procedural scenes or a dataset file.
#include "../common/scene_data.hpp"

namespace lookaround::examples {

int sun360_program(int argc, char** argv, ExampleHost* host) {
  return run_example<sun360>(
      argc, argv, "sun360",
      "Trains one-view, rnd-actions, lookaround and lookaround+spl on 360-degree scenes,\n"
      "evaluates every baseline from every start view, then the transfer tasks.\n"
      "Without --data it uses the library's procedural scenes.",
      experiment::scenes(), procedural_scenes<sun360>("procedural scenes"), scene_flags, host);
}

}  // namespace lookaround::examples
