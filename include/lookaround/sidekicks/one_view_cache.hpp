// The one-view tables' cache: a small binary file beside the dataset, keyed by fingerprints of
// the split's viewgrids and of the one-view checkpoint, so the tables are computed once (by every
// process together over a communicator, written by rank 0).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>

#include "lookaround/core/fingerprint.hpp"
#include "lookaround/sidekicks/one_view_tables.hpp"

namespace lookaround::sidekicks {

/// File layout, version 1; integers unsigned little-endian, floats IEEE-754 binary32:
///
///   magic              8 bytes  "LKARONEV"
///   version            u32      1
///   geometry           5 x u32  N, M, C, H, W
///   first azimuth      f64      G::azimuth_deg(0), degrees
///   count              u64      viewgrids in the split
///   data fingerprint   u64      fingerprint() of the split's uint8 viewgrids
///   model fingerprint  u64      fingerprint() of the model's parameters, buffers and mean
///   errors             count * V * V f32, [item][from i][view j] (OneViewTables::view_error)
///   end of file (trailing bytes are an error)
///
/// Loading checks everything in the header against what the caller expects before it reads
/// the errors, so a file from another geometry, dataset (size or content) or checkpoint is
/// rejected with a std::runtime_error naming the mismatch, never silently used.
namespace one_view_cache {
inline constexpr char magic[8] = {'L', 'K', 'A', 'R', 'O', 'N', 'E', 'V'};
inline constexpr std::uint32_t version = 1;
}  // namespace one_view_cache

/// What a cache file must match.
struct OneViewKey {
  std::uint64_t count = 0;
  std::uint64_t data = 0;   ///< fingerprint of the viewgrids
  std::uint64_t model = 0;  ///< fingerprint of the checkpoint
  friend bool operator==(const OneViewKey&, const OneViewKey&) = default;
};

/// The viewgrids' fingerprint, part of the one-view cache file's key.
template <ViewgridGeometry G>
std::uint64_t fingerprint(const ViewgridBatch<G, std::uint8_t>& viewgrids) {
  Fingerprint f;
  f.u64(viewgrids.size());
  f.bytes(viewgrids.data(), viewgrids.size() * G::grid_size);
  return f.value();
}

/// Fingerprint of a model's parameters and buffers (names, shapes, values) and the input mean.
template <model::CompletionModel M, class S = typename M::Scalar>
std::uint64_t fingerprint(M& model, const std::array<double, M::geometry::channels>& mean) {
  Fingerprint f;
  f.u64(sizeof(S));
  for (const auto& list : {model.parameters(), model.buffers()})
    for (const auto* p : list) {
      f.bytes(p->name.data(), p->name.size());
      f.u64(static_cast<std::uint64_t>(p->value.rows()));
      f.u64(static_cast<std::uint64_t>(p->value.cols()));
      f.bytes(p->value.data(), static_cast<std::size_t>(p->value.size()) * sizeof(S));
    }
  f.bytes(mean.data(), sizeof(double) * mean.size());
  return f.value();
}

/// The cache file of `split` of the dataset at `dataset_path`, for a model fingerprint:
/// "<dataset file name>.<split>.oneview-<16 hex digits>.lkov" in the dataset's folder.
inline std::filesystem::path one_view_cache_path(const std::filesystem::path& dataset_path,
                                                 const std::string& split, std::uint64_t model) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(model));
  std::filesystem::path p = dataset_path;
  p += "." + split + ".oneview-" + hex + ".lkov";
  return p;
}

namespace detail {
inline void put_le(std::ofstream& out, std::uint64_t v, int n) {
  char b[8];
  for (int i = 0; i < n; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  out.write(b, n);
}
inline std::uint64_t get_le(std::ifstream& in, int n, const std::string& file,
                            const std::string& what) {
  unsigned char b[8];
  in.read(reinterpret_cast<char*>(b), n);
  if (!in) throw std::runtime_error("load_one_view_tables: " + file + ": truncated in " + what);
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= std::uint64_t{b[i]} << (8 * i);
  return v;
}
}  // namespace detail

/// Writes the tables atomically (a temporary file renamed over `path`).
template <ViewgridGeometry G>
void save_one_view_tables(const std::filesystem::path& path, const OneViewTables<G>& t,
                          const OneViewKey& key) {
  t.validate("save_one_view_tables");
  if (key.count != t.count)
    throw std::invalid_argument("save_one_view_tables: the key says " + std::to_string(key.count) +
                                " viewgrids, the tables hold " + std::to_string(t.count));
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(std::random_device{}() & 0xffffff);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("save_one_view_tables: cannot create " + tmp.string());
    out.write(one_view_cache::magic, sizeof one_view_cache::magic);
    detail::put_le(out, one_view_cache::version, 4);
    for (int v : {G::elevations, G::azimuths, G::channels, G::height, G::width})
      detail::put_le(out, static_cast<std::uint64_t>(v), 4);
    const double first = G::azimuth_deg(0);
    std::uint64_t bits;
    std::memcpy(&bits, &first, 8);
    detail::put_le(out, bits, 8);
    for (std::uint64_t v : {key.count, key.data, key.model}) detail::put_le(out, v, 8);
    for (float e : t.view_error) {
      std::uint32_t b;
      std::memcpy(&b, &e, 4);
      detail::put_le(out, b, 4);
    }
    if (!out) throw std::runtime_error("save_one_view_tables: write error on " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("save_one_view_tables: cannot rename into " + path.string());
  }
}

/// Reads tables written by save_one_view_tables, checking geometry and key first.
template <ViewgridGeometry G>
OneViewTables<G> load_one_view_tables(const std::filesystem::path& path,
                                      const OneViewKey& expected) {
  const std::string file = path.string();
  auto fail = [&](const std::string& what) -> void {
    throw std::runtime_error("load_one_view_tables: " + file + ": " + what);
  };
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail("cannot read the file size (" + ec.message() + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open");
  char m[8] = {};
  in.read(m, 8);
  if (!in || std::memcmp(m, one_view_cache::magic, 8) != 0) fail("not a one-view tables file");
  const auto version = detail::get_le(in, 4, file, "the version");
  if (version != one_view_cache::version)
    fail("version " + std::to_string(version) + ", this library reads version " +
         std::to_string(one_view_cache::version));
  const char* names[5] = {"elevations", "azimuths", "channels", "height", "width"};
  const int want[5] = {G::elevations, G::azimuths, G::channels, G::height, G::width};
  for (int k = 0; k < 5; ++k) {
    const auto v = detail::get_le(in, 4, file, "the geometry");
    if (v != static_cast<std::uint64_t>(want[k]))
      fail("another geometry: the file has " + std::to_string(v) + " " + names[k] + ", expected " +
           std::to_string(want[k]));
  }
  const std::uint64_t bits = detail::get_le(in, 8, file, "the first azimuth");
  double first;
  std::memcpy(&first, &bits, 8);
  if (first != G::azimuth_deg(0))
    fail("another geometry: first azimuth " + std::to_string(first) + " degrees, expected " +
         std::to_string(G::azimuth_deg(0)));
  OneViewKey key;
  key.count = detail::get_le(in, 8, file, "the count");
  key.data = detail::get_le(in, 8, file, "the data fingerprint");
  key.model = detail::get_le(in, 8, file, "the model fingerprint");
  if (key.count != expected.count)
    fail("tables for " + std::to_string(key.count) + " viewgrids, the split has " +
         std::to_string(expected.count));
  if (key.data != expected.data) fail("tables of another dataset (the viewgrids differ)");
  if (key.model != expected.model) fail("tables of another one-view checkpoint");
  const std::uint64_t header = 8 + 4 + 5 * 4 + 8 + 3 * 8;
  const std::uint64_t per_item = std::uint64_t{4} * G::views * G::views;
  if (size < header || (size - header) / per_item != key.count || (size - header) % per_item != 0)
    fail(std::to_string(size) + " bytes do not hold " + std::to_string(key.count) + " tables of " +
         std::to_string(per_item) + " bytes after the header");
  OneViewTables<G> t(static_cast<std::size_t>(key.count));
  for (float& e : t.view_error) {
    const auto b = static_cast<std::uint32_t>(detail::get_le(in, 4, file, "the errors"));
    std::memcpy(&e, &b, 4);
  }
  t.validate("load_one_view_tables: " + file);
  return t;
}

/// The tables of `viewgrids` (split `split` of the dataset file `dataset_path`) for `model`:
/// loaded from the cache beside the dataset when it is there, else computed and cached. Over
/// options.communicator, every process makes this call: rank 0 decides whether the cache is
/// there (one answer for all, even while it writes one), then every process loads it (the
/// folder is shared) or they compute the tables together and rank 0 alone writes the file.
template <model::CompletionModel M, ViewgridGeometry G = typename M::geometry>
OneViewTables<G> load_or_compute_one_view_tables(M& model,
                                                 const std::filesystem::path& dataset_path,
                                                 const std::string& split,
                                                 const ViewgridBatch<G, std::uint8_t>& viewgrids,
                                                 const std::array<double, G::channels>& mean,
                                                 const OneViewOptions& options = {}) {
  const OneViewKey key{viewgrids.size(), fingerprint(viewgrids), fingerprint(model, mean)};
  const auto path = one_view_cache_path(dataset_path, split, key.model);
  Communicator& comm = options.communicator ? *options.communicator : local_communicator();
  std::uint64_t cached[1] = {comm.root() && std::filesystem::exists(path) ? 1u : 0u};
  comm.broadcast(std::span<std::uint64_t>(cached));
  if (cached[0]) return load_one_view_tables<G>(path, key);
  OneViewTables<G> t = compute_one_view_tables(model, viewgrids, mean, options);
  if (!comm.root()) return t;
  save_one_view_tables(path, t, key);
  if (options.progress)
    std::fprintf(stderr, "%s: cached in %s\n", options.label.c_str(), path.string().c_str());
  return t;
}

}  // namespace lookaround::sidekicks
