// Random viewgrids for the timing programs: speed does not depend on what the pixels show.
#pragma once

#include <cstddef>
#include <cstdint>
#include <lookaround/core/random.hpp>
#include <lookaround/viewgrid/viewgrid_batch.hpp>

namespace lookaround::bench {

/// n viewgrids of uniformly random bytes.
template <ViewgridGeometry G>
ViewgridBatch<G, std::uint8_t> random_viewgrids(std::size_t n, Rng& rng) {
  ViewgridBatch<G, std::uint8_t> grids(n);
  for (std::size_t k = 0; k < n * G::grid_size; ++k)
    grids.data()[k] = static_cast<std::uint8_t>(uniform_int(rng, 256));
  return grids;
}

}  // namespace lookaround::bench
