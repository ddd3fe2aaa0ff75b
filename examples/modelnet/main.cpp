// lookaround_modelnet: the paper's main experiment on objects (modelnet geometry, 6 x 10
// grayscale views of 32 x 32): train on one group of categories, test on held-out categories.
// Its body (body.cpp) is a library the Python module's run_experiment shares.
#include "../common/example_host.hpp"

int main(int argc, char** argv) {
  return lookaround::examples::modelnet_program(argc, argv);
}
