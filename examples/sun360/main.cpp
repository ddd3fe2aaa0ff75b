// lookaround_sun360: the paper's main experiment on 360-degree scenes (sun360 geometry, 4 x 8
// views of 3 x 32 x 32, 60-degree camera) with procedural scenes or a dataset file.
// Its body (body.cpp) is a library the Python module's run_experiment shares.
#include "../common/example_host.hpp"

int main(int argc, char** argv) {
  return lookaround::examples::sun360_program(argc, argv);
}
