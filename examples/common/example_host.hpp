// What a host that runs an example program's body as a library (the Python module's
// run_experiment) gets back, and the bodies' entry points (examples/<name>/body.cpp).
#pragma once

#include <filesystem>
#include <utility>
#include <vector>

#include <lookaround/evaluation/results.hpp>

namespace lookaround::examples {

/// Each run's folder and results; with a host, errors are thrown to it instead of printed (bad
/// flags as std::invalid_argument; --help prints and makes no runs).
struct ExampleHost {
  std::vector<std::pair<std::filesystem::path, evaluation::Results>> runs;
};

/// The lookaround_sun360 and lookaround_modelnet programs' bodies (argv[0] is the program name).
int sun360_program(int argc, char** argv, ExampleHost* host = nullptr);
int modelnet_program(int argc, char** argv, ExampleHost* host = nullptr);

}  // namespace lookaround::examples
