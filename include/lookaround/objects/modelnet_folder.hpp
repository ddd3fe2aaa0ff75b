// ModelNet folder conversion: ROOT/<category>/{train,test}/*.off rendered into a Dataset with
// a seeded validation share carved from train; bad files are skipped and reported, never fatal.
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "lookaround/core/shuffle.hpp"
#include "lookaround/objects/object_dataset.hpp"
#include "lookaround/objects/off_reader.hpp"

namespace lookaround {

/// How a ModelNet folder is converted (split, seed, categories).
struct ModelNetFolderOptions {
  double val_share = 0.05;        ///< share of each category's train files moved to val
  std::uint64_t seed = 1;         ///< picks the val files and draws the lights
  std::size_t max_per_split = 0;  ///< per category and split, 0 = all (quick trial runs)
  ObjectRenderSettings settings;
};

/// A file a conversion skipped, and why.
struct SkippedFile {
  std::filesystem::path path;
  std::string reason;
};

/// A converted ModelNet folder: its dataset and the files skipped.
template <ViewgridGeometry G>
struct ModelNetConversion {
  Dataset<G> dataset;
  std::vector<SkippedFile> skipped;
  std::size_t files_found = 0;  ///< every regular file under the category folders
};

namespace detail {
inline bool has_off_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".off";
}
// Regular files of a folder, sorted by name so every run sees the same order.
inline std::vector<std::filesystem::path> sorted_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}
// "<path>:<line>: what" -> "line <line>: what"; "<path>: what" -> "what".
inline std::string reason_without_path(const std::string& error, const std::filesystem::path& p) {
  const std::string prefix = p.string() + ":";
  if (error.compare(0, prefix.size(), prefix) != 0) return error;
  std::string rest = error.substr(prefix.size());
  if (!rest.empty() && std::isdigit(static_cast<unsigned char>(rest.front())))
    return "line " + rest;
  while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
  return rest;
}
}  // namespace detail

/// Converts a folder in ModelNet's layout. Categories are the sub-folders of `root` that hold a
/// train/ or test/ folder, in name order (index = "category" label, names in category_names).
/// In each category val_share of the train files (rounded, leaving at least one in train) move
/// to val, picked by a shuffle seeded with (seed, category). Files that are not .off or do not
/// read as a mesh are skipped with the reason. Labels: "category", "light" (elevation class of
/// the light, 0 = below .. 3 = above) and "surface_area" (voxel count / the dataset's largest).
template <ViewgridGeometry G>
ModelNetConversion<G> convert_modelnet_folder(const std::filesystem::path& root,
                                              const ModelNetFolderOptions& options = {}) {
  namespace fs = std::filesystem;
  if (!(options.val_share >= 0.0 && options.val_share < 1.0))
    throw std::invalid_argument("convert_modelnet_folder: val_share must be in [0, 1)");
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw std::runtime_error("convert_modelnet_folder: " + root.string() + " is not a folder");
  ModelNetConversion<G> out;
  std::vector<fs::path> categories;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory() && e.path().filename().string().front() != '.' &&
        (fs::is_directory(e.path() / "train") || fs::is_directory(e.path() / "test")))
      categories.push_back(e.path());
  std::sort(categories.begin(), categories.end());
  if (categories.empty())
    throw std::runtime_error("convert_modelnet_folder: " + root.string() +
                             " has no <category>/train or <category>/test folders");

  // (file, category) per split.
  std::vector<std::pair<fs::path, int>> lists[3];
  for (std::size_t c = 0; c < categories.size(); ++c) {
    out.dataset.category_names.push_back(categories[c].filename().string());
    for (const char* split : {"train", "test"}) {
      std::vector<fs::path> offs;
      for (const auto& f : detail::sorted_files(categories[c] / split)) {
        ++out.files_found;
        if (detail::has_off_extension(f))
          offs.push_back(f);
        else
          out.skipped.push_back({f, "not an .off file"});
      }
      if (options.max_per_split > 0 && offs.size() > options.max_per_split)
        offs.resize(options.max_per_split);
      if (std::string(split) == "test") {
        for (auto& f : offs) lists[2].emplace_back(f, static_cast<int>(c));
        continue;
      }
      // Seeded Fisher-Yates, then the first n_val go to val; both keep name order.
      std::size_t n_val = static_cast<std::size_t>(
          std::llround(options.val_share * static_cast<double>(offs.size())));
      if (!offs.empty()) n_val = std::min(n_val, offs.size() - 1);
      Rng rng = derived_rng(options.seed, (std::uint64_t{1} << 48) + c);
      const std::vector<std::size_t> order = shuffled_order(offs.size(), rng);
      std::vector<bool> to_val(offs.size(), false);
      for (std::size_t k = 0; k < n_val; ++k) to_val[order[k]] = true;
      for (std::size_t k = 0; k < offs.size(); ++k)
        lists[to_val[k] ? 1 : 0].emplace_back(offs[k], static_cast<int>(c));
    }
  }

  const std::size_t total = lists[0].size() + lists[1].size() + lists[2].size();
  std::size_t before = 0;
  for (int s = 0; s < 3; ++s) {
    const auto& list = lists[s];
    ObjectRenderSettings settings = options.settings;
    if (options.settings.progress)
      settings.progress = [&, before](std::size_t done, std::size_t) {
        options.settings.progress(before + done, total);
      };
    auto source = [&](std::size_t i, Rng&) {
      return std::pair<Mesh, int>(load_off(list[i].first), list[i].second);
    };
    ViewgridBatch<G, std::uint8_t> rendered;
    const auto records = render_objects<G>(list.size(), source, options.seed,
                                           static_cast<std::uint64_t>(s) << 40, settings, rendered);
    for (std::size_t i = 0; i < records.size(); ++i)
      if (!records[i].ok())
        out.skipped.push_back(
            {list[i].first, detail::reason_without_path(records[i].error, list[i].first)});
    out.dataset.split(s == 0   ? "train"
                      : s == 1 ? "val"
                               : "test") = object_split<G>(rendered, records);
    before += list.size();
  }
  normalize_surface_area(out.dataset);
  return out;
}

}  // namespace lookaround
