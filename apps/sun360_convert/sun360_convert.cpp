// lookaround_sun360_convert: a folder of equirectangular panoramas in SUN360's layout
// (ROOT/<category>/*.jpg|png) -> a sun360 dataset file (native, or HDF5 when built with it).
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <lookaround/core/parallel.hpp>
#include <lookaround/core/random.hpp>
#include <lookaround/data/native_format.hpp>
#include <lookaround/io/png.hpp>
#include <lookaround/scenes/equirectangular.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif

using namespace lookaround;
namespace fs = std::filesystem;

namespace {

const char* usage =
    "usage: lookaround_sun360_convert [options] ROOT OUTPUT\n"
    "\n"
    "Turns equirectangular panoramas laid out as ROOT/<category>/*.jpg|*.jpeg|*.png into a\n"
    "dataset of sun360 viewgrids (4 elevations x 8 azimuths of 3 x 32 x 32 views, 60-degree\n"
    "camera). Categories are the sub-folder names in sorted order (label \"category\" = index).\n"
    "Each category is split train/val/test separately, in a seeded random order. Panoramas\n"
    "larger than 384 x 192 are first shrunk to it with an area filter. Files that cannot be read\n"
    "are reported on stderr and skipped; other files are ignored.\n"
    "\n"
    "OUTPUT ending in .h5 or .hdf5 is written as HDF5 in the published layout (if this build has\n"
    "HDF5 support); any other name gets lookaround's native format (load_native).\n"
    "\n"
    "options:\n"
    "  --split T,V,S   fractions for train, val, test (default 0.7,0.1,0.2; normalised)\n"
    "  --seed N        seed of the split (default 1)\n"
    "  --fov DEG       camera field of view in degrees (default 60)\n"
    "  --quiet         no progress lines\n"
    "  --help          this text\n"
    "\n"
    "exit status: 0 written (perhaps with skipped files), 1 error, 2 bad command line\n";

struct Options {
  fs::path root, output;
  double fractions[3] = {0.7, 0.1, 0.2};
  std::uint64_t seed = 1;
  double fov = 60.0;
  bool quiet = false;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double parse_number(const std::string& s, const char* what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty() || !std::isfinite(v))
    throw UsageError(std::string("bad ") + what + " '" + s + "'");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--split") {
      const std::string v = value();
      std::vector<double> f;
      std::size_t start = 0;
      for (std::size_t comma; (comma = v.find(',', start)) != std::string::npos; start = comma + 1)
        f.push_back(parse_number(v.substr(start, comma - start), "--split fraction"));
      f.push_back(parse_number(v.substr(start), "--split fraction"));
      if (f.size() != 3 || f[0] < 0 || f[1] < 0 || f[2] < 0 || f[0] + f[1] + f[2] <= 0)
        throw UsageError("--split needs three non-negative fractions T,V,S, got '" + v + "'");
      for (int k = 0; k < 3; ++k) o.fractions[k] = f[k] / (f[0] + f[1] + f[2]);
    } else if (a == "--seed") {
      const double s = parse_number(value(), "--seed");
      if (s < 0 || s != std::floor(s)) throw UsageError("--seed must be a whole number >= 0");
      o.seed = static_cast<std::uint64_t>(s);
    } else if (a == "--fov") {
      o.fov = parse_number(value(), "--fov");
      if (!(o.fov > 0 && o.fov < 180)) throw UsageError("--fov must be in (0, 180) degrees");
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2)
    throw UsageError("expected ROOT and OUTPUT, got " + std::to_string(positional.size()) +
                     " arguments");
  o.root = positional[0];
  o.output = positional[1];
  return o;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
bool is_image(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".jpg" || e == ".jpeg" || e == ".png";
}
bool wants_hdf5(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".h5" || e == ".hdf5";
}

struct Item {
  fs::path file;
  int category = 0, split = 0;
};

int run(const Options& o) {
  if (wants_hdf5(o.output)) {
#ifndef LOOKAROUND_HAVE_HDF5
    throw std::runtime_error("this build has no HDF5 support (LOOKAROUND_WITH_HDF5=OFF): write " +
                             o.output.string() + " with another extension to get a native file");
#endif
  }
  std::error_code ec;
  if (!fs::is_directory(o.root, ec))
    throw std::runtime_error("ROOT " + o.root.string() + " is not a folder");
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(o.root))
    if (e.is_directory()) folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  if (folders.empty())
    throw std::runtime_error("ROOT " + o.root.string() + " has no category folders");

  // Files per category, split per category so every split sees every category.
  std::vector<std::string> names;
  std::vector<Item> items;
  std::size_t ignored = 0;
  Rng rng(o.seed);
  for (std::size_t c = 0; c < folders.size(); ++c) {
    names.push_back(folders[c].filename().string());
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folders[c]))
      if (e.is_regular_file() && is_image(e.path()))
        files.push_back(e.path());
      else
        ++ignored;
    std::sort(files.begin(), files.end());
    for (std::size_t k = files.size(); k > 1; --k)
      std::swap(files[k - 1], files[uniform_index(rng, k)]);
    const std::size_t n = files.size();
    const auto n_val = static_cast<std::size_t>(std::lround(n * o.fractions[1]));
    const auto n_test =
        std::min(n - n_val, static_cast<std::size_t>(std::lround(n * o.fractions[2])));
    for (std::size_t k = 0; k < n; ++k)
      items.push_back({files[k], static_cast<int>(c), k < n_val ? 1 : k < n_val + n_test ? 2 : 0});
    if (n == 0)
      std::fprintf(stderr, "sun360_convert: warning: category '%s' has no images\n",
                   names.back().c_str());
  }
  if (items.empty())
    throw std::runtime_error("no .jpg, .jpeg or .png files under " + o.root.string());
  if (!o.quiet)
    std::fprintf(
        stderr, "sun360_convert: %zu panoramas in %zu categories%s\n", items.size(), names.size(),
        ignored ? (", " + std::to_string(ignored) + " other entries ignored").c_str() : "");

  // Convert in parallel; each thread keeps projectors for the panorama sizes it meets.
  const int work_w = recommended_panorama_width<sun360>(o.fov), work_h = work_w / 2;
  ViewgridBatch<sun360, std::uint8_t> all(items.size());
  std::vector<char> ok(items.size(), 0);
  std::atomic<std::size_t> done{0};
  std::mutex log;
  const std::size_t step = std::max<std::size_t>(1, items.size() / 20);
  parallel_for(
      0, static_cast<std::ptrdiff_t>(items.size()), [&](std::ptrdiff_t lo, std::ptrdiff_t hi, int) {
        std::map<std::pair<int, int>, std::unique_ptr<EquirectangularProjector<sun360>>> projectors;
        for (std::ptrdiff_t k = lo; k < hi; ++k) {
          const Item& it = items[static_cast<std::size_t>(k)];
          try {
            Image pano = read_panorama(it.file);
            if (pano.width > work_w && pano.height > work_h)
              pano = shrink_area(pano, work_w, work_h);
            auto& p = projectors[{pano.width, pano.height}];
            if (!p)
              p = std::make_unique<EquirectangularProjector<sun360>>(pano.width, pano.height,
                                                                     o.fov);
            p->project(pano, all, static_cast<std::size_t>(k));
            ok[static_cast<std::size_t>(k)] = 1;
          } catch (const std::exception& e) {
            std::lock_guard g(log);
            std::fprintf(stderr, "sun360_convert: skipping unreadable %s: %s\n",
                         it.file.string().c_str(), e.what());
          }
          const std::size_t d = ++done;
          if (!o.quiet && (d % step == 0 || d == items.size())) {
            std::lock_guard g(log);
            std::fprintf(stderr, "sun360_convert: %zu / %zu panoramas\n", d, items.size());
          }
        }
      });

  Dataset<sun360> data;
  data.category_names = names;
  std::size_t skipped = 0;
  for (int s = 0; s < 3; ++s) {
    std::vector<std::size_t> pick;
    std::vector<float> labels;
    for (std::size_t k = 0; k < items.size(); ++k)
      if (items[k].split == s && ok[k])
        pick.push_back(k), labels.push_back(static_cast<float>(items[k].category));
    DatasetSplit<sun360>& split = data.split(s == 0 ? "train" : s == 1 ? "val" : "test");
    split.viewgrids = all.select(pick);
    split.labels["category"] = labels;
  }
  for (char v : ok) skipped += v == 0;
  if (skipped == items.size())
    throw std::runtime_error("none of the " + std::to_string(items.size()) +
                             " images could be read");
#ifdef LOOKAROUND_HAVE_HDF5
  if (wants_hdf5(o.output))
    save_hdf5(o.output, data);
  else
#endif
    save_native(o.output, data);
  std::fprintf(stderr,
               "sun360_convert: wrote %s: train %zu, val %zu, test %zu viewgrids, %zu categories; "
               "%zu unreadable file%s skipped\n",
               o.output.string().c_str(), data.train.size(), data.val.size(), data.test.size(),
               names.size(), skipped, skipped == 1 ? "" : "s");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
  std::optional<Options> o;
  try {
    o = parse(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sun360_convert: %s\n(see --help)\n", e.what());
    return 2;
  }
  try {
    return run(*o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sun360_convert: error: %s\n", e.what());
    return 1;
  }
}
