#include <catch2/catch.hpp>
#include <lookaround/adapters/cli11.hpp>

using namespace lookaround;

namespace cli11_test {
using experiment::ExperimentSettings;

ExperimentSettings quick_settings() {
  ExperimentSettings q;
  q.train.batch_size = 16;
  q.one_view_epochs = 1;
  q.rnd_epochs = 1;
  q.lookaround_epochs = 1;
  return q;
}

// The settings a command line gives (after the program name) to a program whose defaults are
// `full`.
ExperimentSettings parse(const std::string& line, int* seeds = nullptr,
                         const ExperimentSettings& full = {}) {
  CLI::App app("test", "test");
  adapters::ExperimentFlags flags(app, full, quick_settings());
  app.parse(line);
  if (seeds) *seeds = flags.seeds();
  return flags.settings();
}

std::string error_of(const std::string& line) {
  try {
    parse(line);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace cli11_test

using namespace cli11_test;

TEST_CASE("cli11: no flags give the defaults, --quick the quick settings", "[cli11]") {
  const ExperimentSettings d;
  const auto s = parse("");
  CHECK(s.train.seed == d.train.seed);
  CHECK(s.train.episode_length == d.train.episode_length);
  CHECK(s.train.batch_size == d.train.batch_size);
  CHECK(s.one_view_epochs == d.one_view_epochs);
  CHECK(s.train.lr == d.train.lr);
  CHECK(s.train.loss.advantage == training::Advantage::published);
  CHECK(s.train.memory_forget_bias == d.train.memory_forget_bias);
  CHECK_FALSE(s.rnd_rewards);
  CHECK(s.sidekicks);
  CHECK(s.out == d.out);
  const auto q = parse("--quick --seed 7 --rnd-epochs 3");
  CHECK(q.train.batch_size == 16);
  CHECK(q.one_view_epochs == 1);
  CHECK(q.rnd_epochs == 3);  // a flag wins over --quick
  CHECK(q.train.seed == 7);
}

TEST_CASE("cli11: the baseline of the policy gradient (published --baselineType)", "[cli11]") {
  CHECK(parse("--advantage average").train.loss.advantage == training::Advantage::average);
  CHECK(parse("--advantage monte-carlo").train.loss.advantage == training::Advantage::monte_carlo);
  const auto g = parse("--advantage gae --gae-lambda 0.5");
  CHECK(g.train.loss.advantage == training::Advantage::gae);
  CHECK(g.train.loss.gae_lambda == 0.5);
  CHECK(error_of("--advantage best").find("--advantage must be critic, average, gae") !=
        std::string::npos);
  CHECK(error_of("--gae-lambda 0.5").find("--gae-lambda needs --advantage gae") !=
        std::string::npos);
  CHECK(error_of("--advantage gae --gae-lambda 1.5").find("--gae-lambda must lie in 0 to 1") !=
        std::string::npos);
  for (const auto a : {training::Advantage::published, training::Advantage::average,
                       training::Advantage::gae, training::Advantage::monte_carlo})
    CHECK(adapters::ExperimentFlags::parse_advantage(
              adapters::ExperimentFlags::advantage_name(a)) == a);
}

TEST_CASE("cli11: what the agent knows and ACT sees (published knownElev, actOn*)", "[cli11]") {
  const auto d = parse("");
  CHECK(d.model.known_elevation);
  CHECK_FALSE(d.model.act_on_azimuth);
  CHECK(d.model.act_on_elevation);
  const auto s = parse("--unknown-elevation --act-azimuth --no-act-time");
  CHECK_FALSE(s.model.known_elevation);
  CHECK(s.model.act_on_azimuth);
  CHECK_FALSE(s.model.act_on_time);
  CHECK(s.model.act_on_elevation);
}

TEST_CASE("cli11: --precision (or --bf16) sets DECODE's precision, the program's default else",
          "[cli11]") {
  CHECK(parse("").model.precision == nn::Precision::fp32);
  CHECK(parse("--bf16").model.precision == nn::Precision::bf16);
  CHECK(parse("--precision bf16").model.precision == nn::Precision::bf16);
  CHECK(parse("--bf16 --precision bf16").model.precision == nn::Precision::bf16);
  CHECK(error_of("--precision fp16").find("--precision must be fp32 or bf16") == 0);
  CHECK(error_of("--bf16 --precision fp32").find("contradict") != std::string::npos);
  // A program whose default is bf16 (lookaround_modelnet) can still be asked for fp32.
  ExperimentSettings bf16_default;
  bf16_default.model.precision = nn::Precision::bf16;
  const auto with = [&](const std::string& line) {
    return parse(line, nullptr, bf16_default).model.precision;
  };
  CHECK(with("") == nn::Precision::bf16);
  CHECK(with("--precision fp32") == nn::Precision::fp32);
}

TEST_CASE("cli11: --episode-pictures, its rule in its help", "[cli11]") {
  CHECK(parse("").episode_pictures == ExperimentSettings{}.episode_pictures);
  CHECK(parse("--episode-pictures 0").episode_pictures == 0);
  CHECK(parse("--quick --episode-pictures 7").episode_pictures == 7);
  CHECK(error_of("--episode-pictures 65").find("--episode-pictures") != std::string::npos);
  CLI::App app("test", "test");
  adapters::ExperimentFlags flags(app, {}, quick_settings());
  CHECK(app.help().find("nearest lookaround's") != std::string::npos);
}

TEST_CASE("cli11: the revisit prior", "[cli11]") {
  CHECK(parse("").model.revisit_prior == 0);
  CHECK(parse("--revisit-prior 4").model.revisit_prior == 4);
  CHECK(error_of("--revisit-prior -1").find("--revisit-prior must be a finite number >= 0") == 0);
  CHECK(error_of("--revisit-prior 1 --unknown-elevation").find("needs the absolute elevation") !=
        std::string::npos);
}

TEST_CASE("cli11: the pole prior, a default of which gives way to an unknown elevation",
          "[cli11]") {
  CHECK(parse("").model.pole_prior == 0);
  CHECK(parse("--pole-prior 1.5").model.pole_prior == 1.5);
  CHECK(error_of("--pole-prior -1").find("--pole-prior must be a finite number >= 0") == 0);
  CHECK(error_of("--pole-prior 1 --unknown-elevation").find("needs the absolute elevation") !=
        std::string::npos);
  ExperimentSettings with_prior;  // as lookaround_sun360's defaults
  with_prior.model.pole_prior = 2;
  const auto settings_of = [&](const std::string& line) {
    CLI::App app("test", "test");
    adapters::ExperimentFlags flags(app, with_prior, quick_settings());
    app.parse(line);
    return flags.settings();
  };
  CHECK(settings_of("").model.pole_prior == 2);
  const auto unknown = settings_of("--unknown-elevation");
  CHECK_FALSE(unknown.model.known_elevation);
  CHECK(unknown.model.pole_prior == 0);
}

TEST_CASE("cli11: method rows and seeds", "[cli11]") {
  CHECK(parse("--rnd-rewards").rnd_rewards);
  CHECK(parse("--asymmetric-critic").asymmetric_critic);
  CHECK_FALSE(parse("").asymmetric_critic);
  CHECK(error_of("--rnd-rewards --no-sidekicks").find("--rnd-rewards") != std::string::npos);
  int seeds = 0;
  parse("--seeds 3", &seeds);
  CHECK(seeds == 3);
  CHECK(error_of("--seeds 0").empty());  // settings() does not read it
  CLI::App app("test", "test");
  adapters::ExperimentFlags flags(app, ExperimentSettings{}, quick_settings());
  app.parse(std::string("--seeds 0"));
  CHECK_THROWS_WITH(flags.seeds(), Catch::Contains("--seeds must lie in 1 to 100, got 0"));
}

TEST_CASE("cli11: --budgets lists Fig. S4's budgets", "[cli11]") {
  const auto budgets = [](const std::string& line) {
    CLI::App app("test", "test");
    adapters::ExperimentFlags flags(app, ExperimentSettings{}, quick_settings());
    app.parse(line);
    return flags.budgets();
  };
  CHECK(budgets("").empty());
  CHECK(budgets("--budgets 4,6,8") == std::vector<int>{4, 6, 8});
  CHECK(budgets("--budgets 8") == std::vector<int>{8});
  CHECK_THROWS_WITH(budgets("--budgets 4,1"), "--budgets must lie in 2 to 64, got 1");
  CHECK_THROWS_WITH(budgets("--budgets 4,x"), "--budgets needs an integer, got 'x'");
  CHECK_THROWS_WITH(budgets("--budgets 4,4"), "--budgets names T = 4 twice");
  CHECK_THROWS_WITH(budgets("--budgets 4,6 --glimpses 6"), Catch::Contains("drop --glimpses"));
  CHECK_THROWS_WITH(budgets("--budgets 4,6 --seeds 2"), Catch::Contains("do not combine"));
}

TEST_CASE("cli11: a program's default t_sup gives way to a smaller --glimpses", "[cli11]") {
  ExperimentSettings full;
  full.demo_start = 2;  // lookaround_modelnet's
  const auto demo_start = [&](const std::string& line) {
    return parse(line, nullptr, full).demo_start;
  };
  CHECK(demo_start("") == 2);
  CHECK(demo_start("--glimpses 2") == 1);
  CHECK(demo_start("--glimpses 6") == 2);
  CHECK(demo_start("--demo-start 0") == 0);
  CHECK(parse("").demo_start == -1);  // unset stays unset: T - 1 when the stage starts
}

TEST_CASE("cli11: --model picks the completion model, 2019 unless given", "[cli11]") {
  CHECK(parse("").completion_model == "2019");
  CHECK(parse("--model mae").completion_model == "mae");
  CHECK(error_of("--model vit") == "--model must be 2019 or mae, got 'vit'");
  // A program's bf16 DECODE (the objects recipe's) gives way; asked for, it is refused.
  ExperimentSettings bf16;
  bf16.model.precision = nn::Precision::bf16;
  CHECK(parse("", nullptr, bf16).model.precision == nn::Precision::bf16);
  CHECK(parse("--model mae", nullptr, bf16).model.precision == nn::Precision::fp32);
  CHECK(error_of("--model mae --bf16").find("runs in fp32") != std::string::npos);
}

TEST_CASE("cli11: bad values name their flag", "[cli11]") {
  CHECK(error_of("--glimpses 1") == "--glimpses must lie in 2 to 64, got 1");
  CHECK(error_of("--demo-start 4") == "--demo-start must lie in 0 to T - 1 = 3, got 4");
  CHECK(error_of("--glimpses 6 --demo-start 4").empty());  // T - 1 follows --glimpses
  CHECK(error_of("--lr fast") == "--lr needs a number, got 'fast'");
  CHECK(error_of("--eval-glimpses 3") == "--eval-glimpses must lie in T = 4 to 64, got 3");
  CHECK(error_of("--rnd-epochs -1").find("--rnd-epochs must lie in 0 to") == 0);
  CHECK(error_of("--micro-batches 5").find("micro_batches") != std::string::npos);
}

TEST_CASE("cli11: --help names every switch's published flag", "[cli11]") {
  CLI::App app("test", "test");
  adapters::ExperimentFlags flags(app, ExperimentSettings{}, quick_settings());
  const std::string help = app.help();
  for (const char* published :
       {"published --T)", "published --start_view", "published --actOnElev False",
        "published --actOnTime False", "published --baselineType", "published --lambda_entropy",
        "published --reward_scale_expert", "published --T_sup", "published --greedy",
        "published --actOnAzim True", "published --knownElev False",
        "published --critic_full_obs True"})
    CHECK_THAT(help, Catch::Contains(published));
  for (const char* flag : {"--advantage", "--gae-lambda", "--rnd-rewards", "--seeds", "--budgets",
                           "--glimpses", "--eval-glimpses", "--eval-starts"})
    CHECK_THAT(help, Catch::Contains(flag));
}
