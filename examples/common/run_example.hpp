// The body both example programs share: flags (adapters/cli11.hpp) -> ExperimentSettings ->
// data (procedural or a file) -> experiment::Experiment::run, a closing summary of wall times;
// --seeds and --budgets repeat that run through experiment/multi_run.hpp.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <lookaround/adapters/cli11.hpp>
#include <lookaround/core/communicator.hpp>
#include <lookaround/core/parallel.hpp>
#include <lookaround/data/load_dataset.hpp>
#include <lookaround/experiment/experiment.hpp>
#include <lookaround/experiment/multi_run.hpp>
#include <lookaround/experiment/recipes.hpp>
#include <lookaround/model/masked_completion_model.hpp>
#include <thread>
#include <type_traits>
#include "example_host.hpp"
#ifdef LOOKAROUND_HAVE_SAFETENSORS
#include <lookaround/adapters/model_weights.hpp>
#endif
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif
#ifdef LOOKAROUND_HAVE_MPI
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/experiment/same_job.hpp>
#endif

namespace lookaround::examples {

namespace fs = std::filesystem;
using experiment::ExperimentSettings;

/// What the experiment trains on and tests on.
template <ViewgridGeometry G>
struct ExampleData {
  Dataset<G> train;                     ///< train and val splits are used
  ViewgridBatch<G, std::uint8_t> test;  ///< the test viewgrids
  std::string test_description;
  /// Labelled data of the transfer tasks, made on demand (argument: --quick); unset: `train`.
  std::function<Dataset<G>(bool)> transfer;
};

/// --recipe's value in argv ("default" when absent). Read before the flags are declared, since
/// the recipe gives every other flag its default; parsing checks it again.
inline std::string recipe_flag(int argc, char** argv) {
  std::string v = "default";
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--recipe" && k + 1 < argc)
      v = argv[++k];
    else if (a.rfind("--recipe=", 0) == 0)
      v = a.substr(9);
  }
  return v;
}

/// Makes a run's data from its sizes (train, val, test), its seed and the parsed flags.
template <ViewgridGeometry G>
using MakeData = std::function<ExampleData<G>(std::size_t, std::size_t, std::size_t, std::uint64_t,
                                              const adapters::ExperimentFlags&)>;

/// --threads: 1 to 256 worker threads, 0 for every core (std::thread::hardware_concurrency).
inline int thread_count_flag(const std::string& text) {
  const long n = adapters::flag_values::integer("threads", text);
  if (n < 0 || n > 256)
    throw std::invalid_argument("--threads must lie in 0 (every core) to 256, got " + text);
  return n == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                : static_cast<int>(n);
}

/// `data_flags` (may be empty) declares the data's own flags, which make_data reads.
/// `recipe` is the program's default (--recipe default); --recipe published runs
/// experiment::published<G>() instead.
template <ViewgridGeometry G>
int run_example(int argc, char** argv, const std::string& name, const std::string& summary,
                const experiment::Recipe& recipe, const MakeData<G>& make_data,
                const std::function<void(adapters::ExperimentFlags&)>& data_flags = {},
                ExampleHost* host = nullptr) {
  const std::string program = "lookaround_" + name;
  // Which rank this is: rank 0 alone prints and writes the seeds' and budgets' summaries.
  const Communicator* ranks = &local_communicator();
#ifdef LOOKAROUND_HAVE_MPI
  // Under mpirun -np K every rank runs this; one process without mpirun is a world of one.
  mpi::MpiSession mpi_session(argc, argv);
  mpi::MpiCommunicator world;
  ranks = &world;
#endif
  CLI::App app(summary, program);
  const experiment::Recipe chosen =
      recipe_flag(argc, argv) == "published" ? experiment::published<G>() : recipe;
  const experiment::RunSizes full = chosen.full, quick = chosen.quick;
  ExperimentSettings defaults = chosen.settings;
  // The quick run: few epochs, a small batch, two pictures, the transfer tasks' smoke sizes.
  ExperimentSettings quick_defaults = defaults;
  defaults.name = quick_defaults.name = name;
  defaults.out = quick_defaults.out = "runs/" + name;
  defaults.train.batch_size = full.batch;
  defaults.one_view_epochs = full.one_view_epochs;
  defaults.rnd_epochs = full.rnd_epochs;
  defaults.lookaround_epochs = full.lookaround_epochs;
  quick_defaults.train.batch_size = quick.batch;
  quick_defaults.one_view_epochs = quick.one_view_epochs;
  quick_defaults.rnd_epochs = quick.rnd_epochs;
  quick_defaults.lookaround_epochs = quick.lookaround_epochs;
  quick_defaults.episode_pictures = 2;
  quick_defaults.transfer = experiment::TransferSettings::quick();
  quick_defaults.gan = experiment::GanSettings::quick();
  adapters::ExperimentFlags flags(app, defaults, quick_defaults);
  const auto both = [](auto f, auto q) {
    return " (default " + std::to_string(f) + ", --quick " + std::to_string(q) + ")";
  };
  flags.option("data", "", "dataset file (.lkd native, .h5 HDF5) instead of procedural data");
  flags.option("train", "", "training viewgrids (procedural data)" + both(full.train, quick.train));
  flags.option("test", "", "test viewgrids" + both(full.test, quick.test));
  flags.option("threads", "2", "worker threads, 1 to 256 (0: every core of this machine)");
  flags.option("recipe", "default",
               "default (this program's recipe: " + recipe.name +
                   ", docs/recipe.md) or published (the paper's and its code's: lr 1e-4, the "
                   "final error as reward, entropy bonus 1e-4, the full reward bonus, no priors)");
  if (data_flags) data_flags(flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (host && e.get_exit_code() != 0) throw std::invalid_argument(program + ": " + e.what());
    return app.exit(e);
  }
  try {
    using adapters::flag_values::integer;
    if (flags.value("recipe") != "default" && flags.value("recipe") != "published")
      throw std::invalid_argument("--recipe must be default or published, got '" +
                                  flags.value("recipe") + "'");
    const experiment::RunSizes z = flags.quick() ? quick : full;
    const auto sized = [&](const std::string& flag, std::size_t fallback) {
      return flags.given(flag) ? static_cast<std::size_t>(integer(flag, flags.value(flag)))
                               : fallback;
    };
    ExperimentSettings s = flags.settings();
    // run.json: every flag as read, the command line, and what made the data (compared on
    // --resume with the settings; --threads is not: results do not depend on it).
    s.program.flags = flags.recorded();
    for (int k = 0; k < argc; ++k) s.program.command += (k ? " " : "") + std::string(argv[k]);
    const int seeds = flags.seeds();
    training::check_options<G>(s.train);  // before any data is made
    set_thread_count(thread_count_flag(flags.value("threads")));
#ifdef LOOKAROUND_HAVE_MPI
    if (world.size() > 1 && s.train.micro_batches == 0)
      throw std::invalid_argument("running on " + std::to_string(world.size()) +
                                  " ranks needs --micro-batches (e.g. 4 for a batch of " +
                                  std::to_string(s.train.batch_size) + ")");
    if (!world.root()) s.train.progress = false;
#endif
    const std::size_t train = sized("train", z.train), test = sized("test", z.test);
    s.program.data = {{"file", evaluation::json_string(flags.value("data"))},
                      {"train", std::to_string(train)},
                      {"val", std::to_string(z.val)},
                      {"test", std::to_string(test)}};
    for (const std::string& f : flags.own_flags())
      // --recipe is not data: the settings it chose are recorded (and compared) one by one.
      if (f != "data" && f != "train" && f != "test" && f != "threads" && f != "recipe")
        s.program.data.emplace_back(
            f, flags.value(f).empty() ? "null" : evaluation::json_string(flags.value(f)));
    // One run of the experiment: its data (procedural data follow the seed), stages, tables.
    const auto run_one = [&](ExperimentSettings s) {
      auto& t = s.train;
      // A folder made with other settings stops here, before the data (a file's run checks once
      // it is read, as its test size follows the file).
      if (flags.value("data").empty()) experiment::check_resume(s);
      ExampleData<G> data;
      const double data_seconds = experiment::timed([&] {
        if (flags.value("data").empty()) {
          data = make_data(train, z.val, test, t.seed, flags);
          return;
        }
        const fs::path file = flags.value("data");
#ifdef LOOKAROUND_HAVE_HDF5
        data.train = load_dataset_with_hdf5<G>(file);
#else
        data.train = load_dataset<G>(file);  // refuses .h5, naming the CMake option
#endif
        data.test = data.train.test.viewgrids;
        data.test_description = "the file's test split";
        if (flags.given("test") && test < data.test.size()) s.max_test_items = test;
      });
      if (data.train.train.size() < static_cast<std::size_t>(t.batch_size))
        throw std::runtime_error(
            "the training split has " + std::to_string(data.train.train.size()) +
            " viewgrids, fewer than a batch of " + std::to_string(t.batch_size));
      if (data.test.empty()) throw std::runtime_error("there are no test viewgrids");
      // The completion model is a type: the experiment is instantiated once per --model value.
      const auto with_model = [&]<class M>(std::type_identity<M>) -> evaluation::Results {
        experiment::Experiment<G, paper_actions, M> ex(s);
#ifdef LOOKAROUND_HAVE_MPI
        experiment::check_same_job(world, data.train, data.test);  // before any work
        ex.set_communicator(world);
        if (world.root())
          std::fprintf(stderr, "%s: %d rank(s) x %d thread(s)\n", name.c_str(), world.size(),
                       thread_count());
#endif
        if (ex.communicator().root())  // rank 0 alone prints
          std::fprintf(stderr,
                       "%s: %zu train / %zu val viewgrids, testing on %zu (%s); data in %.1f s\n",
                       name.c_str(), data.train.train.size(), data.train.val.size(),
                       data.test.size(), data.test_description.c_str(), data_seconds);
#ifdef LOOKAROUND_HAVE_SAFETENSORS
        // --init-from also takes a safetensors file (e.g. one converted from the published code),
        // which holds the 2019 network's weights.
        if constexpr (std::is_same_v<M, model::LookAroundModel<G, paper_actions, float>>) {
          if (!s.init_from.empty())
            ex.initialize_with([path = s.init_from](auto& m) {
              const auto w = adapters::load_model_weights(m, path);
              std::fprintf(stderr, "--init-from: %s (%s)\n", path.string().c_str(),
                           w.format.c_str());
              for (const auto& note : w.notes)
                std::fprintf(stderr, "--init-from: %s\n", note.c_str());
            });
        } else if (s.init_from.extension() == ".safetensors") {
          throw std::runtime_error("--init-from " + s.init_from.string() +
                                   ": safetensors files hold the 2019 network's weights; --model " +
                                   s.completion_model + " starts from its own checkpoints");
        }
#else
        if (s.init_from.extension() == ".safetensors")
          throw std::runtime_error("--init-from " + s.init_from.string() +
                                   ": safetensors files need a build with nlohmann-json3-dev "
                                   "(LOOKAROUND_WITH_SAFETENSORS)");
#endif
        std::function<Dataset<G>()> transfer_data;
        if (data.transfer) transfer_data = [&] { return data.transfer(flags.quick()); };
        ex.add_seconds("data", data_seconds);
        const evaluation::Results r = ex.run(data.train, data.test, transfer_data);
        if (!ranks->root()) return r;
        std::printf("\nwall time: data %.0f s", data_seconds);
        for (const auto& [stage, sec] : ex.seconds())
          if (stage != "data") std::printf(", %s %.0f s", stage.c_str(), sec);
        std::printf("\nrun folder: %s\n", s.out.string().c_str());
        if (host) host->runs.emplace_back(s.out, r);
        return r;
      };
      if (s.completion_model == "mae")
        return with_model(
            std::type_identity<model::MaskedCompletionModel<G, paper_actions, float>>{});
      return with_model(std::type_identity<model::LookAroundModel<G, paper_actions, float>>{});
    };
    const experiment::MultiRunOutput summary_output{ranks, &std::cout};
    const std::vector<int> budgets = flags.budgets();
    if (!budgets.empty()) {  // Fig. S4: one run per budget, the first one's one-view shared
      experiment::run_budgets(s, budgets, run_one, summary_output);
      return 0;
    }
    if (seeds == 1) {
      run_one(s);
      return 0;
    }
    // --seeds K: K whole runs, each in its own folder, then mean and spread per method.
    experiment::run_seeds(s, seeds, run_one, summary_output);
    return 0;
  } catch (const std::exception& e) {
    if (host) throw;  // the host reports it (its type kept)
#ifdef LOOKAROUND_HAVE_MPI
    // The other ranks may wait in a collective: end them all, naming this rank.
    if (world.size() > 1) mpi::MpiSession::abort(world.comm(), program + ": " + e.what());
#endif
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  }
}

}  // namespace lookaround::examples
