// Whole-iteration benchmark: one phase-2 training iteration (B = 32, T = 4, sun360, SENSE and
// FUSE frozen) and one act-only glimpse (batch 1, no DECODE). Prints
//   train_step_seconds <median>
//   act_step_ms <median>
//   train_step_bf16_seconds <median>   (with --bf16: DECODE's up-convolutions in bf16, same run)
//   act_step_bf16_ms <median>          (with --bf16: ModelOptions::act_precision bf16)
// plus the iteration's approximate GFLOP/s, the FP32 peak an FMA loop reaches on the same
// threads in the same process (measured, not quoted from a data sheet) and the share of it the
// iteration reaches, and the process's peak memory.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <lookaround/agent/agent.hpp>
#include <lookaround/core/parallel.hpp>
#include <lookaround/model/model_io.hpp>
#include <lookaround/training/trainer.hpp>
#include <string>
#include <support/fp32_peak.hpp>
#include <support/peak_memory.hpp>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;
using G = sun360;
using Clock = std::chrono::steady_clock;

namespace {

// Multiply-adds of one sample's forward pass through each part (published sun360 shapes).
struct Macs {
  double sense = 0, rest = 0;
};
Macs forward_macs() {
  Macs m;
  m.sense = 3.0 * 32 * 25 * 32 * 32 + 32.0 * 32 * 25 * 15 * 15 + 32.0 * 64 * 25 * 7 * 7 +
            576.0 * 256 + 3 * 16 + 272.0 * 256 + 256.0 * 256;
  const double lstm = 512.0 * 1024;
  const double heads = 2 * (260.0 * 128 + 128.0 * 128) + 128.0 * 25 + 128.0;
  const double decode =
      256.0 * 1024 + 64.0 * 256 * 25 * 4 * 4 + 256.0 * 128 * 25 * 8 * 8 + 128.0 * 96 * 25 * 16 * 16;
  m.rest = lstm + heads + decode;
  return m;
}

// Iterations before the timed ones. The first sizes the buffers; the next two still ran 4 to 9 %
// slower than every later one (0.385, 0.385, 0.370 s against 0.351 to 0.378 for the next 27 at
// c2fb9fd), as glibc raises its mmap threshold only after large blocks are freed, so early
// iterations map and fault in fresh pages. A training run does thousands of iterations.
constexpr int warm_up = 3;
bool trace = false;  // --trace: every timed iteration's seconds on stderr

// The median time of `repeats` training iterations on data, after warm_up untimed ones.
double time_iterations(const Dataset<G>& data, nn::Precision precision, int repeats) {
  Rng rng(1);
  model::ModelOptions mo;
  mo.precision = precision;
  model::LookAroundModel<G, paper_actions, float> m(mo);
  m.reset_parameters(rng);
  training::TrainOptions o;
  o.progress = false;
  training::Trainer<G> trainer(m, o);
  trainer.set_mean(data.mean());
  std::vector<std::size_t> items(32);
  for (std::size_t i = 0; i < 32; ++i) items[i] = i;
  for (int w = 0; w < warm_up; ++w) trainer.iteration(data.train, items, 0);
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    trainer.iteration(data.train, items, 0);
    seconds.push_back(bench::seconds_since(t0));
    if (trace)
      std::fprintf(stderr, "%s iteration %.4f s\n", nn::to_string(precision), seconds.back());
  }
  return bench::median(seconds);
}
}  // namespace

int main(int argc, char** argv) {
  int repeats = 7;
  bool measure_peak = true, bf16 = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::puts(
          "usage: lookaround_bench_train_step [--repeats N] [--no-peak] [--bf16] [--trace]\n"
          "  Times one training iteration (B=32, T=4, sun360; the median of N, default 7,\n"
          "  after 3 untimed) and one act-only glimpse.\n"
          "  --bf16: also times the iteration with DECODE's up-convolutions in bf16, in the\n"
          "  same process, alternating with fp32 so both see the same machine load, and the\n"
          "  act-only glimpse with SENSE's convolutions in bf16 (ModelOptions::act_precision)\n"
          "  --no-peak: skip the FP32 peak's FMA loop (e.g. under valgrind, which runs it for\n"
          "  many minutes)\n"
          "  --trace: print every timed iteration's seconds to stderr");
      return 0;
    }
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--no-peak") {
      measure_peak = false;
    } else if (a == "--trace") {
      trace = true;
    } else if (a == "--bf16") {
      bf16 = true;
    } else {
      std::fprintf(stderr, "lookaround_bench_train_step: unknown argument %s (see --help)\n",
                   a.c_str());
      return 2;
    }
  }
  Rng rng(1);
  Dataset<G> data;
  data.train.viewgrids = bench::random_viewgrids<G>(32, rng);
  // With --bf16, rounds of fp32 and bf16 alternate and each keeps its best round's median, so
  // a burst of load on the shared machine falls on both alike.
  const int rounds = bf16 ? 3 : 1, per_round = bf16 ? std::max(1, repeats / 2) : repeats;
  double step = 1e30, step_bf16 = 1e30;
  for (int r = 0; r < rounds; ++r) {
    step = std::min(step, time_iterations(data, nn::Precision::fp32, per_round));
    if (bf16)
      step_bf16 = std::min(step_bf16, time_iterations(data, nn::Precision::bf16, per_round));
  }
  using Model = model::LookAroundModel<G, paper_actions, float>;
  Model m;
  m.reset_parameters(rng);
  model::ModelOptions act_bf16;
  act_bf16.act_precision = nn::Precision::bf16;
  Model mb(act_bf16);
  model::copy_weights(m, mb);

  // Act-only glimpse, batch 1, evaluation mode.
  const nn::Tensor<float> view = nn::Tensor<float>::Random(1, G::view_size);
  nn::Tensor<float> pro(1, 3);
  pro << 0, 0, 1;
  // A glimpse takes ~0.1 ms: 200 to warm up, then the median of 2000 (0.2 s), so a burst of
  // load on the shared machine moves it little.
  const auto act_median_ms = [&](Model& model) {
    model.set_training(false);
    Model::StepCache c;
    auto state = model.zero_state(1);
    std::vector<double> act_ms;
    for (int r = 0; r < 2200; ++r) {
      const auto t0 = Clock::now();
      model.step(view, pro, 1, state, c,
                 {.decode = false, .act = true, .critic = false, .keep_caches = false});  // Agent's
      if (r >= 200) act_ms.push_back(1e3 * bench::seconds_since(t0));
    }
    return bench::median(act_ms);
  };
  // With --bf16, eight rounds of fp32 and of act_precision bf16 alternate (the host's phases
  // move a glimpse by 10-50 % within seconds), each keeping its best.
  double act = 1e30, act_bf16_ms = 1e30;
  for (int r = 0; r < (bf16 ? 8 : 1); ++r) {
    act = std::min(act, act_median_ms(m));
    if (bf16) act_bf16_ms = std::min(act_bf16_ms, act_median_ms(mb));
  }

  const Macs macs = forward_macs();
  // Forward of everything for T glimpses; backward (about twice the forward) of all but the
  // frozen SENSE and FUSE.
  const double flops = 2.0 * 32 * 4 * (macs.sense + macs.rest + 2 * macs.rest);
  std::printf("train_step_seconds %.4f\n", step);
  std::printf("act_step_ms %.4f\n", act);
  if (bf16) {
    std::printf("train_step_bf16_seconds %.4f\n", step_bf16);
    std::printf("bf16_speedup %.3f\n", step / step_bf16);
    std::printf("act_step_bf16_ms %.4f\n", act_bf16_ms);
    if (!nn::bf16_hardware())
      std::printf("bf16_note this build has no AVX512_BF16: bf16 is emulated in fp32\n");
  }
  const double peak = measure_peak ? bench::measured_fp32_peak_gflops() : 0.0;
  std::printf("train_step_gflops %.1f\n", flops / step * 1e-9);
  if (measure_peak) {
    std::printf("fp32_peak_gflops %.1f\n", peak);
    std::printf("share_of_peak %.3f\n", flops / step * 1e-9 / peak);
  }
  std::printf("peak_memory_mib %.0f\n", bench::peak_memory_mib());
  std::printf("threads %d\n", thread_count());
  return 0;
}
