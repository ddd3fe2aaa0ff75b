// The whole library in one include. Optional adapters (HDF5, OpenCV, MPI) have their own headers
// under lookaround/adapters/ and are not included here.
#pragma once

#include "lookaround/core/parallel.hpp"
#include "lookaround/core/random.hpp"
#include "lookaround/data/dataset.hpp"
#include "lookaround/env/look_around_env.hpp"
#include "lookaround/geometry/action_space.hpp"
#include "lookaround/geometry/geometry.hpp"
#include "lookaround/viewgrid/transforms.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"
