// Bytes a phase-2 training step (sun360, T = 4, global batch 32 in --pieces pieces, SENSE and
// FUSE frozen) moves per rank over MPI: the ordered reduce-scatter PieceSteps::combine uses
// (Communicator::reduce_pieces) against the all-gather of every piece it replaced, at the real
// model's gradient size. Rank 0 prints, per exchange, the largest count over the ranks
//   ranks <K> pieces <P> values_per_piece <W>
//   step_new   sent <bytes> received <bytes>   (one real training iteration, counted)
//   step_old   sent <bytes> received <bytes>   (the same step with the old gather)
//   reduce_ms <x> gather_ms <x>                 (the gradient exchanges alone, median)
// and checks that both exchanges give the same bits. The times are this machine's (shared
// memory, oversubscribed ranks), not a network's: docs/mpi_scaling.md models those.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/training/trainer.hpp>
#include <string>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;
using G = sun360;
using Clock = std::chrono::steady_clock;

namespace {
// The largest value over the ranks, on every rank.
std::uint64_t largest(mpi::MpiCommunicator& world, std::uint64_t v) {
  std::uint64_t m = 0;
  MPI_Allreduce(&v, &m, 1, MPI_UINT64_T, MPI_MAX, world.comm());
  return m;
}
}  // namespace

int main(int argc, char** argv) {
  mpi::MpiSession session(argc, argv);
  return mpi::MpiSession::run([&] {
    int repeats = 5, pieces = 4;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help") {
        std::puts(
            "usage: mpirun -np K lookaround_bench_mpi_exchange [--pieces P] [--repeats R]\n"
            "  Bytes per rank of a phase-2 step's gradient exchange (sun360, B=32, T=4),\n"
            "  the ordered reduce-scatter against the all-gather of every piece.");
        return 0;
      }
      if (i + 1 >= argc)
        throw std::invalid_argument("lookaround_bench_mpi_exchange: " + a + " needs a value");
      if (a == "--pieces")
        pieces = std::max(1, std::atoi(argv[++i]));
      else if (a == "--repeats")
        repeats = std::max(1, std::atoi(argv[++i]));
      else
        throw std::invalid_argument("lookaround_bench_mpi_exchange: unknown flag " + a);
    }
    mpi::MpiCommunicator world;
    const auto p = static_cast<std::size_t>(pieces);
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

    // One real step, counted: its reduce_pieces and the loss terms' gather.
    world.barrier();
    world.reset_traffic();
    trainer.iteration(data.train, items, 0);
    const mpi::Traffic step = world.total_traffic();

    // What combine exchanges: every non-frozen gradient and every buffer.
    std::size_t width = 0;
    for (auto* q : m.parameters())
      if (!q->frozen) width += static_cast<std::size_t>(q->size());
    for (auto* b : m.buffers()) width += static_cast<std::size_t>(b->size());
    const auto range = world.range(p);
    std::vector<float> mine((range.second - range.first) * width), all(p * width), mean(width),
        old(width);
    for (std::size_t i = 0; i < mine.size(); ++i)  // values whose sums depend on the order
      mine[i] = std::ldexp(1.0f + static_cast<float>(i % 977) / 977.0f,
                           static_cast<int>((i * 7 + range.first) % 41) - 20);
    const double inv = 1.0 / static_cast<double>(p);
    std::vector<double> reduce_s, gather_s;
    mpi::Traffic reduce, gather;
    for (int r = 0; r < repeats; ++r) {
      world.barrier();
      auto t0 = Clock::now();
      world.reduce_pieces(std::span<const float>(mine), std::span<float>(mean), p, inv);
      reduce_s.push_back(bench::seconds_since(t0));
      reduce = world.last_traffic();
      world.barrier();
      // The old exchange: gather every piece, then every rank sums them in piece order.
      t0 = Clock::now();
      world.all_gather(std::span<const float>(mine), std::span<float>(all), p);
      sum_pieces(all.data(), p, width, std::span<float>(old), inv);
      gather_s.push_back(bench::seconds_since(t0));
      gather = world.last_traffic();
    }
    const bool same = std::memcmp(mean.data(), old.data(), width * sizeof(float)) == 0;
    const std::uint64_t differ = largest(world, same ? 0 : 1);
    // The old step: the same loss-terms gather, the gather of every piece for the reduce.
    const std::uint64_t new_sent = largest(world, step.sent),
                        new_received = largest(world, step.received),
                        old_sent = largest(world, step.sent - reduce.sent + gather.sent),
                        old_received =
                            largest(world, step.received - reduce.received + gather.received);
    if (world.root()) {
      std::printf("ranks %d pieces %zu values_per_piece %zu (%.2f MB of floats)\n", world.size(), p,
                  width, 4e-6 * static_cast<double>(width));
      std::printf("step_new sent %llu received %llu\n", static_cast<unsigned long long>(new_sent),
                  static_cast<unsigned long long>(new_received));
      std::printf("step_old sent %llu received %llu\n", static_cast<unsigned long long>(old_sent),
                  static_cast<unsigned long long>(old_received));
      std::printf("reduce_ms %.2f gather_ms %.2f (this machine, shared memory)\n",
                  1e3 * bench::median(reduce_s), 1e3 * bench::median(gather_s));
      std::printf("same_bits %s\n", differ == 0 ? "yes" : "NO");
    }
    return differ == 0 ? 0 : 1;
  });
}
