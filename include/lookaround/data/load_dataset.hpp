// load_dataset: a dataset file read by the format its extension names. The core reads native
// files (.lkd, any other extension); HDF5 files need adapters/hdf5.hpp's load_dataset_with_hdf5.
#pragma once

#include <filesystem>
#include <stdexcept>

#include "lookaround/data/dataset.hpp"
#include "lookaround/data/native_format.hpp"

namespace lookaround {

/// Whether `path` names an HDF5 file (.h5 or .hdf5), the published layout adapters/hdf5.hpp reads.
inline bool is_hdf5_path(const std::filesystem::path& path) {
  return path.extension() == ".h5" || path.extension() == ".hdf5";
}

/// Reads a dataset file of geometry G. Without the HDF5 adapter an .h5/.hdf5 file is refused by
/// name, with the CMake option that builds the adapter (the core needs Eigen and std alone);
/// every other file is read as a native one, whose loader checks the magic bytes and names the
/// file, so a garbled or foreign file is refused rather than misread. Throws std::runtime_error.
template <ViewgridGeometry G>
Dataset<G> load_dataset(const std::filesystem::path& path) {
  if (is_hdf5_path(path))
    throw std::runtime_error(path.string() +
                             ": HDF5 files need a build with -DLOOKAROUND_WITH_HDF5=ON");
  return load_native<G>(path);
}

}  // namespace lookaround
