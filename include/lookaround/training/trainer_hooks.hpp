// The trainer's sidekick hooks: the rollout's (rollout/hooks.hpp), named in training:: too.
#pragma once

#include "lookaround/rollout/hooks.hpp"

namespace lookaround::training {

using rollout::Imitation;
using rollout::NoImitation;
using rollout::NoRewardShaping;
using rollout::RewardShaper;

}  // namespace lookaround::training
