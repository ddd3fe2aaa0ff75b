// Evaluation throughput: the paper's protocol (every start view of every viewgrid, T = 4,
// sun360, batches of 64, seen views pasted) with the learned policy and with random motion, on
// an untrained model (speed does not depend on the weights). Prints
//   eval_learned_episodes_per_second <median>
//   eval_random_episodes_per_second <median>
//   eval_learned_bf16_episodes_per_second <median>   (with --bf16, DECODE in bf16, same run)
// The default runs evaluate 7 multi-glimpse methods x 4,096 episodes; this is their unit.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lookaround/core/parallel.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/policies/learned_policy.hpp>
#include <string>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;
using G = sun360;
using Clock = std::chrono::steady_clock;

namespace {

template <class Policy>
double episodes_per_second(model::LookAroundModel<G, paper_actions, float>& m,
                           const ViewgridBatch<G, std::uint8_t>& grids,
                           const std::array<double, G::channels>& mean, Policy policy,
                           int repeats) {
  evaluation::EvaluationOptions o;
  o.episode_length = 4;
  const double episodes = static_cast<double>(grids.size()) * G::views;
  evaluation::evaluate_errors(m, grids, mean, policy, o);  // warm-up: buffers reach their size
  std::vector<double> rates;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    evaluation::evaluate_errors(m, grids, mean, policy, o);
    rates.push_back(episodes / bench::seconds_since(t0));
  }
  return bench::median(rates);
}
}  // namespace

int main(int argc, char** argv) {
  int repeats = 5, viewgrids = 16;
  bool bf16 = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::puts(
          "Usage: lookaround_bench_evaluation [--repeats N] [--viewgrids V] [--bf16]\n"
          "  Episodes per second of the evaluation protocol (sun360, T = 4, every start view of\n"
          "  V viewgrids, default 16 = 512 episodes), median of N timed passes (default 5).\n"
          "  --bf16: also the learned policy with DECODE's up-convolutions in bf16.");
      return 0;
    }
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--bf16") {
      bf16 = true;
    } else if (a == "--viewgrids" && i + 1 < argc) {
      viewgrids = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "lookaround_bench_evaluation: unknown argument %s (see --help)\n",
                   a.c_str());
      return 2;
    }
  }
  Rng rng(1);
  const auto grids = bench::random_viewgrids<G>(static_cast<std::size_t>(viewgrids), rng);
  std::array<double, G::channels> mean{};
  mean.fill(0.5);
  model::LookAroundModel<G, paper_actions, float> m;
  m.reset_parameters(rng);
  std::printf("eval_learned_episodes_per_second %.1f\n",
              episodes_per_second(m, grids, mean, policies::LearnedPolicy{}, repeats));
  std::printf("eval_random_episodes_per_second %.1f\n",
              episodes_per_second(m, grids, mean, policies::RandomPolicy{}, repeats));
  if (bf16) {
    model::ModelOptions o;
    o.precision = nn::Precision::bf16;
    model::LookAroundModel<G, paper_actions, float> b(o);
    Rng same(1);
    b.reset_parameters(same);
    std::printf("eval_learned_bf16_episodes_per_second %.1f\n",
                episodes_per_second(b, grids, mean, policies::LearnedPolicy{}, repeats));
  }
  std::printf("threads %d\n", thread_count());
  return 0;
}
