// Trainer options of the small training tests: T = 3, batches of 8 in `pieces` micro-batches,
// one epoch, every part trainable, quiet.
#pragma once

#include <lookaround/training/trainer.hpp>

namespace lookaround::testing {

inline training::TrainOptions toy_train_options(int pieces, int epochs = 1) {
  training::TrainOptions o;
  o.episode_length = 3;
  o.batch_size = 8;
  o.epochs = epochs;
  o.micro_batches = pieces;
  o.freeze_sense_fuse = false;
  o.progress = false;
  return o;
}

}  // namespace lookaround::testing
