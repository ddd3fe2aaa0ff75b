// ModelOptions: the switches of the published network an experiment may change (what ACT and
// the critic see, the frame, initialisation), and which parts of it a step computes.
#pragma once

#include "lookaround/nn/init.hpp"
#include "lookaround/nn/precision.hpp"

namespace lookaround::model {

/// Switches of the published network that an experiment may want to change.
struct ModelOptions {
  /// The published code L1-normalises h before DECODE (F.normalize(h, p=1)).
  bool normalize_decoder_input = true;
  /// Logits are divided by this before the softmax (the published explorationFactor + 1).
  double temperature = 1.0;
  /// Initialisation of weights: Xavier as published, or PyTorch's defaults.
  nn::Init init = nn::Init::xavier;
  /// Keep ACT's and the critic's gradients out of the LSTM (the published code lets them in).
  bool detach_policy_input = false;
  /// What ACT and the critic see besides h and the motion (the published actOnElev and
  /// actOnTime, both on). Off feeds a zero in that column: it then adds nothing and its weights
  /// get no gradient, the network of one without that input (a 128x259 published ACT loads so).
  bool act_on_elevation = true;
  bool act_on_time = true;
  /// ACT and the critic also see the azimuth (the published actOnAzim, off): one more input
  /// column, so the heads' first layers are 128x261 and a checkpoint of the other setting is
  /// refused. The azimuth is the agent's, relative to the start view as the target is (the
  /// proprioception's fourth column), since the absolute one is unknown to it and would mean
  /// nothing in the frame it predicts in; the published code feeds the absolute index.
  bool act_on_azimuth = false;
  /// Asymmetric actor-critic (the published critic_full_obs, off; the sidekicks paper's
  /// asymm-ac): the critic also sees the whole viewgrid, in the target's frame, through
  /// CriticFuse ("critic_fuse.*", part of Part::critic), its input [h, d_elev, d_azim, elevation,
  /// azimuth, t, 256 panorama features] as published. Only training computes the critic, so
  /// only training pays for the panorama (encode_panorama, once per episode).
  bool critic_full_observation = false;
  /// Whether the agent knows its absolute elevation (the published knownElev, on). Off, it is
  /// treated like the azimuth: the model predicts the viewgrid rolled in elevation too, so that
  /// the start view is elevation 0 of its frame, and the proprioception's (and ACT's) elevation
  /// is relative to the start. The model holds it because every consumer reaches the env through
  /// a model (rollout::Rollout::run hands it to the env; the one-view tables read it), and the
  /// frame is the model's: its weights predict in it.
  bool known_elevation = true;
  /// A prior that moves the agent away from the poles (the paper's Discussion: such priors gave
  /// its method consistent gains; not in the published code). This is subtracted from the
  /// logit of every motion that ends on the top or bottom elevation, before the softmax, so
  /// the policy, its log-probabilities and its entropy are all of the shifted logits. 0 is
  /// off; it needs the absolute elevation (known_elevation) and at least 3 elevations.
  double pole_prior = 0.0;
  /// A prior against wasted glimpses (not in the paper or the published code): subtracted from
  /// the logit of every motion that would show the agent the view it is on (a motion clamped
  /// to none at the top or bottom row, or no motion) or the view its last motion came from, as
  /// the pole prior is. The objects policies of two seeds spent 6-9 % of their later glimpses
  /// so (docs/experiments/revisit-prior.md). 0 is off; it needs the absolute elevation
  /// (known_elevation).
  double revisit_prior = 0.0;
  /// What DECODE's up-convolutions multiply in: fp32, or bf16 operands with fp32 sums
  /// (nn/precision.hpp), twice the multiply-adds per instruction on AVX512_BF16 CPUs. The
  /// weights stay fp32, so checkpoints do not depend on it. Not in the published code.
  nn::Precision precision = nn::Precision::fp32;
  /// What SENSE's convolutions after the first multiply in at inference steps
  /// (StepParts::keep_caches off: the deployed Agent, evaluation): bf16 operands with fp32 sums
  /// take the batch-1 glimpse's costliest layers at twice the multiply-adds per instruction
  /// (AVX512_BF16; emulated elsewhere). Training steps always run them in fp32, so this changes
  /// neither the training nor the checkpoints; the policy's logits move by bf16's rounding
  /// (docs/speed.md). Not in the published code.
  nn::Precision act_precision = nn::Precision::fp32;
};

/// Which outputs a step computes: deployment skips DECODE, one-view pretraining skips ACT.
struct StepParts {
  bool decode = true;
  bool act = true;
  bool critic = true;
  /// Keep what backward_step needs. Off for inference (the deployed agent, evaluation): no
  /// layer copies its input or output into the step's caches, the same outputs, and
  /// backward_step refuses the step.
  bool keep_caches = true;
};

/// The groups of parameters, for freezing and per-group learning rates.
enum class Part { sense, fuse, aggregate, act, critic, decode };

}  // namespace lookaround::model
