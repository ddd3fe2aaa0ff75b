// Native dataset files: a self-describing little-endian binary format that needs no dependency,
// written atomically, and read back with every count checked against the file size first.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "lookaround/data/dataset.hpp"

namespace lookaround {

/// File layout, version 1. All integers are unsigned little-endian; floats are IEEE-754 binary32
/// little-endian; strings are a u64 byte length followed by the bytes (no terminator).
///
///   magic              8 bytes  "LKARDATA"
///   version            u32      1
///   geometry           5 x u32  N, M, C, H, W
///   first azimuth      f64      G::azimuth_deg(0), degrees (tells sun360 from same-shape grids)
///   category names     u64 count, then count strings
///   3 splits, in the order train, val, test, each:
///     count            u64      number of viewgrids
///     label columns    u32 count, then that many strings (names, sorted as std::map sorts)
///     viewgrids        count * N*M*C*H*W bytes, laid out (count, N, M, C, H, W)
///     labels           per column in the order above, count f32 values
///   end of file (trailing bytes are an error)
///
/// Loading checks the magic, the version and the geometry, and checks every count against the
/// bytes left in the file before allocating, so a truncated or hostile file gives an exception
/// (std::runtime_error naming the problem and the file), never a crash or a huge allocation.
namespace native_format {
inline constexpr char magic[8] = {'L', 'K', 'A', 'R', 'D', 'A', 'T', 'A'};
inline constexpr std::uint32_t version = 1;
/// Longest string (category or label name) a file may hold.
inline constexpr std::uint64_t max_string_bytes = 1u << 16;
}  // namespace native_format

namespace detail {

class NativeWriter {
 public:
  explicit NativeWriter(std::ofstream& out) : out_(out) {}
  void bytes(const void* p, std::size_t n) {
    out_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
  }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void f32(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, 4);
    u32(b);
  }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  void str(const std::string& s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }

 private:
  void le(std::uint64_t v, int n) {
    char b[8];
    for (int i = 0; i < n; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    bytes(b, static_cast<std::size_t>(n));
  }
  std::ofstream& out_;
};

class NativeReader {
 public:
  NativeReader(std::ifstream& in, std::uint64_t size, std::string file)
      : in_(in), size_(size), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("load_native: " + file_ + ": " + what);
  }
  std::uint64_t remaining() const { return size_ - pos_; }
  bool at_end() const { return pos_ == size_; }

  /// Throws unless `n` more bytes are in the file; `what` names what they would hold.
  void need(std::uint64_t n, const std::string& what) const {
    if (n > remaining())
      fail("truncated file: " + what + " needs " + std::to_string(n) + " bytes at offset " +
           std::to_string(pos_) + " but only " + std::to_string(remaining()) + " remain");
  }
  void bytes(void* p, std::size_t n, const std::string& what) {
    need(n, what);
    in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (!in_) fail("read error in " + what + " at offset " + std::to_string(pos_));
    pos_ += n;
  }
  std::uint32_t u32(const std::string& what) { return static_cast<std::uint32_t>(le(4, what)); }
  std::uint64_t u64(const std::string& what) { return le(8, what); }
  double f64(const std::string& what) {
    const std::uint64_t b = u64(what);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  std::string str(const std::string& what) {
    const std::uint64_t n = u64(what + " length");
    if (n > native_format::max_string_bytes)
      fail(what + " claims " + std::to_string(n) + " bytes (limit " +
           std::to_string(native_format::max_string_bytes) + ")");
    need(n, what);
    std::string s(static_cast<std::size_t>(n), '\0');
    bytes(s.data(), s.size(), what);
    return s;
  }

 private:
  std::uint64_t le(int n, const std::string& what) {
    unsigned char b[8];
    bytes(b, static_cast<std::size_t>(n), what);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t{b[i]} << (8 * i);
    return v;
  }
  std::ifstream& in_;
  std::uint64_t size_, pos_ = 0;
  std::string file_;
};

inline constexpr const char* native_split_names[3] = {"train", "val", "test"};

}  // namespace detail

/// Writes `dataset` to `path` in the native format. The bytes go to a temporary file in the same
/// folder that is renamed over `path` only once complete, so readers never see a partial file.
template <ViewgridGeometry G>
void save_native(const std::filesystem::path& path, const Dataset<G>& dataset) {
  dataset.validate();
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(std::random_device{}() & 0xffffff);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("save_native: cannot create " + tmp.string());
    detail::NativeWriter w(out);
    w.bytes(native_format::magic, sizeof native_format::magic);
    w.u32(native_format::version);
    for (int v : {G::elevations, G::azimuths, G::channels, G::height, G::width})
      w.u32(static_cast<std::uint32_t>(v));
    w.f64(G::azimuth_deg(0));
    w.u64(dataset.category_names.size());
    for (const auto& name : dataset.category_names) w.str(name);
    for (const char* split_name : detail::native_split_names) {
      const DatasetSplit<G>& s = dataset.split(split_name);
      w.u64(s.size());
      w.u32(static_cast<std::uint32_t>(s.labels.size()));
      for (const auto& [name, values] : s.labels) w.str(name);
      w.bytes(s.viewgrids.data(), s.size() * static_cast<std::size_t>(G::grid_size));
      for (const auto& [name, values] : s.labels)
        for (float v : values) w.f32(v);
    }
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("save_native: write error on " + tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("save_native: cannot rename " + tmp.string() + " to " + path.string() +
                             ": " + ec.message());
  }
}

/// Reads a native dataset file written for geometry G. Throws std::runtime_error when the file is
/// missing, not a native dataset, of another version or geometry (the message gives expected and
/// found), truncated, or inconsistent.
template <ViewgridGeometry G>
Dataset<G> load_native(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec)
    throw std::runtime_error("load_native: cannot open " + path.string() + ": " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("load_native: cannot open " + path.string());
  detail::NativeReader r(in, size, path.string());

  char magic[8];
  r.bytes(magic, 8, "magic");
  if (std::memcmp(magic, native_format::magic, 8) != 0)
    r.fail("not a lookaround native dataset (wrong magic bytes)");
  const std::uint32_t version = r.u32("version");
  if (version != native_format::version)
    r.fail("unsupported format version " + std::to_string(version) + " (this build reads " +
           std::to_string(native_format::version) + ")");

  std::uint32_t found[5];
  for (auto& v : found) v = r.u32("geometry");
  const double first_azimuth = r.f64("geometry");
  const int expected[5] = {G::elevations, G::azimuths, G::channels, G::height, G::width};
  auto shape = [](const auto& v) {
    std::string s = "(N, M, C, H, W) = (";
    for (int i = 0; i < 5; ++i) s += std::to_string(v[i]) + (i < 4 ? ", " : ")");
    return s;
  };
  for (int i = 0; i < 5; ++i)
    if (found[i] != static_cast<std::uint32_t>(expected[i]))
      r.fail("geometry mismatch: expected " + shape(expected) + ", found " + shape(found));
  if (!(std::abs(first_azimuth - G::azimuth_deg(0)) < 1e-9))
    r.fail("geometry mismatch: expected first azimuth " + std::to_string(G::azimuth_deg(0)) +
           " degrees, found " + std::to_string(first_azimuth));

  Dataset<G> d;
  const std::uint64_t categories = r.u64("category count");
  // Each name takes at least its 8-byte length, which bounds any honest count.
  if (categories > r.remaining() / 8)
    r.fail("truncated file or corrupt category count " + std::to_string(categories));
  // No reserve by the claimed count: the names grow as they are read, so memory follows bytes.
  for (std::uint64_t k = 0; k < categories; ++k) d.category_names.push_back(r.str("category name"));

  for (const char* split_name : detail::native_split_names) {
    const std::string where = std::string("split '") + split_name + "'";
    const std::uint64_t count = r.u64(where + " count");
    const std::uint32_t columns = r.u32(where + " label column count");
    if (columns > r.remaining() / 8)
      r.fail("truncated file or corrupt label column count " + std::to_string(columns) + " in " +
             where);
    // Only the file size bounds the column count, so duplicates are found in O(n log n).
    std::vector<std::string> names;
    std::set<std::string> seen;
    for (std::uint32_t k = 0; k < columns; ++k) {
      names.push_back(r.str(where + " label name"));
      if (!seen.insert(names.back()).second)
        r.fail("duplicate label '" + names.back() + "' in " + where);
    }
    // Bytes this split still needs: count * (grid + 4 per label); checked without overflow.
    const std::uint64_t per_item = static_cast<std::uint64_t>(G::grid_size) + 4ull * columns;
    if (count > r.remaining() / per_item)
      r.fail("truncated file or corrupt count: " + where + " claims " + std::to_string(count) +
             " viewgrids of " + std::to_string(per_item) + " bytes each but only " +
             std::to_string(r.remaining()) + " bytes remain");
    std::vector<std::uint8_t> data(static_cast<std::size_t>(count) * G::grid_size);
    r.bytes(data.data(), data.size(), where + " viewgrids");
    DatasetSplit<G>& s = d.split(split_name);
    s.viewgrids = ViewgridBatch<G, std::uint8_t>(static_cast<std::size_t>(count), std::move(data));
    std::vector<unsigned char> raw(static_cast<std::size_t>(count) * 4);
    for (const auto& name : names) {
      r.bytes(raw.data(), raw.size(), where + " label '" + name + "'");
      auto& values = s.labels[name];
      values.resize(static_cast<std::size_t>(count));
      for (std::size_t i = 0; i < values.size(); ++i) {
        std::uint32_t b = 0;
        for (int k = 0; k < 4; ++k) b |= std::uint32_t{raw[4 * i + k]} << (8 * k);
        std::memcpy(&values[i], &b, 4);
      }
    }
  }
  if (!r.at_end())
    r.fail(std::to_string(r.remaining()) + " unexpected trailing bytes after the test split");
  return d;
}

}  // namespace lookaround
