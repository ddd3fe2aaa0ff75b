// Data-parallel training benchmark: phase-2 iterations (sun360, global batch 32 in 4 pieces,
// T = 4, SENSE and FUSE frozen) spread over the MPI ranks it runs on, with --threads worker
// threads per rank. Rank 0 prints
//   ranks <K> threads <n> iterations_per_second <x>
//   reduce_ms_per_iteration <x>   (the step's exchange: reduce_pieces of the gradients, buffers)
//   gather_ms_per_iteration <x>   (the exchange before it: every piece gathered, then summed;
//                                  lookaround_bench_mpi_exchange counts both's bytes)
//   allreduce_ms_10mb <x>         (MPI_Allreduce of 2.5 M floats, for comparison)
// Compare `mpirun -np 1 lookaround_bench_mpi --threads 2` with
//         `mpirun -np 2 lookaround_bench_mpi --threads 1`.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/core/parallel.hpp>
#include <lookaround/training/trainer.hpp>
#include <string>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;
using G = sun360;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  mpi::MpiSession session(argc, argv);
  return mpi::MpiSession::run([&] {
    int repeats = 5, threads = 1, pieces = 4;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help") {
        std::puts(
            "usage: mpirun -np K lookaround_bench_mpi [--threads N] [--repeats R] [--pieces P]\n"
            "  Times data-parallel phase-2 iterations (sun360, B=32, T=4) over K ranks.");
        return 0;
      }
      if (i + 1 >= argc)
        throw std::invalid_argument("lookaround_bench_mpi: " + a + " needs a value");
      if (a == "--threads")
        threads = std::max(1, std::atoi(argv[++i]));
      else if (a == "--repeats")
        repeats = std::max(1, std::atoi(argv[++i]));
      else if (a == "--pieces")
        pieces = std::max(1, std::atoi(argv[++i]));
      else
        throw std::invalid_argument("lookaround_bench_mpi: unknown flag " + a);
    }
    set_thread_count(threads);
    mpi::MpiCommunicator world;
    Rng rng(1);
    Dataset<G> data;
    data.train.viewgrids = bench::random_viewgrids<G>(32, rng);
    model::LookAroundModel<G, paper_actions, float> m;
    m.reset_parameters(rng);
    training::TrainOptions o;
    o.progress = false;
    o.micro_batches = pieces;
    training::Trainer<G> trainer(m, o);
    trainer.set_communicator(world);
    trainer.set_mean(data.mean());
    std::vector<std::size_t> items(32);
    for (std::size_t i = 0; i < 32; ++i) items[i] = i;
    trainer.iteration(data.train, items, 0);  // warm-up: buffers reach their size
    std::vector<double> step;
    for (int r = 0; r < repeats; ++r) {
      world.barrier();
      const auto t0 = Clock::now();
      trainer.iteration(data.train, items, 0);
      step.push_back(bench::seconds_since(t0));
    }
    // The step's exchange alone, and the one it replaced: every piece's non-frozen gradients
    // and buffers.
    std::size_t width = 0;
    for (auto* p : m.parameters())
      if (!p->frozen) width += static_cast<std::size_t>(p->size());
    for (auto* b : m.buffers()) width += static_cast<std::size_t>(b->size());
    const auto [lo, hi] = world.range(static_cast<std::size_t>(pieces));
    std::vector<float> mine((hi - lo) * width, 1.0f), all(static_cast<std::size_t>(pieces) * width),
        mean(width);
    std::vector<double> exchange, gather, reduce;
    std::vector<float> big(2'500'000, 1.0f), sum(big.size());
    for (int r = 0; r < repeats; ++r) {
      world.barrier();
      auto t0 = Clock::now();
      world.reduce_pieces(std::span<const float>(mine), std::span<float>(mean),
                          static_cast<std::size_t>(pieces), 1.0 / pieces);
      exchange.push_back(bench::seconds_since(t0));
      world.barrier();
      t0 = Clock::now();
      world.all_gather(std::span<const float>(mine), std::span<float>(all),
                       static_cast<std::size_t>(pieces));
      sum_pieces(all.data(), static_cast<std::size_t>(pieces), width, std::span<float>(mean),
                 1.0 / pieces);
      gather.push_back(bench::seconds_since(t0));
      world.barrier();
      t0 = Clock::now();
      MPI_Allreduce(big.data(), sum.data(), static_cast<int>(big.size()), MPI_FLOAT, MPI_SUM,
                    world.comm());
      reduce.push_back(bench::seconds_since(t0));
    }
    if (world.root()) {
      std::printf("ranks %d threads %d iterations_per_second %.3f\n", world.size(), threads,
                  1.0 / bench::median(step));
      std::printf("exchanged_floats_per_piece %zu (%zu pieces)\n", width,
                  static_cast<std::size_t>(pieces));
      std::printf("reduce_ms_per_iteration %.2f\n", 1e3 * bench::median(exchange));
      std::printf("gather_ms_per_iteration %.2f\n", 1e3 * bench::median(gather));
      std::printf("allreduce_ms_10mb %.2f\n", 1e3 * bench::median(reduce));
    }
    return 0;
  });
}
