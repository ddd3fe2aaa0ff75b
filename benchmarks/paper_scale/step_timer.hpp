// Times training iterations of any geometry, T, batch, pieces and precision, and counts the
// values a step hands to the gradient exchange (Communicator::reduce_pieces' width).
#pragma once

#include <chrono>
#include <cstddef>
#include <lookaround/core/communicator.hpp>
#include <lookaround/training/trainer.hpp>
#include <span>
#include <support/random_viewgrids.hpp>
#include <support/timing.hpp>
#include <vector>

namespace lookaround::bench {

/// One process that, like LocalCommunicator, computes every piece, and records the width of
/// the last reduce_pieces: the W values per piece a multi-rank step would exchange.
class CountingCommunicator final : public TypedCommunicator<CountingCommunicator> {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override {}
  std::size_t exchanged_width() const { return width_; }

 private:
  friend class TypedCommunicator<CountingCommunicator>;
  template <class T>
  void gather(std::span<const T> mine, std::span<T> all, std::size_t pieces) {
    check_gather(mine, all, pieces);
    if (mine.data() != all.data()) std::copy(mine.begin(), mine.end(), all.begin());
  }
  template <class T>
  void reduce(std::span<const T> mine, std::span<T> out, std::size_t pieces, double scale) {
    check_reduce(mine, out, pieces);
    width_ = out.size();
    sum_pieces(mine.data(), pieces, out.size(), out, scale);
  }
  template <class T>
  void bcast(std::span<T>) {}
  std::size_t width_ = 0;
};

/// What one timing measures: a training iteration of `batch` episodes of T glimpses (T = 1 is
/// phase 1, the one-view pretraining; T > 1 phase 2 with SENSE and FUSE frozen), cut into
/// `pieces` pieces (0: one pass, as a single process trains).
struct StepSpec {
  int glimpses = 4;
  int batch = 32;
  int pieces = 0;
  nn::Precision precision = nn::Precision::fp32;
  int warmups = 1;
  int repeats = 3;
};

struct StepTime {
  double seconds = 0;     ///< median over the repeats
  std::size_t width = 0;  ///< values per piece in the exchange (0 when pieces = 0)
};

/// Builds a fresh model and trainer (seed 1) on `batch` random viewgrids and times spec's
/// iterations after its warm-ups (the first sizes every buffer).
template <ViewgridGeometry G>
StepTime time_step(const StepSpec& spec) {
  Rng rng(1);
  Dataset<G> data;
  data.train.viewgrids = random_viewgrids<G>(static_cast<std::size_t>(spec.batch), rng);
  model::ModelOptions mo;
  mo.precision = spec.precision;
  model::LookAroundModel<G, paper_actions, float> m(mo);
  m.reset_parameters(rng);
  training::TrainOptions o;
  o.progress = false;
  o.episode_length = spec.glimpses;
  o.batch_size = spec.batch;
  o.micro_batches = spec.pieces;
  CountingCommunicator comm;
  training::Trainer<G> trainer(m, o);
  trainer.set_communicator(comm);
  trainer.set_mean(data.mean());
  std::vector<std::size_t> items(static_cast<std::size_t>(spec.batch));
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = i;
  for (int w = 0; w < spec.warmups; ++w) trainer.iteration(data.train, items, 0);
  std::vector<double> seconds;
  for (int r = 0; r < spec.repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    trainer.iteration(data.train, items, 0);
    seconds.push_back(seconds_since(t0));
  }
  return {median(seconds), comm.exchanged_width()};
}

}  // namespace lookaround::bench
