// lookaround.run_experiment: the lookaround_sun360 / lookaround_modelnet programs' bodies
// (examples/<name>/body.cpp, linked in), each run's folder and results.json text back.
#include <lookaround/evaluation/results.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "../../examples/common/example_host.hpp"

namespace lookaround::python {

std::vector<std::pair<std::string, std::string>> run_example_program(
    const std::string& name, const std::vector<std::string>& args) {
  int (*program)(int, char**, examples::ExampleHost*) = nullptr;
  if (name == "sun360") program = examples::sun360_program;
  if (name == "modelnet") program = examples::modelnet_program;
  if (!program)
    throw std::invalid_argument("run_experiment: no experiment named '" + name +
                                "' (sun360, modelnet)");
  std::vector<std::string> argv_strings{"lookaround_" + name};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  examples::ExampleHost host;
  program(static_cast<int>(argv_strings.size()), argv.data(), &host);
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [folder, results] : host.runs)
    out.emplace_back(folder.string(), evaluation::to_json(results));
  return out;
}

}  // namespace lookaround::python
