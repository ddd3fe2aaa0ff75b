// The body both example programs share: flags, data (procedural or a file), the experiment, and
// a closing summary of wall times. Each example supplies its geometry and how to make its data.
#pragma once

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <lookaround/core/parallel.hpp>
#include <lookaround/data/native_format.hpp>
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

#include "cli.hpp"
#include "experiment.hpp"
#include "transfer_experiment.hpp"

namespace lookaround::examples {

/// What the experiment trains on and tests on.
template <ViewgridGeometry G>
struct ExampleData {
  Dataset<G> train;                     ///< train and val splits are used
  ViewgridBatch<G, std::uint8_t> test;  ///< the test viewgrids
  std::string test_description;
  /// Labelled data of the transfer tasks, made on demand (argument: --quick); unset: `train`.
  std::function<Dataset<G>(bool)> transfer;
};

template <ViewgridGeometry G>
Dataset<G> load_dataset(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".h5" || ext == ".hdf5") {
#ifdef LOOKAROUND_HAVE_HDF5
    return load_hdf5<G>(path);
#else
    throw std::runtime_error(path.string() +
                             ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
#endif
  }
  return load_native<G>(path);
}

/// Sizes of a default and a --quick run.
struct ExampleSizes {
  std::size_t train, val, test;
  int one_view_epochs, rnd_epochs, lookaround_epochs, batch;
};

template <ViewgridGeometry G>
int run_example(int argc, char** argv, const std::string& name, const std::string& summary,
                ExampleSizes full, ExampleSizes quick, ExperimentSettings defaults,
                const std::function<ExampleData<G>(std::size_t, std::size_t, std::size_t,
                                                   std::uint64_t)>& make_data) {
  Cli cli("lookaround_" + name, summary);
  cli.flag("out", "runs/" + name, "run folder (tables, plots, pictures, checkpoints, CSVs)");
  cli.flag("data", "", "dataset file (.lkd native, .h5 HDF5) instead of procedural data");
  cli.flag("quick", "0", "a small run of a few minutes (what CI's smoke test runs)", true);
  cli.flag("seed", "1", "random seed of data, initialisation and training");
  // Sizes default to the full run's or --quick's; the help names both.
  const auto sizes = [&](auto full_value, auto quick_value) {
    return " (default " + std::to_string(full_value) + ", --quick " + std::to_string(quick_value) +
           ")";
  };
  cli.flag("train", "", "training viewgrids (procedural data)" + sizes(full.train, quick.train));
  cli.flag("test", "", "test viewgrids" + sizes(full.test, quick.test));
  cli.flag("one-view-epochs", "",
           "epochs of one-view pretraining" + sizes(full.one_view_epochs, quick.one_view_epochs));
  cli.flag("rnd-epochs", "",
           "epochs of rnd-actions training (and of each heuristic's own model)" +
               sizes(full.rnd_epochs, quick.rnd_epochs));
  cli.flag("lookaround-epochs", "",
           "epochs of lookaround and lookaround+spl training, the shared warm-up included" +
               sizes(full.lookaround_epochs, quick.lookaround_epochs));
  cli.flag("warmup-epochs", std::to_string(defaults.warmup_epochs),
           "lookaround epochs of random motion before the policy acts");
  cli.flag("policy-lr", evaluation::detail::number(defaults.policy_lr, "%g"),
           "learning rate of ACT and the critic");
  cli.flag("reward-scale", evaluation::detail::number(defaults.reward_scale, "%g"),
           "scale of the -error reward");
  cli.flag("reward",
           defaults.reward_signal == training::RewardSignal::final_error ? "final" : "reduction",
           "what the policy is rewarded for: final (-error after the last glimpse, published) or "
           "reduction (each motion's error reduction)");
  cli.flag("lr", evaluation::detail::number(defaults.lr, "%g"),
           "phase-2 learning rate (published 1e-4)");
  cli.flag("entropy-coeff", evaluation::detail::number(defaults.entropy_coeff, "%g"),
           "entropy bonus weight");
  cli.flag("normalize-advantage", defaults.normalize_advantage ? "1" : "0",
           "divide advantages by their batch standard deviation", true);
  cli.flag("sampled", "0", "lookaround samples its motions at test time (default: greedy)", true);
  cli.flag("no-sidekicks", "0", "skip lookaround+spl (the reward and demonstration sidekicks)",
           true);
  cli.flag("reward-bonus", evaluation::detail::number(defaults.reward_sidekick.scale, "%g"),
           "lookaround+spl-reward: extra reward for visiting a view of score 1 (published)");
  cli.flag("reward-decay-every", std::to_string(defaults.reward_sidekick.decay_every),
           "lookaround+spl-reward: phase-2 epochs per halving of that reward (the paper halves "
           "it every 100-500 of its ~1000 epochs, so the default never halves in a short run)");
  cli.flag("demo-start", "",
           "lookaround+spl-demo: t_sup (steps the demonstration leads) in its first epoch, 0 to "
           "T - 1 (default T - 1 = " +
               std::to_string(defaults.episode_length - 1) + ", published)");
  cli.flag("demo-drop-every", "",
           "lookaround+spl-demo: epochs per drop of t_sup by one (default: often enough to "
           "reach 0 within the run)");
  cli.flag("own-baseline-models", defaults.own_baseline_models ? "1" : "0",
           "large-action, peek-saliency and horizon-sweep each train their own model with their "
           "motions instead of running on the rnd-actions model",
           true);
  cli.flag("no-transfer", "0", "skip the transfer tasks (the paper's Table 1)", true);
  cli.flag("val-starts", std::to_string(defaults.val_starts),
           "seeded start views per validation viewgrid (0 = every one)");
  cli.flag("forget-bias",
           defaults.memory_forget_bias
               ? evaluation::detail::number(*defaults.memory_forget_bias, "%g")
               : "off",
           "forget-gate bias the LSTM's re-drawn memory starts phase 2 with, or off (published)");
  cli.flag("threads", "2", "worker threads");
  cli.flag("quiet", "0", "no progress output", true);
  try {
    if (!cli.parse(argc, argv)) return 0;
    const bool q = cli.on("quick");
    const ExampleSizes z = q ? quick : full;
    set_thread_count(static_cast<int>(cli.integer("threads")));
    ExperimentSettings s = defaults;
    s.name = name;
    s.out = cli.str("out");
    s.seed = static_cast<std::uint64_t>(cli.integer("seed"));
    s.batch_size = z.batch;
    s.one_view_epochs = cli.given("one-view-epochs")
                            ? static_cast<int>(cli.integer("one-view-epochs"))
                            : z.one_view_epochs;
    s.rnd_epochs =
        cli.given("rnd-epochs") ? static_cast<int>(cli.integer("rnd-epochs")) : z.rnd_epochs;
    s.lookaround_epochs = cli.given("lookaround-epochs")
                              ? static_cast<int>(cli.integer("lookaround-epochs"))
                              : z.lookaround_epochs;
    s.warmup_epochs = static_cast<int>(cli.integer("warmup-epochs"));
    s.policy_lr = cli.real("policy-lr");
    s.reward_scale = cli.real("reward-scale");
    s.lr = cli.real("lr");
    s.val_starts = static_cast<int>(cli.integer("val-starts"));
    if (s.val_starts < 0)
      throw std::invalid_argument("--val-starts must be >= 0 (0 = every start view), got " +
                                  std::to_string(s.val_starts));
    if (cli.str("forget-bias") == "off")
      s.memory_forget_bias.reset();
    else
      s.memory_forget_bias = cli.real("forget-bias");
    // Checked here, not when phase 2 starts minutes later.
    if (s.memory_forget_bias && !std::isfinite(*s.memory_forget_bias))
      throw std::invalid_argument("--forget-bias must be a finite number or off, got '" +
                                  cli.str("forget-bias") + "'");
    if (cli.str("reward") == "final")
      s.reward_signal = training::RewardSignal::final_error;
    else if (cli.str("reward") == "reduction")
      s.reward_signal = training::RewardSignal::error_reduction;
    else
      throw std::invalid_argument("--reward must be final or reduction, got '" + cli.str("reward") +
                                  "'");
    s.entropy_coeff = cli.real("entropy-coeff");
    s.normalize_advantage = cli.on("normalize-advantage");
    s.greedy = !cli.on("sampled");
    s.progress = !cli.on("quiet");
    s.sidekicks = !cli.on("no-sidekicks");
    s.own_baseline_models = cli.on("own-baseline-models");
    s.reward_sidekick.scale = cli.real("reward-bonus");
    if (!std::isfinite(s.reward_sidekick.scale) || s.reward_sidekick.scale < 0)
      throw std::invalid_argument("--reward-bonus must be a finite number >= 0, got '" +
                                  cli.str("reward-bonus") + "'");
    s.reward_sidekick.decay_every = cli.integer_in("reward-decay-every", 1, 1000000);
    if (cli.given("demo-start"))
      s.demo_start = cli.integer_in("demo-start", 0, s.episode_length - 1, "T - 1");
    if (cli.given("demo-drop-every"))
      s.demo_drop_every = cli.integer_in("demo-drop-every", 1, 1000000);
    if (q) s.episode_pictures = 2;

    const std::size_t train =
        cli.given("train") ? static_cast<std::size_t>(cli.integer("train")) : z.train;
    const std::size_t test =
        cli.given("test") ? static_cast<std::size_t>(cli.integer("test")) : z.test;
    ExampleData<G> data;
    const double data_seconds = timed([&] {
      if (cli.str("data").empty()) {
        data = make_data(train, z.val, test, s.seed);
      } else {
        data.train = load_dataset<G>(cli.str("data"));
        data.test = data.train.test.viewgrids;
        data.test_description = "the file's test split";
        if (cli.given("test") && test < data.test.size()) s.max_test_items = test;
      }
    });
    if (data.train.train.size() < static_cast<std::size_t>(s.batch_size))
      throw std::runtime_error("the training split has " + std::to_string(data.train.train.size()) +
                               " viewgrids, fewer than a batch of " + std::to_string(s.batch_size));
    if (data.test.empty()) throw std::runtime_error("there are no test viewgrids");
    std::fprintf(stderr, "%s: %zu train / %zu val viewgrids, testing on %zu (%s); data in %.1f s\n",
                 name.c_str(), data.train.train.size(), data.train.val.size(), data.test.size(),
                 data.test_description.c_str(), data_seconds);

    Experiment<G> ex(s);
    ex.train_one_view(data.train);
    ex.train_rnd_actions(data.train);
    ex.train_baselines(data.train);
    ex.train_lookaround(data.train);
    if (s.sidekicks) ex.train_sidekicks(data.train);
    ex.write_convergence();
    const double eval_seconds = timed([&] { ex.evaluate_all(data.test, data.train.mean()); });
    if (s.sidekicks) {
      std::printf("\nepochs to reach lookaround's final validation error (of %d):",
                  ex.learned_epochs());
      for (const std::string& m : {spl_reward, spl_demo}) {
        const int e = ex.epochs_to_lookaround(m);
        std::printf(" %s %s", m.c_str(), e > 0 ? std::to_string(e).c_str() : "never");
      }
      std::printf("\n");
    }
    if (!cli.on("no-transfer"))
      std::printf("transfer stage %.0f s\n", run_transfer_stage(ex, data.transfer, data.train, q));
    std::printf("\nwall time: data %.0f s", data_seconds);
    for (const auto& [stage, sec] : ex.seconds()) std::printf(", %s %.0f s", stage.c_str(), sec);
    std::printf(", evaluation %.0f s\nrun folder: %s\n", eval_seconds, s.out.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookaround_%s: error: %s\n", name.c_str(), e.what());
    return 1;
  }
}

}  // namespace lookaround::examples
