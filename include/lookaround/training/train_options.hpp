// TrainOptions: everything a training run is made with (T, batch, epochs, rates, loss,
// validation), and check_options, the one place they are checked against a geometry.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/geometry/geometry.hpp"
#include "lookaround/training/actor_critic_loss.hpp"

namespace lookaround::training {

/// Everything a training run is made with: T, batch, epochs, rates, loss, validation.
struct TrainOptions {
  int episode_length = 4;  ///< T glimpses (1 = one-view pretraining)
  int batch_size = 32;
  int epochs = 10;
  double lr = 1e-4;
  double policy_lr = 0.0;  ///< learning rate of ACT and the critic; 0 = lr
  double weight_decay = 1e-6;
  double max_grad_norm = 10.0;
  bool freeze_sense_fuse = true;  ///< phase 2 freezes SENSE and FUSE (ignored when T = 1)
  LossOptions loss;
  std::uint64_t seed = 1;
  /// 0: each step runs its whole batch in one pass (one process only). k >= 1: each step cuts
  /// its batch into k equal pieces (the unit a Communicator spreads over processes), each run
  /// with its own random stream and its own BatchNorm batch statistics; their gradients are
  /// averaged in piece order. Results then depend on k, never on the number of processes.
  int micro_batches = 0;
  std::size_t max_val_items = 0;  ///< validate on at most this many viewgrids (0 = all)
  /// Validation episodes per viewgrid: 1 = one seeded start each, k > 1 = k seeded starts, 0 =
  /// every allowed start view (the evaluator's protocol at N*M times the cost). With one start,
  /// 64 scenes' mean moved by ~0.3 x1000 between two equally good policies (measured): as much
  /// as the gaps the best epoch is chosen on.
  int val_starts = 1;
  /// Phase 2 curriculum: the first this many epochs move at random (DECODE and the LSTM learn to
  /// use several glimpses, the critic its values) before the learned policy takes over; without
  /// it the policy can settle on motions that only look better to an untrained decoder.
  int random_warmup_epochs = 0;
  /// A fresh phase 2 (T > 1, no epochs done) first re-draws the LSTM's recurrent weights and
  /// forget gate with this forget-gate bias (empty: keeps them, as published). One-view
  /// pretraining gives them no gradient and weight decay takes them to zero, so every unit
  /// starts phase 2 keeping half its cell per glimpse and the first glimpses fade.
  std::optional<double> memory_forget_bias;
  /// Elevations episodes may start at (empty: any view); azimuths are always uniform.
  std::vector<int> start_elevations;
  bool greedy_validation = false;
  std::filesystem::path run_dir;  ///< where metrics.csv and checkpoints go (empty: nowhere)
  std::string label = "train";    ///< names the files: `<label>.csv`, `<label>_best.ckpt`, ...
  bool progress = true;
};

/// Throws unless options.micro_batches is 0 or cuts the batch into equal pieces of at least 2.
inline void check_micro_batches(const TrainOptions& o) {
  if (o.micro_batches < 0 || (o.micro_batches > 0 && (o.batch_size % o.micro_batches != 0 ||
                                                      o.batch_size / o.micro_batches < 2)))
    throw std::invalid_argument("micro_batches (" + std::to_string(o.micro_batches) +
                                ") must divide batch_size (" + std::to_string(o.batch_size) +
                                ") into pieces of at least 2 (BatchNorm)");
}

/// Throws std::invalid_argument naming the first option of `o` outside its range for
/// geometry G: the one place TrainOptions are checked (the Trainer, the Experiment and the
/// example programs' flags all call it, so a bad value stops a run before any work).
template <ViewgridGeometry G>
void check_options(const TrainOptions& o) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("Trainer: " + what);
  };
  if (o.episode_length < 1) fail("episode_length must be >= 1");
  if (o.batch_size < 2) fail("batch_size must be >= 2 (BatchNorm)");
  check_micro_batches(o);
  // More seeded passes than a viewgrid has views repeats starts for nothing.
  if (o.val_starts < 0 || o.val_starts > G::views)
    fail("val_starts must lie in 0 (every start view) to " + std::to_string(G::views) +
         " (the views of a viewgrid), got " + std::to_string(o.val_starts));
  const auto& mc = o.loss.motion_cost;
  if (!(mc.azimuth >= 0 && mc.elevation >= 0 && std::isfinite(mc.azimuth) &&
        std::isfinite(mc.elevation)))
    fail("loss.motion_cost must be finite and >= 0, got azimuth " + std::to_string(mc.azimuth) +
         ", elevation " + std::to_string(mc.elevation));
  for (int e : o.start_elevations)
    if (e < 0 || e >= G::elevations)
      fail("start elevation " + std::to_string(e) + " outside 0.." +
           std::to_string(G::elevations - 1));
}

}  // namespace lookaround::training
