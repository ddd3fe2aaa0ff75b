// lookaround_inspect: a look inside any file the library reads, chosen by its content: a dataset
// (native .lkd or HDF5), a checkpoint, a safetensors file, a one-view tables cache, a run's
// trajectories.json (its behaviour tables).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <lookaround/data/native_format.hpp>
#include <lookaround/evaluation/behaviour.hpp>
#include <lookaround/sidekicks/one_view_cache.hpp>
#include <string>
#include <vector>

#include "describe_weights.hpp"
#ifdef LOOKAROUND_HAVE_HDF5
#include <lookaround/adapters/hdf5.hpp>
#endif
#ifdef LOOKAROUND_HAVE_STB
#include <lookaround/evaluation/behaviour_plot.hpp>
#include <lookaround/io/png.hpp>
#endif

using namespace lookaround;
namespace fs = std::filesystem;
constexpr const char* split_names[3] = {"train", "val", "test"};

namespace {
const char* usage =
    "usage: lookaround_inspect FILE [--png OUT.png] [--write]\n"
    "\n"
    "Says what FILE holds, recognised by its content:\n"
    "  dataset (native or HDF5)  geometry, category names, split sizes, label columns, channel "
    "mean\n"
    "  checkpoint                geometry, metadata, tensors, the geometry it fits\n"
    "  safetensors               tensors, dtypes, shapes, the published-network variant, geometry\n"
    "  one-view tables cache     geometry, viewgrid count, fingerprints, mean error\n"
    "  trajectories.json         each method's behaviour (turns, motion sizes, distinct azimuths\n"
    "                            and views, stays, returns, motion histogram; by start "
    "elevation),\n"
    "                            the tables of the run folder's behaviour.md\n"
    "  --png OUT.png   for a dataset: draws the first viewgrid of each split (OUT_train.png, ...)\n"
    "  --write         for trajectories.json: also writes behaviour.md, behaviour.json and\n"
    "                  behaviour.png beside it (what a run writes; for runs made before them)\n"
    "\n"
    "exit status: 0 described, 1 unreadable or unknown file (the message says why), 2 bad command "
    "line\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string head(const fs::path& p, std::size_t n) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot open");
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}
std::uint32_t u32_at(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  if (s.size() >= at + 4) std::memcpy(&v, s.data() + at, 4);
  return v;
}
const char* geometry_name(int n, int m, int c, int h) {
  if (n == 4 && m == 8 && c == 3)
    return h == 32 ? "sun360" : h == 16 ? "sun360_16" : h == 8 ? "sun360_8" : "a 4x8x3 grid";
  if (n == 6 && m == 10 && c == 1)
    return h == 32 ? "modelnet" : h == 16 ? "modelnet_16" : "a 6x10x1 grid";
  return "a geometry this program was not built for";
}

// Calls f.template operator()<G>() for the known geometry matching (N, M, C, H) and, when given,
// the first azimuth; false if none.
template <class F>
bool with_geometry(int n, int m, int c, int h, double first_azimuth, F&& f) {
  bool done = false;
  auto one = [&]<class G>() {
    if (!done && G::elevations == n && G::azimuths == m && G::channels == c && G::height == h &&
        (std::isnan(first_azimuth) || first_azimuth == G::azimuth_deg(0))) {
      f.template operator()<G>();
      done = true;
    }
  };
  one.template operator()<sun360>();
  one.template operator()<modelnet>();
  one.template operator()<sun360_16>();
  one.template operator()<modelnet_16>();
  one.template
  operator()<Geometry<4, 8, 8, 8, 3, FirstAzimuthDeg<45>>>();  // sun360_8, the tests' small grids
  one.template operator()<Geometry<4, 8, 8, 8, 3>>();
  return done;
}

template <ViewgridGeometry G>
void describe_dataset(const fs::path& path, const Dataset<G>& d, const std::string& format,
                      const std::string& png) {
  std::printf("%s: %s dataset, %s (%dx%d views of %dx%dx%d), %s\n", path.string().c_str(),
              format.c_str(), geometry_name(G::elevations, G::azimuths, G::channels, G::height),
              G::elevations, G::azimuths, G::channels, G::height, G::width,
              apps::megabytes(fs::file_size(path)).c_str());
  if (!d.category_names.empty()) {
    std::printf("  %zu categories:", d.category_names.size());
    for (const auto& c : d.category_names) std::printf(" %s", c.c_str());
    std::printf("\n");
  }
  const DatasetSplit<G>* splits[3] = {&d.train, &d.val, &d.test};
  for (int s = 0; s < 3; ++s) {
    const auto& sp = *splits[s];
    std::printf("  %-5s %zu viewgrids", split_names[s], sp.size());
    for (const auto& [name, v] : sp.labels) {
      float lo = v.empty() ? 0 : v[0], hi = lo;
      for (float x : v) lo = std::min(lo, x), hi = std::max(hi, x);
      std::printf(", label %s in [%g, %g]", name.c_str(), lo, hi);
    }
    std::printf("\n");
  }
  if (d.train.size()) {
    std::printf("  channel mean of train:");
    for (double m : d.mean()) std::printf(" %.4f", m);
    std::printf("\n");
  }
  if (png.empty()) return;
#ifdef LOOKAROUND_HAVE_STB
  const fs::path out(png);
  for (int s = 0; s < 3; ++s) {
    if (!splits[s]->size()) continue;
    const fs::path p = out.parent_path() / (out.stem().string() + "_" + split_names[s] + ".png");
    write_viewgrid_png(p, splits[s]->viewgrids, 0, {.scale = 2});
    std::printf("  drew the first %s viewgrid: %s\n", split_names[s], p.string().c_str());
  }
#else
  throw std::runtime_error("--png: this build has no PNG support (libstb-dev)");
#endif
}

void describe_one_view_cache(const fs::path& path, const std::string& h) {
  const int n = static_cast<int>(u32_at(h, 12)), m = static_cast<int>(u32_at(h, 16));
  const int c = static_cast<int>(u32_at(h, 20)), hh = static_cast<int>(u32_at(h, 24));
  const std::uint64_t header = 8 + 4 + 5 * 4 + 8 + 3 * 8;
  if (h.size() < header)
    throw std::runtime_error(path.string() + ": one-view tables cache truncated in its header");
  std::uint64_t count, data, model;
  std::memcpy(&count, h.data() + 40, 8);
  std::memcpy(&data, h.data() + 48, 8);
  std::memcpy(&model, h.data() + 56, 8);
  const std::uint64_t size = fs::file_size(path), v = static_cast<std::uint64_t>(n) * m;
  std::printf("%s: one-view tables cache, %s (%dx%d views of %dx%dx%d), %s\n",
              path.string().c_str(), geometry_name(n, m, c, hh), n, m, c, hh,
              static_cast<int>(u32_at(h, 28)), apps::megabytes(size).c_str());
  std::printf("  %llu viewgrids, data fingerprint %016llx, model fingerprint %016llx\n",
              static_cast<unsigned long long>(count), static_cast<unsigned long long>(data),
              static_cast<unsigned long long>(model));
  const std::uint64_t per = 4 * v * v;
  if (per == 0 || (size - header) % per != 0 || (size - header) / per != count)
    throw std::runtime_error(path.string() + ": " + std::to_string(size) + " bytes do not hold " +
                             std::to_string(count) + " tables of " + std::to_string(per) +
                             " bytes");
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(header));
  double sum = 0;
  std::vector<float> buf(static_cast<std::size_t>(v * v));
  for (std::uint64_t k = 0; k < count; ++k) {
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(per));
    for (float e : buf) sum += e;
  }
  if (!in) throw std::runtime_error(path.string() + ": read error");
  std::printf("  mean one-view error x1000: %.3f\n",
              count ? 1000.0 * sum / static_cast<double>(count * v * v) : 0.0);
}

void describe_trajectories(const fs::path& path, bool write) {
  const auto b = evaluation::behaviour(evaluation::read_trajectories(path));
  std::fputs(evaluation::behaviour_markdown(b).c_str(), stdout);
  if (!write) return;
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  evaluation::write_behaviour_tables(folder, b);
#ifdef LOOKAROUND_HAVE_STB
  if (!b.methods.empty()) evaluation::write_behaviour_png(folder / "behaviour.png", b);
  std::printf("\nwrote %s, behaviour.json and behaviour.png\n",
              (folder / "behaviour.md").string().c_str());
#else
  std::printf("\nwrote %s and behaviour.json (no behaviour.png: this build has no PNG support)\n",
              (folder / "behaviour.md").string().c_str());
#endif
}

int run(int argc, char** argv) {
  fs::path file;
  std::string png;
  bool write = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a == "--png") {
      if (k + 1 >= argc) throw UsageError("--png needs a file name");
      png = argv[++k];
    } else if (a == "--write") {
      write = true;
    } else if (a.starts_with("--") || !file.empty()) {
      throw UsageError("unexpected argument " + a);
    } else {
      file = a;
    }
  }
  if (file.empty()) throw UsageError("no FILE");
  const std::string h = head(file, 64);
  if (h.starts_with("{\"elevations\"")) {  // trajectories.json as the experiment writes it
    describe_trajectories(file, write);
    return 0;
  }
  if (write) throw UsageError("--write is for a trajectories.json");
  if (h.starts_with(std::string(native_format::magic, 8))) {
    if (h.size() < 40)
      throw std::runtime_error(file.string() + ": native dataset truncated in its header");
    const int n = static_cast<int>(u32_at(h, 12)), m = static_cast<int>(u32_at(h, 16));
    const int c = static_cast<int>(u32_at(h, 20)), hh = static_cast<int>(u32_at(h, 24));
    double first = 0;
    std::memcpy(&first, h.data() + 32, 8);
    if (!with_geometry(n, m, c, hh, first, [&]<class G>() {
          describe_dataset(file, load_native<G>(file), "native", png);
        }))
      throw std::runtime_error(file.string() + ": native dataset of " + std::to_string(n) + "x" +
                               std::to_string(m) + " views of " + std::to_string(c) + "x" +
                               std::to_string(hh) + "x" + std::to_string(u32_at(h, 28)) +
                               ", not a geometry this program reads");
    return 0;
  }
  if (h.starts_with(std::string(model::checkpoint_magic, 8))) {
    apps::describe_checkpoint(file);
    return 0;
  }
  if (h.starts_with(std::string(sidekicks::one_view_cache::magic, 8))) {
    describe_one_view_cache(file, h);
    return 0;
  }
  if (h.starts_with("\x89HDF\r\n\x1a\n")) {
#ifdef LOOKAROUND_HAVE_HDF5
    std::string errors;
    auto try_one = [&]<class G>() {
      try {
        describe_dataset(file, load_hdf5<G>(file), "HDF5", png);
        return true;
      } catch (const std::exception& e) {
        errors += std::string("\n  as ") +
                  geometry_name(G::elevations, G::azimuths, G::channels, G::height) + ": " +
                  e.what();
        return false;
      }
    };
    if (try_one.template operator()<sun360>() || try_one.template operator()<modelnet>() ||
        try_one.template operator()<sun360_16>() || try_one.template operator()<modelnet_16>() ||
        try_one.template operator()<Geometry<4, 8, 8, 8, 3, FirstAzimuthDeg<45>>>())
      return 0;
    throw std::runtime_error(file.string() + ": an HDF5 file no known geometry reads:" + errors);
#else
    throw std::runtime_error(file.string() +
                             ": an HDF5 file, and this build has no HDF5 (LOOKAROUND_WITH_HDF5)");
#endif
  }
  std::uint64_t header_len = 0;
  if (h.size() >= 9) std::memcpy(&header_len, h.data(), 8);
  if (h.size() >= 9 && h[8] == '{' && header_len <= fs::file_size(file)) {
    apps::describe_safetensors(file, {});
    return 0;
  }
  throw std::runtime_error(
      file.string() +
      ": not a file lookaround reads (dataset, checkpoint, safetensors, one-view cache, "
      "trajectories.json)");
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "lookaround_inspect: %s\n\n%s", e.what(), usage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookaround_inspect: %s\n", e.what());
    return 1;
  }
}
