// check_same_job: before any work, every process of a run must hold the same build, geometry and
// data; mismatched binaries or seeds under mpirun would otherwise train on garbage in silence.
#pragma once

#include <cstdint>
#include <string>

#include "lookaround/core/communicator.hpp"
#include "lookaround/core/fingerprint.hpp"
#include "lookaround/data/dataset.hpp"

namespace lookaround::experiment {

/// Throws on every process, naming the ranks whose build, geometry or data differ from rank 0's.
/// The build is told by the compiler version and the time this header was compiled.
template <ViewgridGeometry G>
void check_same_job(Communicator& comm, const Dataset<G>& data,
                    const ViewgridBatch<G, std::uint8_t>& test) {
  Fingerprint build, geometry, dataset;
  const std::string compiled = std::string(__VERSION__) + __DATE__ + __TIME__;
  build.bytes(compiled.data(), compiled.size());
  for (int x : {G::elevations, G::azimuths, G::height, G::width, G::channels})
    geometry.u64(static_cast<std::uint64_t>(x));
  for (const auto* b : {&data.train.viewgrids, &data.val.viewgrids, &test})
    dataset.bytes(b->data(), b->size() * static_cast<std::size_t>(G::grid_size));
  check_same(comm, build.value(), "build");
  check_same(comm, geometry.value(), "geometry");
  check_same(comm, dataset.value(), "dataset");
}

}  // namespace lookaround::experiment
