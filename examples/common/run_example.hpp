// The body both example programs share: flags (CLI11) -> experiment::ExperimentSettings -> data
// (procedural or a file) -> experiment::Experiment::run, and a closing summary of wall times.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <lookaround/core/parallel.hpp>
#include <lookaround/data/native_format.hpp>
#include <lookaround/experiment/experiment.hpp>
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

/// Sizes of a default and a --quick run.
struct ExampleSizes {
  std::size_t train, val, test;
  int one_view_epochs, rnd_epochs, lookaround_epochs, batch;
};

// Values are read as text and converted here, so each error names the flag as it always did.
inline long integer(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0')
    throw std::invalid_argument("--" + flag + " needs an integer, got '" + v + "'");
  return x;
}
inline int integer_in(const std::string& flag, const std::string& v, int lo, int hi,
                      const std::string& hi_name = "", const std::string& lo_name = "") {
  const long x = integer(flag, v);
  if (x < lo || x > hi)
    throw std::invalid_argument("--" + flag + " must lie in " +
                                (lo_name.empty() ? "" : lo_name + " = ") + std::to_string(lo) +
                                " to " + (hi_name.empty() ? "" : hi_name + " = ") +
                                std::to_string(hi) + ", got " + v);
  return static_cast<int>(x);
}
inline double real(const std::string& flag, const std::string& v, bool finite_nonneg = false) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    throw std::invalid_argument("--" + flag + " needs a number, got '" + v + "'");
  if (finite_nonneg && (!std::isfinite(x) || x < 0))
    throw std::invalid_argument("--" + flag + " must be a finite number >= 0, got '" + v + "'");
  return x;
}

template <ViewgridGeometry G>
int run_example(int argc, char** argv, const std::string& name, const std::string& summary,
                ExampleSizes full, ExampleSizes quick, ExperimentSettings defaults,
                const std::function<ExampleData<G>(std::size_t, std::size_t, std::size_t,
                                                   std::uint64_t)>& make_data) {
  const std::string program = "lookaround_" + name;
#ifdef LOOKAROUND_HAVE_MPI
  // Under mpirun -np K every rank runs this; one process without mpirun is a world of one.
  mpi::MpiSession mpi_session(argc, argv);
  mpi::MpiCommunicator world;
#endif
  CLI::App app(summary, program);
  std::map<std::string, std::string> v;  // every valued flag, as text
  const auto opt = [&](const std::string& flag, std::string fallback, const std::string& help) {
    v[flag] = std::move(fallback);
    auto* o = app.add_option("--" + flag, v[flag], help)->type_name("VALUE");
    if (!v[flag].empty()) o->capture_default_str();
  };
  std::map<std::string, bool> on;  // every switch
  const auto sw = [&](const std::string& flag, const std::string& help) {
    app.add_flag("--" + flag, on[flag], help);
  };
  const auto both = [](auto f, auto q) {
    return " (default " + std::to_string(f) + ", --quick " + std::to_string(q) + ")";
  };
  const auto num = [](double x) { return evaluation::format_number(x, "%g"); };
  const auto& tr = defaults.train;
  opt("out", "runs/" + name, "run folder (tables, plots, pictures, checkpoints, CSVs)");
  opt("data", "", "dataset file (.lkd native, .h5 HDF5) instead of procedural data");
  sw("quick", "a small run of a few minutes (what CI's smoke test runs)");
  sw("resume", "load every stage the run folder already finished instead of training it");
  opt("init-from", "",
      "checkpoint or safetensors file the one-view model starts from instead of a random draw");
  opt("seed", "1", "random seed of data, initialisation and training");
  opt("glimpses", std::to_string(tr.episode_length),
      "T, the glimpse budget the methods train for, 2 to 64 (published --T); the sidekicks' "
      "schedules and the transfer tasks follow it");
  opt("eval-glimpses", "",
      "glimpses of a test episode, T to 64 (default T; published eval.py --T): the "
      "error-vs-glimpse table and plot run past the trained budget (Fig. S4)");
  opt("eval-starts", "every",
      "start views of each test viewgrid (published --start_view): every (ours), avg (every "
      "second elevation and azimuth, 2), random (0), centre (1), adversarial (3: every view)");
  opt("train", "", "training viewgrids (procedural data)" + both(full.train, quick.train));
  opt("test", "", "test viewgrids" + both(full.test, quick.test));
  opt("one-view-epochs", "",
      "epochs of one-view pretraining" + both(full.one_view_epochs, quick.one_view_epochs));
  opt("rnd-epochs", "",
      "epochs of rnd-actions training (and of each heuristic's own model)" +
          both(full.rnd_epochs, quick.rnd_epochs));
  opt("lookaround-epochs", "",
      "epochs of lookaround and lookaround+spl training, the shared warm-up included" +
          both(full.lookaround_epochs, quick.lookaround_epochs));
  opt("warmup-epochs", std::to_string(defaults.warmup_epochs),
      "lookaround epochs of random motion before the policy acts");
  opt("policy-lr", num(tr.policy_lr), "learning rate of ACT and the critic");
  opt("reward-scale", num(tr.loss.reward_scale), "scale of the -error reward");
  opt("reward", tr.loss.reward == training::RewardSignal::final_error ? "final" : "reduction",
      "what the policy is rewarded for: final (-error after the last glimpse, published) or "
      "reduction (each motion's error reduction)");
  opt("lr", num(tr.lr), "phase-2 learning rate (published 1e-4)");
  opt("entropy-coeff", num(tr.loss.entropy_coeff), "entropy bonus weight");
  sw("no-act-elevation",
     "ACT and the critic do not see the elevation (published --actOnElev False)");
  sw("no-act-time",
     "ACT and the critic do not see the glimpse index (published --actOnTime False)");
  sw("normalize-advantage", "divide advantages by their batch standard deviation");
  sw("sampled", "lookaround samples its motions at test time (default: greedy)");
  sw("no-sidekicks", "skip lookaround+spl (the reward and demonstration sidekicks)");
  opt("reward-bonus", num(defaults.reward_sidekick.scale),
      "lookaround+spl-reward: extra reward for visiting a view of score 1 (published)");
  opt("reward-decay-every", std::to_string(defaults.reward_sidekick.decay_every),
      "lookaround+spl-reward: phase-2 epochs per halving of that reward (the paper halves it "
      "every 100-500 of its ~1000 epochs, so the default never halves in a short run)");
  opt("demo-start", "",
      "lookaround+spl-demo: t_sup (steps the demonstration leads) in its first epoch, 0 to T - 1 "
      "(default T - 1, published)");
  opt("demo-drop-every", "",
      "lookaround+spl-demo: epochs per drop of t_sup by one (default: often enough to reach 0 "
      "within the run)");
  sw("own-baseline-models",
     "large-action, peek-saliency and horizon-sweep each train their own model with their "
     "motions instead of running on the rnd-actions model");
  sw("no-transfer", "skip the transfer tasks (the paper's Table 1)");
  opt("val-starts", std::to_string(tr.val_starts),
      "seeded start views per validation viewgrid (0 = every one)");
  opt("forget-bias", tr.memory_forget_bias ? num(*tr.memory_forget_bias) : "off",
      "forget-gate bias the LSTM's re-drawn memory starts phase 2 with, or off (published)");
  opt("threads", "2", "worker threads");
  opt("micro-batches", "0",
      "pieces each training batch is cut into, each with its own BatchNorm statistics (0: the "
      "whole batch at once); needed under mpirun -np K > 1, and results then do not depend on K");
  sw("quiet", "no progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const auto given = [&](const std::string& flag) { return app.count("--" + flag) > 0; };
  try {
    const ExampleSizes z = on["quick"] ? quick : full;
    const auto sized = [&](const std::string& flag, auto fallback) {
      return given(flag) ? static_cast<decltype(fallback)>(integer(flag, v[flag])) : fallback;
    };
    ExperimentSettings s = defaults;
    auto& t = s.train;
    s.name = name;
    s.out = v["out"];
    s.resume = on["resume"];
    s.init_from = v["init-from"];
    if (!s.init_from.empty() && !fs::is_regular_file(s.init_from))
      throw std::invalid_argument("--init-from: no file " + v["init-from"]);
    t.seed = static_cast<std::uint64_t>(integer("seed", v["seed"]));
    t.batch_size = z.batch;
    t.episode_length = integer_in("glimpses", v["glimpses"], 2, 64);  // 64: no typo runs for days
    if (given("eval-glimpses"))
      s.eval_glimpses =
          integer_in("eval-glimpses", v["eval-glimpses"], t.episode_length, 64, "", "T");
    s.eval_starts = evaluation::parse_start_views(v["eval-starts"], "--eval-starts");
    s.one_view_epochs = sized("one-view-epochs", z.one_view_epochs);
    s.rnd_epochs = sized("rnd-epochs", z.rnd_epochs);
    s.lookaround_epochs = sized("lookaround-epochs", z.lookaround_epochs);
    s.warmup_epochs = static_cast<int>(integer("warmup-epochs", v["warmup-epochs"]));
    t.policy_lr = real("policy-lr", v["policy-lr"]);
    t.loss.reward_scale = real("reward-scale", v["reward-scale"]);
    t.lr = real("lr", v["lr"]);
    t.val_starts = static_cast<int>(integer("val-starts", v["val-starts"]));
    if (t.val_starts < 0)
      throw std::invalid_argument("--val-starts must be >= 0 (0 = every start view), got " +
                                  std::to_string(t.val_starts));
    t.memory_forget_bias.reset();
    if (v["forget-bias"] != "off") t.memory_forget_bias = real("forget-bias", v["forget-bias"]);
    // Checked here, not when phase 2 starts minutes later.
    if (t.memory_forget_bias && !std::isfinite(*t.memory_forget_bias))
      throw std::invalid_argument("--forget-bias must be a finite number or off, got '" +
                                  v["forget-bias"] + "'");
    if (v["reward"] != "final" && v["reward"] != "reduction")
      throw std::invalid_argument("--reward must be final or reduction, got '" + v["reward"] + "'");
    t.loss.reward = v["reward"] == "final" ? training::RewardSignal::final_error
                                           : training::RewardSignal::error_reduction;
    t.loss.entropy_coeff = real("entropy-coeff", v["entropy-coeff"]);
    t.loss.normalize_advantage = on["normalize-advantage"] || tr.loss.normalize_advantage;
    s.greedy = !on["sampled"];
    s.model.act_on_elevation = !on["no-act-elevation"] && defaults.model.act_on_elevation;
    s.model.act_on_time = !on["no-act-time"] && defaults.model.act_on_time;
    t.progress = !on["quiet"];
    s.sidekicks = !on["no-sidekicks"];
    s.own_baseline_models = on["own-baseline-models"] || defaults.own_baseline_models;
    s.reward_sidekick.scale = real("reward-bonus", v["reward-bonus"], true);
    s.reward_sidekick.decay_every =
        integer_in("reward-decay-every", v["reward-decay-every"], 1, 1000000);
    if (given("demo-start"))
      s.demo_start = integer_in("demo-start", v["demo-start"], 0, t.episode_length - 1, "T - 1");
    if (given("demo-drop-every"))
      s.demo_drop_every = integer_in("demo-drop-every", v["demo-drop-every"], 1, 1000000);
    if (on["quick"]) s.episode_pictures = 2;
    s.transfer = on["quick"] ? experiment::TransferSettings::quick() : s.transfer;
    s.transfer.run = !on["no-transfer"];
    set_thread_count(static_cast<int>(integer("threads", v["threads"])));
    t.micro_batches = integer_in("micro-batches", v["micro-batches"], 0, t.batch_size);
    training::check_micro_batches(t);  // now, not when training starts
#ifdef LOOKAROUND_HAVE_MPI
    if (world.size() > 1 && t.micro_batches == 0)
      throw std::invalid_argument("running on " + std::to_string(world.size()) +
                                  " ranks needs --micro-batches (e.g. 4 for a batch of " +
                                  std::to_string(t.batch_size) + ")");
    if (!world.root()) t.progress = false;
#endif

    const std::size_t train = sized("train", z.train), test = sized("test", z.test);
    ExampleData<G> data;
    const double data_seconds = experiment::timed([&] {
      if (v["data"].empty()) {
        data = make_data(train, z.val, test, t.seed);
        return;
      }
      const fs::path file = v["data"];
      if (file.extension() == ".h5" || file.extension() == ".hdf5") {
#ifdef LOOKAROUND_HAVE_HDF5
        data.train = load_hdf5<G>(file);
#else
        throw std::runtime_error(v["data"] +
                                 ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
#endif
      } else {
        data.train = load_native<G>(file);
      }
      data.test = data.train.test.viewgrids;
      data.test_description = "the file's test split";
      if (given("test") && test < data.test.size()) s.max_test_items = test;
    });
    if (data.train.train.size() < static_cast<std::size_t>(t.batch_size))
      throw std::runtime_error("the training split has " + std::to_string(data.train.train.size()) +
                               " viewgrids, fewer than a batch of " + std::to_string(t.batch_size));
    if (data.test.empty()) throw std::runtime_error("there are no test viewgrids");
    experiment::Experiment<G> ex(s);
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
                   name.c_str(), data.train.train.size(), data.train.val.size(), data.test.size(),
                   data.test_description.c_str(), data_seconds);
#ifdef LOOKAROUND_HAVE_SAFETENSORS
    // --init-from also takes a safetensors file (e.g. one converted from the published code).
    if (!s.init_from.empty())
      ex.initialize_with([path = s.init_from](auto& m) {
        const auto w = adapters::load_model_weights(m, path);
        std::fprintf(stderr, "--init-from: %s (%s)\n", path.string().c_str(), w.format.c_str());
        for (const auto& note : w.notes) std::fprintf(stderr, "--init-from: %s\n", note.c_str());
      });
#else
    if (s.init_from.extension() == ".safetensors")
      throw std::runtime_error("--init-from " + s.init_from.string() +
                               ": safetensors files need a build with nlohmann-json3-dev "
                               "(LOOKAROUND_WITH_SAFETENSORS)");
#endif
    std::function<Dataset<G>()> transfer_data;
    if (data.transfer) transfer_data = [&] { return data.transfer(on["quick"]); };
    ex.run(data.train, data.test, transfer_data);
#ifdef LOOKAROUND_HAVE_MPI
    if (!world.root()) return 0;
#endif
    std::printf("\nwall time: data %.0f s", data_seconds);
    for (const auto& [stage, sec] : ex.seconds()) std::printf(", %s %.0f s", stage.c_str(), sec);
    std::printf("\nrun folder: %s\n", s.out.string().c_str());
    return 0;
  } catch (const std::exception& e) {
#ifdef LOOKAROUND_HAVE_MPI
    // The other ranks may wait in a collective: end them all, naming this rank.
    if (world.size() > 1) mpi::MpiSession::abort(world.comm(), program + ": " + e.what());
#endif
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  }
}

}  // namespace lookaround::examples
