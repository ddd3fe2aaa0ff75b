// Validation time: one Trainer::validate over 64 objects viewgrids x 8 seeded start views
// (T = 4, bf16 DECODE: the objects example's setting), on an untrained model (speed does not
// depend on the weights). Prints
//   validate_seconds <median of --repeats>
//   validate_value <the mean final error, to compare builds: it must not change>
// Every training epoch of the examples runs one; build two commits and run them in turn.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lookaround/training/trainer.hpp>
#include <string>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;
using G = modelnet;

int main(int argc, char** argv) {
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::printf(
          "usage: lookaround_bench_validation [--repeats N]\n"
          "  Times one validation pass (64 objects viewgrids x 8 starts, T = 4, bf16).\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  Rng rng(3);
  Dataset<G> data;
  data.train.viewgrids = bench::random_viewgrids<G>(32, rng);
  data.val.viewgrids = bench::random_viewgrids<G>(64, rng);
  model::ModelOptions mo;
  mo.precision = nn::Precision::bf16;
  model::LookAroundModel<G, paper_actions, float> m(mo);
  m.reset_parameters(rng);
  training::TrainOptions o;
  o.progress = false;
  o.val_starts = 8;
  training::Trainer<G> trainer(m, o);
  trainer.set_mean(data.mean());
  double value = trainer.validate(data.val);  // warm-up: buffers reach their size
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    value = trainer.validate(data.val);
    seconds.push_back(bench::seconds_since(t0));
  }
  std::printf("validate_seconds %.4f\n", bench::median(seconds));
  std::printf("validate_value %.9g\n", value);
}
