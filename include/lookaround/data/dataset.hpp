// Dataset: train / val / test splits of uint8 viewgrids with optional named label columns, as in
// the published HDF5 files. Both the scene and the object generators fill this type.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/viewgrid/transforms.hpp"
#include "lookaround/viewgrid/viewgrid_batch.hpp"

namespace lookaround {

/// One split: viewgrids and, per named label, one value per viewgrid.
/// Conventional label names: "category" (class index), "light" (light elevation class 0..3),
/// "surface_area" (normalised to [0, 1]).
template <ViewgridGeometry G>
struct DatasetSplit {
  ViewgridBatch<G, std::uint8_t> viewgrids;
  std::map<std::string, std::vector<float>> labels;

  std::size_t size() const { return viewgrids.size(); }
  bool has_label(const std::string& name) const { return labels.count(name) != 0; }
  const std::vector<float>& label(const std::string& name) const {
    auto it = labels.find(name);
    if (it == labels.end()) throw std::out_of_range("DatasetSplit: no label named '" + name + "'");
    return it->second;
  }
  /// Throws unless every label column has one value per viewgrid.
  void validate(const std::string& split_name) const {
    for (const auto& [name, values] : labels)
      if (values.size() != size())
        throw std::invalid_argument("DatasetSplit '" + split_name + "': label '" + name + "' has " +
                                    std::to_string(values.size()) + " values for " +
                                    std::to_string(size()) + " viewgrids");
  }
  /// A split holding the items at `indices`, labels included.
  DatasetSplit select(const std::vector<std::size_t>& indices) const {
    DatasetSplit out{viewgrids.select(indices), {}};
    for (const auto& [name, values] : labels) {
      auto& dst = out.labels[name];
      for (std::size_t i : indices) dst.push_back(values.at(i));
    }
    return out;
  }
};

/// Train, val and test splits of uint8 viewgrids with optional label columns.
template <ViewgridGeometry G>
struct Dataset {
  using geometry = G;
  DatasetSplit<G> train, val, test;
  /// Names of the "category" label's classes, index = class (may be empty).
  std::vector<std::string> category_names;

  /// Per-channel mean of the training split (the published preprocessing), in [0, 255].
  std::array<double, G::channels> mean() const { return channel_mean(train.viewgrids); }

  DatasetSplit<G>& split(const std::string& name) {
    if (name == "train") return train;
    if (name == "val") return val;
    if (name == "test") return test;
    throw std::out_of_range("Dataset: no split named '" + name + "' (train, val, test)");
  }
  const DatasetSplit<G>& split(const std::string& name) const {
    return const_cast<Dataset*>(this)->split(name);
  }
  void validate() const {
    train.validate("train");
    val.validate("val");
    test.validate("test");
  }
};

}  // namespace lookaround
