// The library in one include: everything that needs only Eigen and the standard library.
// Not included here: PNG/JPEG and the pictures built on it (lookaround/io/png.hpp,
// evaluation/error_plot.hpp, evaluation/convergence_plot.hpp, evaluation/episode_picture.hpp,
// sidekicks/sidekick_pictures.hpp; link lookaround::stb) and the optional adapters under
// lookaround/adapters/ (HDF5, OpenCV).
#pragma once

#include "lookaround/agent/agent.hpp"
#include "lookaround/core/parallel.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/data/native_format.hpp"
#include "lookaround/env/look_around_env.hpp"
#include "lookaround/evaluation/evaluator.hpp"
#include "lookaround/evaluation/results.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/io/image.hpp"
#include "lookaround/model/look_around_model.hpp"
#include "lookaround/objects/object_dataset.hpp"
#include "lookaround/objects/off_reader.hpp"
#include "lookaround/policies/horizon_sweep_policy.hpp"
#include "lookaround/policies/large_action_policy.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/policies/peek_saliency_policy.hpp"
#include "lookaround/policies/random_policy.hpp"
#include "lookaround/scenes/scene_dataset.hpp"
#include "lookaround/sidekicks/demonstration_policy.hpp"
#include "lookaround/sidekicks/demonstration_sidekick.hpp"
#include "lookaround/sidekicks/one_view_cache.hpp"
#include "lookaround/sidekicks/reward_sidekick.hpp"
#include "lookaround/training/trainer.hpp"
#include "lookaround/transfer/supervised_policy.hpp"
#include "lookaround/transfer/transfer_evaluator.hpp"
#include "lookaround/viewgrid/transforms.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"
