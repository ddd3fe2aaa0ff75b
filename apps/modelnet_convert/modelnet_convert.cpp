// lookaround_modelnet_convert: renders ROOT/<category>/{train,test}/*.off into a dataset file of
// the modelnet geometry (6 x 10 grayscale views) with category, light and surface-area labels.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <lookaround/data/native_format.hpp>
#include <lookaround/objects/modelnet_folder.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

namespace {
constexpr const char* usage = R"(usage: lookaround_modelnet_convert ROOT OUTPUT [options]

Renders every mesh of a folder in ModelNet's layout, ROOT/<category>/{train,test}/*.off, into a
dataset file: OUTPUT ending in .h5 or .hdf5 is written as HDF5 in the published layout (when this
build has HDF5 support), any other name in lookaround's native format (load_native<modelnet>). Each object is
centred and scaled to the unit sphere, lit by one light at one of 2 azimuths x 4 elevations, and
rendered as 6 elevations x 10 azimuths of 32 x 32 grayscale views.

Categories come from the folder names (sorted; index = "category" label), splits from the
layout: test/ is the test split, a seeded share of each category's train/ becomes val.
Labels: "category", "light" (light elevation class, 0 = from below .. 3 = from above) and
"surface_area" (empty voxels next to the object's 50^3 voxelisation, / the dataset's largest).
A file that does not read as a mesh is reported and skipped; the run goes on.

options:
  --val-share F       share of each category's train files moved to val (default 0.05)
  --seed N            seed for the val choice and the lights (default 1)
  --max-per-split N   at most N files per category and split, for a quick trial (default all)
  --view-size 32|16   view size: 32 = the modelnet geometry, 16 = modelnet_16 (default 32)
  --quiet             no progress on stderr
  --help              this text

exit status: 0 on success (even with skipped files), 1 on bad usage or input, 2 if no mesh
could be converted.
)";

bool wants_hdf5(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  return ext == ".h5" || ext == ".hdf5";
}

template <class T>
bool parse_number(std::string_view s, T& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

template <lookaround::ViewgridGeometry G>
int run(const std::string& root, const std::string& output, lookaround::ModelNetFolderOptions opt,
        bool quiet) {
  std::size_t last = 0;
  if (!quiet)
    opt.settings.progress = [&last](std::size_t done, std::size_t total) {
      // About a hundred updates however many files.
      if (done == total || done - last >= std::max<std::size_t>(1, total / 100)) {
        std::fprintf(stderr, "\rrendering %zu / %zu meshes", done, total);
        if (done == total) std::fputc('\n', stderr);
        last = done;
      }
    };
  const auto result = lookaround::convert_modelnet_folder<G>(root, opt);
  const auto& d = result.dataset;
  const std::size_t converted = d.train.size() + d.val.size() + d.test.size();
  std::fprintf(stderr,
               "converted %zu of %zu files in %zu categories: train %zu, val %zu, test %zu\n",
               converted, result.files_found, d.category_names.size(), d.train.size(), d.val.size(),
               d.test.size());
  if (!result.skipped.empty()) {
    std::fprintf(stderr, "skipped %zu files:\n", result.skipped.size());
    for (const auto& s : result.skipped)
      std::fprintf(stderr, "  %s: %s\n", s.path.string().c_str(), s.reason.c_str());
  }
  if (converted == 0) {
    std::fprintf(stderr,
                 "lookaround_modelnet_convert: no mesh could be converted; nothing written\n");
    return 2;
  }
#ifdef LOOKAROUND_HAVE_HDF5
  if (wants_hdf5(output))
    lookaround::save_hdf5(output, d);
  else
    lookaround::save_native(output, d);
#else
  lookaround::save_native(output, d);
#endif
  std::fprintf(stderr, "wrote %s\n", output.c_str());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string_view> positional;
  lookaround::ModelNetFolderOptions opt;
  int view_size = 32;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](const char* name) -> std::string_view {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "lookaround_modelnet_convert: %s needs a value\n", name);
        std::exit(1);
      }
      return argv[++i];
    };
    auto bad = [&](std::string_view name, std::string_view v) {
      std::fprintf(stderr, "lookaround_modelnet_convert: bad value '%.*s' for %.*s\n",
                   static_cast<int>(v.size()), v.data(), static_cast<int>(name.size()),
                   name.data());
      return 1;
    };
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    } else if (a == "--val-share") {
      const std::string v(value("--val-share"));
      char* end = nullptr;
      opt.val_share = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(opt.val_share >= 0 && opt.val_share < 1)) return bad(a, v);
    } else if (a == "--seed") {
      const auto v = value("--seed");
      if (!parse_number(v, opt.seed)) return bad(a, v);
    } else if (a == "--max-per-split") {
      const auto v = value("--max-per-split");
      if (!parse_number(v, opt.max_per_split)) return bad(a, v);
    } else if (a == "--view-size") {
      const auto v = value("--view-size");
      if (!parse_number(v, view_size) || (view_size != 32 && view_size != 16)) return bad(a, v);
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a.size() > 1 && a.front() == '-') {
      std::fprintf(stderr, "lookaround_modelnet_convert: unknown option %s (see --help)\n",
                   argv[i]);
      return 1;
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) {
    std::fprintf(stderr, "lookaround_modelnet_convert: expected ROOT and OUTPUT (see --help)\n");
    return 1;
  }
  try {
    const std::string root(positional[0]), output(positional[1]);
#ifndef LOOKAROUND_HAVE_HDF5
    if (wants_hdf5(output))
      throw std::runtime_error(
          "this build has no HDF5 support (LOOKAROUND_WITH_HDF5=OFF): name "
          "the output something other than .h5 / .hdf5 for the native format");
#endif
    return view_size == 32 ? run<lookaround::modelnet>(root, output, opt, quiet)
                           : run<lookaround::modelnet_16>(root, output, opt, quiet);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookaround_modelnet_convert: %s\n", e.what());
    return 1;
  }
}
