// Several whole runs of one experiment: over seeds (run_seeds: folders seed_<n>, then seeds.md and
// seeds.json) and over budgets T (run_budgets, Fig. S4: folders T<k>, then budgets.md/json/png).
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/core/communicator.hpp"
#include "lookaround/evaluation/error_plot.hpp"
#include "lookaround/evaluation/multi_run.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/experiment/settings.hpp"

namespace lookaround::experiment {

/// One whole run with these settings (its data, its stages, its tables), e.g. a program's
/// Experiment<G>(s).run(...). It decides everything but the fields the loops set.
using RunOne = std::function<evaluation::Results(ExperimentSettings)>;

/// Where the loops' summaries go. Under MPI every rank makes every run (the runs' collectives
/// need them all), but rank 0 alone writes the summary files and prints, as it alone writes run
/// folders: the communicator says which rank this is, so this header needs no MPI.
struct MultiRunOutput {
  const Communicator* communicator = &local_communicator();
  std::ostream* print = nullptr;  ///< the closing summary's text (nullptr: none)
};

namespace detail {
// prefix + n, appended rather than `prefix + std::to_string(n)`: GCC 12 inlined that operator+
// here and warned (-Wrestrict, a false positive) of an overlapping memcpy.
template <class Integer>
std::string numbered_folder(const char* prefix, Integer n) {
  std::string name = prefix;
  name += std::to_string(n);
  return name;
}
}  // namespace detail

/// The settings of run k (0-based) of run_seeds: seed base.train.seed + k, in the folder
/// base.out / seed_\<that seed\>, so a folder's name is the seed it was trained with.
inline ExperimentSettings seed_settings(const ExperimentSettings& base, int k) {
  ExperimentSettings one = base;
  one.train.seed = base.train.seed + static_cast<std::uint64_t>(k);
  one.out = base.out / detail::numbered_folder("seed_", one.train.seed);
  return one;
}

/// `count` whole runs with consecutive seeds (seed_settings), one after the other, then each
/// method's mean and spread over them: seeds.md and seeds.json in base.out
/// (evaluation::write_seed_summary), and printed to output.print. Returns every run's seed and
/// table in run order (on every rank).
inline evaluation::SeedRuns run_seeds(const ExperimentSettings& base, int count,
                                      const RunOne& run_one, const MultiRunOutput& output = {}) {
  if (count < 1)
    throw std::invalid_argument("run_seeds: the run count must be at least 1, got " +
                                std::to_string(count));
  evaluation::SeedRuns runs;
  for (int k = 0; k < count; ++k) {
    ExperimentSettings one = seed_settings(base, k);
    const std::uint64_t seed = one.train.seed;
    runs.emplace_back(seed, run_one(std::move(one)));
  }
  if (!output.communicator->root()) return runs;
  evaluation::write_seed_summary(base.out, runs);
  if (output.print) {
    *output.print << "\nover " << count << " seeds (" << base.out.string() << "/seeds.md):\n";
    evaluation::print_seed_summary(*output.print, runs);
  }
  return runs;
}

/// The settings of the run with budget T among `budgets` (run_budgets): T glimpses in training,
/// every run tested on the longest budget's glimpses (at least base.eval_glimpses) so the curves
/// compare, in the folder base.out / T\<T\>; every run but the first loads the first one's
/// one-view stage (one_view_from), which does not depend on T.
inline ExperimentSettings budget_settings(const ExperimentSettings& base,
                                          const std::vector<int>& budgets, std::size_t k) {
  if (budgets.empty()) throw std::invalid_argument("budget_settings: no budgets");
  const int longest = *std::max_element(budgets.begin(), budgets.end());
  const int T = budgets.at(k);
  ExperimentSettings one = base;
  one.train.episode_length = T;
  one.eval_glimpses = std::max(base.eval_glimpses, longest);
  one.out = base.out / detail::numbered_folder("T", T);
  if (k > 0) one.one_view_from = base.out / detail::numbered_folder("T", budgets.front());
  return one;
}

/// Fig. S4: one whole run per budget T, in the given order (budget_settings), then one table of
/// the methods' errors after each glimpse per trained T (evaluation::budget_results of
/// rnd-actions and lookaround): budgets.md, budgets.json and budgets.png in base.out, and
/// printed to output.print. Returns every run's T and table in run order (on every rank).
inline std::vector<std::pair<int, evaluation::Results>> run_budgets(
    const ExperimentSettings& base, const std::vector<int>& budgets, const RunOne& run_one,
    const MultiRunOutput& output = {}) {
  if (budgets.empty()) throw std::invalid_argument("run_budgets: no budgets");
  std::vector<std::pair<int, evaluation::Results>> runs;
  for (std::size_t k = 0; k < budgets.size(); ++k)
    runs.emplace_back(budgets[k], run_one(budget_settings(base, budgets, k)));
  if (!output.communicator->root()) return runs;
  const auto table = evaluation::budget_results(runs, {"rnd-actions", "lookaround"});
  std::filesystem::create_directories(base.out);  // the runs made it, unless run_one writes none
  {
    std::ofstream md(base.out / "budgets.md");
    md << evaluation::markdown_table(table);
    if (!md)
      throw std::runtime_error("run_budgets: cannot write " + (base.out / "budgets.md").string());
  }
  evaluation::write_json(base.out / "budgets.json", table);
  evaluation::write_error_plot(base.out / "budgets.png", table);
  if (output.print) {
    *output.print << "\nerror after each glimpse per trained T (" << base.out.string()
                  << "/budgets.md):\n";
    evaluation::print_table(*output.print, table);
  }
  return runs;
}

}  // namespace lookaround::experiment
