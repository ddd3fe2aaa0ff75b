// CLI11 adapter: ExperimentFlags declares every experiment::ExperimentSettings switch as a
// command-line flag (its help names the published code's flag) and turns the parsed text into
// settings, each bad value an error naming its flag. Link lookaround::cli11
// (LOOKAROUND_WITH_CLI11).
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/experiment/settings.hpp"
#include "lookaround/stopping/stopping_rule.hpp"

namespace lookaround::adapters {

/// Flag values are read as text and converted here, so each error names its flag.
namespace flag_values {
inline long integer(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0')
    throw std::invalid_argument("--" + flag + " needs an integer, got '" + v + "'");
  return x;
}
/// An integer in [lo, hi]; the names say what a bound is (e.g. "T - 1").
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
}  // namespace flag_values

/// The experiment's flags on a CLI::App. Construct before app.parse, call settings() after.
/// `full` is what a run without flags uses, `quick` what --quick starts from (its epochs and
/// batch appear in the help beside the full run's). Not copyable: the app holds its storage.
class ExperimentFlags {
 public:
  ExperimentFlags(CLI::App& app, experiment::ExperimentSettings full,
                  experiment::ExperimentSettings quick)
      : app_(app), full_(std::move(full)), quick_(std::move(quick)) {
    declare();
  }
  ExperimentFlags(const ExperimentFlags&) = delete;
  ExperimentFlags& operator=(const ExperimentFlags&) = delete;

  /// A valued flag of the program's own (read back with value / given).
  void option(const std::string& flag, std::string fallback, const std::string& help) {
    if (declared_) own_.push_back(flag);
    text_[flag] = std::move(fallback);
    auto* o = app_.add_option("--" + flag, text_[flag], help)->type_name("VALUE");
    if (!text_[flag].empty()) o->capture_default_str();
  }
  /// A switch of the program's own (read back with on).
  void flag(const std::string& flag, const std::string& help) {
    if (declared_) own_.push_back(flag);
    app_.add_flag("--" + flag, on_[flag], help);
  }
  const std::string& value(const std::string& flag) const { return text_.at(flag); }
  bool on(const std::string& flag) const { return on_.at(flag); }
  bool given(const std::string& flag) const { return app_.count("--" + flag) > 0; }
  bool quick() const { return on("quick"); }
  /// The flags the program declared with option() and flag(), beyond the experiment's.
  const std::vector<std::string>& own_flags() const { return own_; }
  /// Every flag's value as read, defaults included, for run.json: a switch true or false, a
  /// valued flag its text (null: not given and no default text, so the program's default holds,
  /// which the settings record resolved).
  std::vector<std::pair<std::string, std::string>> recorded() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& [f, v] : text_)
      out.emplace_back(f, v.empty() ? "null" : evaluation::json_string(v));
    for (const auto& [f, v] : on_) out.emplace_back(f, v ? "true" : "false");
    std::sort(out.begin(), out.end());
    return out;
  }
  /// --seeds: how many runs of consecutive seeds the program makes (1: one run).
  int seeds() const { return flag_values::integer_in("seeds", value("seeds"), 1, 100); }

  /// --budgets: the glimpse budgets T of Fig. S4's runs, in the order given (empty: one run).
  std::vector<int> budgets() const {
    std::vector<int> out;
    std::stringstream list(value("budgets"));
    for (std::string item; std::getline(list, item, ',');) {
      const int T = flag_values::integer_in("budgets", item, 2, 64);
      if (std::find(out.begin(), out.end(), T) != out.end())
        throw std::invalid_argument("--budgets names T = " + item + " twice");
      out.push_back(T);
    }
    if (!value("budgets").empty() && out.empty())
      throw std::invalid_argument("--budgets needs a list such as 4,6,8");
    if (!out.empty() && given("glimpses"))
      throw std::invalid_argument("--budgets sets T of each run: drop --glimpses");
    if (!out.empty() && seeds() > 1)
      throw std::invalid_argument(
          "--budgets and --seeds K > 1 do not combine: run each budget "
          "with --seeds instead");
    return out;
  }

  /// The settings the parsed flags select, from `quick` under --quick, else `full`. Throws
  /// std::invalid_argument naming the flag of a bad value, before any work starts.
  experiment::ExperimentSettings settings() const {
    using namespace flag_values;
    experiment::ExperimentSettings s = quick() ? quick_ : full_;
    auto& t = s.train;
    const auto v = [&](const std::string& f) -> const std::string& { return value(f); };
    s.out = v("out");
    s.resume_changed = on("resume-changed");
    s.resume = on("resume") || s.resume_changed;
    s.init_from = v("init-from");
    if (!s.init_from.empty() && !std::filesystem::is_regular_file(s.init_from))
      throw std::invalid_argument("--init-from: no file " + v("init-from"));
    const long seed = integer("seed", v("seed"));
    if (seed < 0) throw std::invalid_argument("--seed must be >= 0, got " + v("seed"));
    t.seed = static_cast<std::uint64_t>(seed);
    t.episode_length = integer_in("glimpses", v("glimpses"), 2, 64);  // 64: no typo runs for days
    if (given("eval-glimpses"))
      s.eval_glimpses =
          integer_in("eval-glimpses", v("eval-glimpses"), t.episode_length, 64, "", "T");
    s.eval_starts = evaluation::parse_start_views(v("eval-starts"), "--eval-starts");
    if (given("episode-pictures"))
      s.episode_pictures = integer_in("episode-pictures", v("episode-pictures"), 0, 64);
    const auto epochs = [&](const std::string& f, int fallback) {
      return given(f) ? integer_in(f, v(f), 0, 1000000) : fallback;
    };
    s.one_view_epochs = epochs("one-view-epochs", s.one_view_epochs);
    s.rnd_epochs = epochs("rnd-epochs", s.rnd_epochs);
    s.lookaround_epochs = epochs("lookaround-epochs", s.lookaround_epochs);
    s.warmup_epochs = integer_in("warmup-epochs", v("warmup-epochs"), 0, 1000000);
    t.policy_lr = real("policy-lr", v("policy-lr"));
    t.loss.reward_scale = real("reward-scale", v("reward-scale"));
    t.lr = real("lr", v("lr"));
    // Its range depends on the geometry: training::check_options<G> checks it.
    t.val_starts = static_cast<int>(integer("val-starts", v("val-starts")));
    t.memory_forget_bias.reset();
    if (v("forget-bias") != "off") t.memory_forget_bias = real("forget-bias", v("forget-bias"));
    // Checked here, not when phase 2 starts minutes later.
    if (t.memory_forget_bias && !std::isfinite(*t.memory_forget_bias))
      throw std::invalid_argument("--forget-bias must be a finite number or off, got '" +
                                  v("forget-bias") + "'");
    if (v("reward") != "final" && v("reward") != "reduction")
      throw std::invalid_argument("--reward must be final or reduction, got '" + v("reward") + "'");
    t.loss.reward = v("reward") == "final" ? training::RewardSignal::final_error
                                           : training::RewardSignal::error_reduction;
    t.loss.advantage = parse_advantage(v("advantage"));
    t.loss.gae_lambda = real("gae-lambda", v("gae-lambda"));
    if (!(t.loss.gae_lambda >= 0 && t.loss.gae_lambda <= 1))
      throw std::invalid_argument("--gae-lambda must lie in 0 to 1, got " + v("gae-lambda"));
    if (given("gae-lambda") && t.loss.advantage != training::Advantage::gae)
      throw std::invalid_argument("--gae-lambda needs --advantage gae");
    t.loss.entropy_coeff = real("entropy-coeff", v("entropy-coeff"));
    t.loss.normalize_advantage = on("normalize-advantage") || t.loss.normalize_advantage;
    t.loss.motion_cost = training::MotionCost::parse(v("motion-cost"));
    s.greedy = !on("sampled");
    s.model.act_on_elevation = !on("no-act-elevation") && s.model.act_on_elevation;
    s.model.act_on_time = !on("no-act-time") && s.model.act_on_time;
    s.model.act_on_azimuth = on("act-azimuth") || s.model.act_on_azimuth;
    s.model.known_elevation = !on("unknown-elevation") && s.model.known_elevation;
    s.model.pole_prior = real("pole-prior", v("pole-prior"), true);
    s.model.revisit_prior = real("revisit-prior", v("revisit-prior"), true);
    if (s.model.revisit_prior > 0 && !s.model.known_elevation)
      throw std::invalid_argument(
          "--revisit-prior needs the absolute elevation: drop --unknown-elevation");
    // A default prior gives way to an unknown elevation, which it cannot be applied without.
    if (!s.model.known_elevation && !given("pole-prior")) s.model.pole_prior = 0;
    if (s.model.pole_prior > 0 && !s.model.known_elevation)
      throw std::invalid_argument(
          "--pole-prior needs the absolute elevation: drop --unknown-elevation");
    if (v("precision") != "fp32" && v("precision") != "bf16")
      throw std::invalid_argument("--precision must be fp32 or bf16, got '" + v("precision") + "'");
    if (on("bf16") && given("precision") && v("precision") != "bf16")
      throw std::invalid_argument("--bf16 and --precision " + v("precision") + " contradict");
    s.model.precision =
        on("bf16") || v("precision") == "bf16" ? nn::Precision::bf16 : nn::Precision::fp32;
    t.progress = !on("quiet");
    s.sidekicks = !on("no-sidekicks");
    s.rnd_rewards = on("rnd-rewards") || s.rnd_rewards;
    if (s.rnd_rewards && !s.sidekicks)
      throw std::invalid_argument(
          "--rnd-rewards is the reward sidekick's control: it needs the "
          "sidekicks (drop --no-sidekicks)");
    s.asymmetric_critic = on("asymmetric-critic") || s.asymmetric_critic;
    s.own_baseline_models = on("own-baseline-models") || s.own_baseline_models;
    s.reward_sidekick.scale = real("reward-bonus", v("reward-bonus"), true);
    s.reward_sidekick.decay_every =
        integer_in("reward-decay-every", v("reward-decay-every"), 1, 1000000);
    if (given("demo-start"))
      s.demo_start = integer_in("demo-start", v("demo-start"), 0, t.episode_length - 1, "T - 1");
    else  // a program's default t_sup gives way to a smaller --glimpses
      s.demo_start = std::min(s.demo_start, t.episode_length - 1);
    if (given("demo-drop-every"))
      s.demo_drop_every = integer_in("demo-drop-every", v("demo-drop-every"), 1, 1000000);
    s.transfer.run = !on("no-transfer") && s.transfer.run;
    s.gan.run = on("gan-refine") || s.gan.run;
    if (given("gan-epochs")) s.gan.epochs = integer_in("gan-epochs", v("gan-epochs"), 1, 100000);
    if (given("gan-train"))
      s.gan.train_items =
          static_cast<std::size_t>(integer_in("gan-train", v("gan-train"), 0, 100000000));
    t.micro_batches = integer_in("micro-batches", v("micro-batches"), 0, t.batch_size);
    training::check_micro_batches(t);  // now, not when training starts
    if (v("model") != "2019" && v("model") != "mae")
      throw std::invalid_argument("--model must be 2019 or mae, got '" + v("model") + "'");
    s.completion_model = v("model");
    if (s.completion_model == "mae") {  // its layers have no bf16 kernels: a recipe's gives way
      if (on("bf16") || (given("precision") && v("precision") == "bf16"))
        throw std::invalid_argument(
            "--precision bf16 is the 2019 network's DECODE; --model mae runs in fp32");
      s.model.precision = s.model.act_precision = nn::Precision::fp32;
    }
    if (given("stopping")) {
      const auto list = stopping::ThresholdList::parse(v("stopping"), "--stopping");
      s.stopping.run = true;
      s.stopping.automatic = list.automatic;
      s.stopping.thresholds = list.values;
    }
    return s;
  }

  static training::Advantage parse_advantage(const std::string& text) {
    if (text == "critic") return training::Advantage::published;
    if (text == "average") return training::Advantage::average;
    if (text == "gae") return training::Advantage::gae;
    if (text == "monte-carlo") return training::Advantage::monte_carlo;
    throw std::invalid_argument("--advantage must be critic, average, gae or monte-carlo, got '" +
                                text + "'");
  }
  static std::string advantage_name(training::Advantage a) {
    switch (a) {
      case training::Advantage::published:
        return "critic";
      case training::Advantage::average:
        return "average";
      case training::Advantage::gae:
        return "gae";
      case training::Advantage::monte_carlo:
        return "monte-carlo";
    }
    return "critic";
  }

 private:
  void declare() {
    const auto& f = full_;
    const auto& q = quick_;
    const auto& tr = f.train;
    const auto both = [](auto a, auto b) {
      return " (default " + std::to_string(a) + ", --quick " + std::to_string(b) + ")";
    };
    const auto num = [](double x) { return evaluation::format_number(x, "%g"); };
    option("out", f.out.string(), "run folder (tables, plots, pictures, checkpoints, CSVs)");
    flag("quick", "a small run of a few minutes (what CI's smoke test runs)");
    flag("resume",
         "load every stage the run folder already finished instead of training it; refused "
         "when its run.json names other settings (--threads, --quiet and --out may differ)");
    flag("resume-changed",
         "--resume even where settings differ from the folder's run.json: finished stages load "
         "as they are (delete the <stage>.done of each stage a change affects); run.json "
         "records every change");
    option("init-from", "",
           "checkpoint or safetensors file the one-view model starts from instead of a random "
           "draw (published --load_model)");
    option("seed", std::to_string(tr.seed), "random seed of data, initialisation and training");
    option("seeds", "1",
           "runs of seeds S, S+1, ..., S+K-1, each in <out>/seed_<s>, then seeds.md and "
           "seeds.json: mean and standard deviation over the runs per method (the paper "
           "averages three)");
    option("budgets", "",
           "Fig. S4: one run per glimpse budget T of this list (e.g. 4,6,8), each in <out>/T<T> "
           "and tested for the largest T (or --eval-glimpses), the one-view stage trained once; "
           "then budgets.md, budgets.json and budgets.png: each method's error after every "
           "glimpse per trained T");
    option("glimpses", std::to_string(tr.episode_length),
           "T, the glimpse budget the methods train for, 2 to 64 (published --T); the sidekicks' "
           "schedules and the transfer tasks follow it");
    option("eval-glimpses", "",
           "glimpses of a test episode, T to 64 (default T; published eval.py --T): the "
           "error-vs-glimpse table and plot run past the trained budget (Fig. S4)");
    option("eval-starts", "every",
           "start views of each test viewgrid (published --start_view): every (ours), avg "
           "(every second elevation and azimuth, 2), random (0), centre (1), adversarial (3: "
           "every view)");
    option("episode-pictures", "",
           "episode pictures (episode_<k>.png, episodes.md), chosen by rule: the test viewgrids "
           "whose final lookaround error from the centre start view is nearest lookaround's "
           "median there, nearest first, each beside the same episode under the heuristic of "
           "lowest average error; 0 to 64" +
               both(f.episode_pictures, q.episode_pictures));
    option("one-view-epochs", "",
           "epochs of one-view pretraining" + both(f.one_view_epochs, q.one_view_epochs));
    option("rnd-epochs", "",
           "epochs of rnd-actions training (and of each heuristic's own model)" +
               both(f.rnd_epochs, q.rnd_epochs));
    option("lookaround-epochs", "",
           "epochs of lookaround and lookaround+spl training, the shared warm-up included" +
               both(f.lookaround_epochs, q.lookaround_epochs));
    option("warmup-epochs", std::to_string(f.warmup_epochs),
           "lookaround epochs of random motion before the policy acts");
    option("policy-lr", num(tr.policy_lr), "learning rate of ACT and the critic");
    option("reward-scale", num(tr.loss.reward_scale),
           "scale of the -error reward (published --reward_scale)");
    option("reward", tr.loss.reward == training::RewardSignal::final_error ? "final" : "reduction",
           "what the policy is rewarded for: final (-error after the last glimpse, published) or "
           "reduction (each motion's error reduction)");
    option("advantage", advantage_name(tr.loss.advantage),
           "the policy gradient's baseline (published --baselineType): critic (r_t + V(s_t+1) - "
           "V(s_t), the published critic), average (the mean return of earlier training "
           "episodes, published --baselineType average; no critic), gae (GAE(lambda) on the "
           "critic) or monte-carlo (R_t - V(s_t))");
    option("gae-lambda", num(tr.loss.gae_lambda),
           "lambda of --advantage gae, 0 (= critic) to 1 (= monte-carlo)");
    option("motion-cost", tr.loss.motion_cost.name(),
           "what each motion costs, subtracted from its reward: none, uniform[:s], "
           "azimuth-dear[:s] (s per azimuth step, s/4 per elevation step) or elevation-dear[:s]; "
           "s in x1e-3 error per step of the commanded motion, default 1 (the paper's "
           "Discussion: embodiment-specific costs)");
    option("lr", num(tr.lr), "phase-2 learning rate (published --lr 1e-4)");
    option("entropy-coeff", num(tr.loss.entropy_coeff),
           "entropy bonus weight (published --lambda_entropy)");
    flag("no-act-elevation",
         "ACT and the critic do not see the elevation (published --actOnElev False)");
    flag("no-act-time",
         "ACT and the critic do not see the glimpse index (published --actOnTime False)");
    flag("act-azimuth",
         "ACT and the critic also see the azimuth, relative to the start view (published "
         "--actOnAzim True; heads one input wider)");
    flag("unknown-elevation",
         "the agent does not know its absolute elevation: the target is rolled in elevation to "
         "the start view too, and the elevation it sees is relative (published --knownElev "
         "False)");
    option("pole-prior", num(f.model.pole_prior),
           "subtracted from ACT's logit of every motion that ends on the top or bottom "
           "elevation, moving the policy away from the poles (the paper's Discussion; 0 = off, "
           "as published)");
    option("revisit-prior", num(f.model.revisit_prior),
           "subtracted from ACT's logit of every motion that would show the view the agent is "
           "on (clamped at the top or bottom row, or no motion) or the one its last motion came "
           "from (0 = off, as published)");
    option("precision", nn::to_string(f.model.precision),
           "fp32, or bf16: DECODE's up-convolutions multiply bf16-rounded operands with fp32 "
           "sums, about twice as fast where the CPU has AVX512_BF16 (emulated, not faster, "
           "elsewhere); weights, their gradients and checkpoints stay fp32");
    flag("bf16", "short for --precision bf16");
    flag("normalize-advantage", "divide advantages by their batch standard deviation");
    flag("sampled",
         "lookaround samples its motions at test time (default: greedy; published --greedy)");
    flag("no-sidekicks", "skip lookaround+spl (the reward and demonstration sidekicks)");
    flag("rnd-rewards",
         "also train lookaround+rnd-rewards, the reward sidekick's control: its bonus spread "
         "evenly over every view (the sidekicks paper's rnd-rewards; published "
         "create_spl_rew_scores.py --score_type 3 places random bumps instead)");
    flag("asymmetric-critic",
         "also train asymm-ac, lookaround whose critic also sees the whole viewgrid during "
         "training (the sidekicks paper's asymmetric actor-critic; published --critic_full_obs "
         "True)");
    option("reward-bonus", num(f.reward_sidekick.scale),
           "lookaround+spl-reward: extra reward for visiting a view of score 1 (published "
           "--reward_scale_expert)");
    option("reward-decay-every", std::to_string(f.reward_sidekick.decay_every),
           "lookaround+spl-reward: phase-2 epochs per halving of that reward (published "
           "--expert_rewards_decay; the paper halves it every 100-500 of its ~1000 epochs)");
    option("demo-start", "",
           "lookaround+spl-demo: t_sup (steps the demonstration leads) in its first epoch, 0 to "
           "T - 1 (default " +
               (f.demo_start >= 0 ? std::to_string(f.demo_start) : "T - 1") +
               ", published --T_sup T - 1)");
    option("demo-drop-every", "",
           "lookaround+spl-demo: epochs per drop of t_sup by one (default " +
               (f.demo_drop_every > 0 ? std::to_string(f.demo_drop_every)
                                      : "often enough to reach 0 within the run") +
               "; published --hybrid_schedule)");
    flag("own-baseline-models",
         "large-action, peek-saliency and horizon-sweep each train their own model with their "
         "motions instead of running on the rnd-actions model");
    flag("no-transfer", "skip the transfer tasks (the paper's Table 1)");
    flag("gan-refine",
         "after every stage, train a pix2pix per agent (lookaround, rnd-actions) on its final "
         "reconstructions and write gan_*.png and gan.md (the paper's Fig. 5; it refines at "
         "--glimpses 6)");
    option("gan-epochs", "",
           "--gan-refine: pix2pix epochs (default " + std::to_string(f.gan.epochs) + ", --quick " +
               std::to_string(quick_.gan.epochs) + ")");
    option("gan-train", "",
           "--gan-refine: training viewgrids it learns from, 0 = all (default " +
               std::to_string(f.gan.train_items) + ")");
    option("val-starts", std::to_string(tr.val_starts),
           "seeded start views per validation viewgrid (0 = every one)");
    option("forget-bias", tr.memory_forget_bias ? num(*tr.memory_forget_bias) : "off",
           "forget-gate bias the LSTM's re-drawn memory starts phase 2 with, or off (published)");
    option("micro-batches", "0",
           "pieces each training batch is cut into, each with its own BatchNorm statistics (0: "
           "the whole batch at once); needed under mpirun -np K > 1, and results then do not "
           "depend on K");
    option("stopping", "",
           "after the evaluation, fit an error head on lookaround and evaluate it stopping at "
           "the first glimpse whose estimated error is <= each threshold (x1000, e.g. 4,6,8; or "
           "auto: from the fixed-T lookaround's errors), T_max = the evaluation's glimpses; "
           "writes stopping.md, stopping.json, stopping.png (the paper's Discussion)");
    option("model", f.completion_model,
           "the completion model every method trains: 2019 (the paper's network) or mae (a "
           "masked-autoencoder transformer with AME's attention-entropy glimpses as one more "
           "row; docs/masked_completion_model.md)");
    flag("quiet", "no progress output");
    declared_ = true;
  }

  CLI::App& app_;
  experiment::ExperimentSettings full_, quick_;
  std::map<std::string, std::string> text_;  ///< every valued flag, as text
  std::map<std::string, bool> on_;           ///< every switch
  std::vector<std::string> own_;             ///< the program's own flags
  bool declared_ = false;                    ///< the experiment's flags are declared
};

}  // namespace lookaround::adapters
