// The paper's training budget projected from this machine's measured step: phase-2 and phase-1
// iterations timed here (fp32 and bf16, ModelOptions::precision), the wall time of 1,000 epochs
// of 6,174 SUN360 viewgrids at batch 32 on one process, and over K = 1..64 ranks with the
// ordered reduce-scatter's exchange modelled as docs/mpi_scaling.md does (10 GbE, 100 Gb IB).
// With --cost-table: seconds per phase-2 iteration against view size, T and batch instead.
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <lookaround/core/parallel.hpp>
#include <map>
#include <string>
#include <support/peak_memory.hpp>
#include <utility>
#include <vector>

#include "cost_table.hpp"
#include "step_timer.hpp"

using namespace lookaround;
using bench::StepSpec;

namespace {

// docs/mpi_scaling.md's assumptions, none measured on a cluster: a rank's received bytes at the
// link's bandwidth (full duplex) plus 2 (K - 1) message rounds, and the sum in memory.
struct Network {
  const char* name;
  double bytes_per_second, seconds_per_message;
};
constexpr Network ethernet{"10 GbE", 1.2e9, 30e-6}, infiniband{"100 Gb IB", 12e9, 2e-6};
constexpr double memory_bytes_per_second = 6e9;

// docs/mpi_scaling.md's pieces: 4 up to 4 ranks, then one per rank, at least 2 episodes each
// (so from 32 ranks on the global batch grows past 32).
struct Layout {
  int ranks, pieces, piece_size, own;  // own: the pieces of the busiest rank
  int global_batch() const { return pieces * piece_size; }
  // What the busiest rank computes each step: its pieces (one pass when alone).
  std::pair<int, int> rank_work() const {
    return ranks == 1 ? std::pair{32, 0} : std::pair{own * piece_size, own};
  }
};
Layout layout(int k) {
  Layout l{k, k <= 4 ? 4 : k, 0, 0};
  l.piece_size = std::max(2, 32 / l.pieces);
  l.own = (l.pieces + k - 1) / k;
  return l;
}

// Seconds of one step's ordered reduce-scatter for the busiest rank, W values a piece.
double exchange_seconds(const Layout& l, double w, const Network& net) {
  if (l.ranks == 1) return 0.0;
  const double k = l.ranks, p = l.pieces, own = l.own;
  const double received = (p - own) * 4 * w / k + 4 * w * (k - 1) / k;
  const double summed = 4 * (p * w / k + own * w);  // its segment of each piece, after packing
  return received / net.bytes_per_second + 2 * (k - 1) * net.seconds_per_message +
         summed / memory_bytes_per_second;
}

// The machine's load (/proc/loadavg's 1-minute figure), printed beside the timings: the host is
// shared, and a figure only means something next to the load it was taken under.
std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string one;
  return f >> one ? one : std::string("unknown");
}

struct Options {
  int repeats = 3, epochs = 1000, phase1_epochs = 1000, train_viewgrids = 6174;
  bool cost_table = false;
  bench::CostTableOptions cost;
};

constexpr const char* usage =
    "usage: lookaround_bench_paper_scale [--repeats N] [--epochs E] [--phase1-epochs E]\n"
    "                                    [--train-viewgrids N]\n"
    "       lookaround_bench_paper_scale --cost-table [--cost-repeats N] [--views 32|64|both]\n"
    "                                    [--bf16]\n"
    "\n"
    "Default: times phase-2 (T=4, SENSE and FUSE frozen) and phase-1 (T=1) training iterations\n"
    "of sun360 in fp32 and bf16 (ModelOptions::precision), alternating, 1 warm-up then the\n"
    "median of --repeats (3), for the work of the busiest rank at K = 1..64 ranks (K = 1: the\n"
    "batch of 32 in one pass), and counts the values a step exchanges. It prints those\n"
    "MEASURED figures, then the PROJECTED wall time of --epochs (1000, the paper's) of\n"
    "--train-viewgrids (6174, SUN360's training split) at batch 32, phase 2 alone and with\n"
    "--phase1-epochs of one-view pretraining (1000: the paper trains 'all the models' 1000\n"
    "epochs and states no separate pretraining budget), on 10 GbE and 100 Gb InfiniBand,\n"
    "with the gradient exchange modelled as docs/mpi_scaling.md states (bandwidth, latency,\n"
    "the sum in memory). Validation passes are left out.\n"
    "\n"
    "--cost-table: seconds per phase-2 iteration (and per episode) over view size (32x32,\n"
    "64x64), T (4, 8) and batch (8..128), 1 warm-up then the median of --cost-repeats (2) per\n"
    "cell, fp32 (--bf16: ModelOptions::precision bf16).";

int int_value(int argc, char** argv, int& i, const std::string& flag) {
  if (i + 1 >= argc) {
    std::fprintf(stderr, "lookaround_bench_paper_scale: %s needs a value\n", flag.c_str());
    std::exit(2);
  }
  const int v = std::atoi(argv[++i]);
  if (v < 1) {
    std::fprintf(stderr, "lookaround_bench_paper_scale: %s must be >= 1\n", flag.c_str());
    std::exit(2);
  }
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::puts(usage);
      std::exit(0);
    } else if (a == "--repeats") {
      o.repeats = int_value(argc, argv, i, a);
    } else if (a == "--epochs") {
      o.epochs = int_value(argc, argv, i, a);
    } else if (a == "--phase1-epochs") {
      o.phase1_epochs = int_value(argc, argv, i, a);
    } else if (a == "--train-viewgrids") {
      o.train_viewgrids = int_value(argc, argv, i, a);
    } else if (a == "--cost-table") {
      o.cost_table = true;
    } else if (a == "--cost-repeats") {
      o.cost.repeats = int_value(argc, argv, i, a);
    } else if (a == "--bf16") {
      o.cost.precision = nn::Precision::bf16;
    } else if (a == "--views" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "32" && v != "64" && v != "both") {
        std::fprintf(stderr, "lookaround_bench_paper_scale: --views takes 32, 64 or both\n");
        std::exit(2);
      }
      o.cost.views32 = v != "64";
      o.cost.views64 = v != "32";
    } else {
      std::fprintf(stderr, "lookaround_bench_paper_scale: unknown argument %s (see --help)\n",
                   a.c_str());
      std::exit(2);
    }
  }
  return o;
}

// Measured seconds of the busiest rank's step, per (phase, precision, rank work).
struct Measured {
  std::map<std::pair<int, int>, double> seconds[2][2];  // [phase 1 / 2][fp32 / bf16]
  double width[2] = {0, 0};                             // values a piece, phase 1 / 2
};

Measured measure(const std::vector<int>& ranks, int repeats) {
  Measured m;
  std::vector<std::pair<int, int>> work;
  for (int k : ranks)
    if (std::find(work.begin(), work.end(), layout(k).rank_work()) == work.end())
      work.push_back(layout(k).rank_work());
  std::puts("## Measured on this machine (median seconds of one iteration, 1 warm-up)\n");
  std::puts("| phase | rank's work: batch (pieces) | fp32 s | bf16 s | fp32 / bf16 |");
  std::puts("|---|---|---:|---:|---:|");
  for (int phase = 2; phase >= 1; --phase)
    for (const auto& [batch, pieces] : work) {
      double s[2];
      for (int q = 0; q < 2; ++q) {  // fp32 then bf16 back to back: the same machine load
        StepSpec spec{.glimpses = phase == 2 ? 4 : 1,
                      .batch = batch,
                      .pieces = pieces,
                      .precision = q == 0 ? nn::Precision::fp32 : nn::Precision::bf16,
                      .repeats = repeats};
        const bench::StepTime t = bench::time_step<sun360>(spec);
        s[q] = m.seconds[phase - 1][q][{batch, pieces}] = t.seconds;
        if (t.width) m.width[phase - 1] = static_cast<double>(t.width);
      }
      std::printf("| %d (T = %d) | %d (%s) | %.4f | %.4f | %.2f |\n", phase, phase == 2 ? 4 : 1,
                  batch, pieces ? std::to_string(pieces).c_str() : "one pass", s[0], s[1],
                  s[0] / s[1]);
      std::fflush(stdout);
    }
  std::printf(
      "\nValues exchanged per piece (Communicator::reduce_pieces' width, counted): phase 2 "
      "%.0f (%.2f MB), phase 1 %.0f (%.2f MB)\n",
      m.width[1], 4e-6 * m.width[1], m.width[0], 4e-6 * m.width[0]);
  return m;
}

void project(const Measured& m, const Options& o, const std::vector<int>& ranks) {
  std::printf(
      "\n## Projected: %d epochs of %d viewgrids (phase 2, T = 4) plus %d of phase 1 (T = 1)\n"
      "compute per rank = the measured step above; exchange = docs/mpi_scaling.md's model\n"
      "(10 GbE 1.2 GB/s + 30 us a message, IB 12 GB/s + 2 us, sum at 6 GB/s); no validation\n",
      o.epochs, o.train_viewgrids, o.phase1_epochs);
  const char* names[2] = {"fp32", "bf16"};
  for (int q = 0; q < 2; ++q) {
    std::printf(
        "\n### %s\n\n| K | pieces x size (global batch) | iterations / epoch | phase-2 compute s "
        "| phase-2 exchange ms, 10 GbE / IB | phase-1 compute s | phase-1 exchange ms, 10 GbE "
        "/ IB | phase 2 h, 10 GbE / IB | phase 1 + 2 h, 10 GbE / IB | speed-up (1 + 2), 10 GbE "
        "/ IB |\n|---|---|---:|---:|---|---:|---|---|---|---|\n",
        names[q]);
    double alone = 0;
    for (int k : ranks) {
      const Layout l = layout(k);
      const double per_epoch = o.train_viewgrids / l.global_batch();
      const double c2 = m.seconds[1][q].at(l.rank_work()), c1 = m.seconds[0][q].at(l.rank_work());
      double h2[2], h1[2];
      double e2[2], e1[2];
      const Network nets[2] = {ethernet, infiniband};
      for (int n = 0; n < 2; ++n) {
        e2[n] = exchange_seconds(l, m.width[1], nets[n]);
        e1[n] = exchange_seconds(l, m.width[0], nets[n]);
        h2[n] = o.epochs * per_epoch * (c2 + e2[n]) / 3600;
        h1[n] = o.phase1_epochs * per_epoch * (c1 + e1[n]) / 3600;
      }
      if (k == 1) alone = h1[0] + h2[0];
      std::printf(
          "| %d | %d x %d (%d) | %.0f | %.4f | %.1f / %.1f | %.4f | %.1f / %.1f | %.2f / %.2f | "
          "%.2f / %.2f | %.1f / %.1f |\n",
          k, k == 1 ? 1 : l.pieces, k == 1 ? 32 : l.piece_size, l.global_batch(), per_epoch, c2,
          1e3 * e2[0], 1e3 * e2[1], c1, 1e3 * e1[0], 1e3 * e1[1], h2[0], h2[1], h1[0] + h2[0],
          h1[1] + h2[1], alone / (h1[0] + h2[0]), alone / (h1[1] + h2[1]));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::printf("threads %d, load average %s (2 cores)\n\n", thread_count(), load_average().c_str());
  if (o.cost_table) {
    bench::print_cost_table(o.cost);
  } else {
    const std::vector<int> ranks = {1, 2, 4, 8, 16, 32, 64};
    project(measure(ranks, o.repeats), o, ranks);
  }
  std::printf("\nload average at the end %s\n", load_average().c_str());
  std::printf("peak_memory_mib %.0f\n", bench::peak_memory_mib());
  return 0;
}
