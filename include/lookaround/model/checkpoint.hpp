// Checkpoint: a model's parameters, buffers, optimizer and RNG state in one binary file.
//
// Format (little endian), version 1:
//   "LKCKPT01"                          8-byte magic
//   u32 version                         1
//   u32 N, M, C, H, W, A                geometry and action count the model was built for
//   u32 scalar_bytes                    4 (float) or 8 (double)
//   u32 meta_count, then per entry:     u32 key length, key, u32 value length, value
//   u32 tensor_count, then per tensor:  u32 name length, name, u64 rows, u64 cols,
//                                       rows * cols scalars (row-major)
// Written to a temporary file and renamed, so a crash never leaves a half-written checkpoint.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/nn/tensor.hpp"

namespace lookaround::model {

/// The geometry and network sizes a checkpoint was written for.
struct CheckpointShape {
  std::uint32_t elevations = 0, azimuths = 0, channels = 0, height = 0, width = 0, actions = 0;
  std::uint32_t scalar_bytes = 0;
  friend bool operator==(const CheckpointShape&, const CheckpointShape&) = default;
  std::string describe() const {
    return std::to_string(elevations) + "x" + std::to_string(azimuths) + " views of " +
           std::to_string(channels) + "x" + std::to_string(height) + "x" + std::to_string(width) +
           ", " + std::to_string(actions) + " actions, " + std::to_string(scalar_bytes) +
           "-byte scalars";
  }
};

/// The geometry and sizes a model of these types is saved with.
template <class G, class Actions, class S>
CheckpointShape checkpoint_shape() {
  return {G::elevations,
          G::azimuths,
          G::channels,
          G::height,
          G::width,
          Actions::size,
          static_cast<std::uint32_t>(sizeof(S))};
}

/// A model's parameters, buffers, optimizer and RNG state, as one file holds them.
template <class S>
struct Checkpoint {
  CheckpointShape shape;
  std::map<std::string, std::string> meta;
  std::map<std::string, nn::Tensor<S>> tensors;

  const nn::Tensor<S>& tensor(const std::string& name) const {
    auto it = tensors.find(name);
    if (it == tensors.end()) throw std::runtime_error("checkpoint: no tensor named '" + name + "'");
    return it->second;
  }
  const std::string& value(const std::string& key) const {
    auto it = meta.find(key);
    if (it == meta.end()) throw std::runtime_error("checkpoint: no entry named '" + key + "'");
    return it->second;
  }
};

/// A checkpoint file's first 8 bytes, then its format version (a little-endian uint32).
inline constexpr char checkpoint_magic[8] = {'L', 'K', 'C', 'K', 'P', 'T', '0', '1'};
inline constexpr std::uint32_t checkpoint_version = 1;

namespace detail {

class CheckpointReader {
 public:
  CheckpointReader(const std::filesystem::path& path) : path_(path.string()) {
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec)
      throw std::runtime_error("checkpoint " + path_ + ": cannot read (" + ec.message() + ")");
    in_.open(path, std::ios::binary);
    if (!in_) throw std::runtime_error("checkpoint " + path_ + ": cannot open");
  }
  void bytes(void* dst, std::uint64_t n, const char* what) {
    if (n > remaining())
      throw std::runtime_error("checkpoint " + path_ + ": truncated while reading " + what +
                               " (needs " + std::to_string(n) + " bytes, " +
                               std::to_string(remaining()) + " left)");
    in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
    if (!in_) throw std::runtime_error("checkpoint " + path_ + ": read error in " + what);
    pos_ += n;
  }
  template <class T>
  T get(const char* what) {
    T v;
    bytes(&v, sizeof(T), what);
    return v;
  }
  std::string string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    std::string s(check_count(n, 1, what), '\0');
    bytes(s.data(), n, what);
    return s;
  }
  // A count read from the file is only trusted as far as the bytes left can hold it.
  std::size_t check_count(std::uint64_t count, std::uint64_t min_bytes_each, const char* what) {
    if (min_bytes_each > 0 && count > remaining() / min_bytes_each)
      throw std::runtime_error("checkpoint " + path_ + ": truncated or corrupt: " + what +
                               " claims " + std::to_string(count) + " entries");
    return static_cast<std::size_t>(count);
  }
  std::uint64_t remaining() const { return size_ - pos_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0, pos_ = 0;
};
}  // namespace detail

/// Writes atomically: a temporary file beside `path`, then a rename over it.
template <class S>
void save_checkpoint(const std::filesystem::path& path, const Checkpoint<S>& ck) {
  if (ck.shape.scalar_bytes != sizeof(S))
    throw std::invalid_argument("save_checkpoint: shape says " +
                                std::to_string(ck.shape.scalar_bytes) + "-byte scalars");
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("save_checkpoint: cannot write " + tmp.string());
    auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof(v)); };
    auto put_string = [&](const std::string& s) {
      put(static_cast<std::uint32_t>(s.size()));
      out.write(s.data(), static_cast<std::streamsize>(s.size()));
    };
    out.write(checkpoint_magic, 8);
    put(checkpoint_version);
    for (std::uint32_t v :
         {ck.shape.elevations, ck.shape.azimuths, ck.shape.channels, ck.shape.height,
          ck.shape.width, ck.shape.actions, ck.shape.scalar_bytes})
      put(v);
    put(static_cast<std::uint32_t>(ck.meta.size()));
    for (const auto& [k, v] : ck.meta) {
      put_string(k);
      put_string(v);
    }
    put(static_cast<std::uint32_t>(ck.tensors.size()));
    for (const auto& [name, t] : ck.tensors) {
      put_string(name);
      put(static_cast<std::uint64_t>(t.rows()));
      put(static_cast<std::uint64_t>(t.cols()));
      out.write(reinterpret_cast<const char*>(t.data()),
                static_cast<std::streamsize>(t.size() * sizeof(S)));
    }
    out.flush();
    if (!out) throw std::runtime_error("save_checkpoint: write failed for " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

/// Reads a checkpoint, checking magic, version and that it was made for `expected` (geometry,
/// actions, scalar type); every error names the file and the problem.
template <class S>
Checkpoint<S> load_checkpoint(const std::filesystem::path& path, const CheckpointShape& expected) {
  detail::CheckpointReader r(path);
  char magic[8];
  r.bytes(magic, 8, "the magic number");
  if (std::memcmp(magic, checkpoint_magic, 8) != 0)
    throw std::runtime_error("checkpoint " + r.path() +
                             ": wrong magic number (not a lookaround checkpoint)");
  const auto version = r.get<std::uint32_t>("the version");
  if (version != checkpoint_version)
    throw std::runtime_error("checkpoint " + r.path() + ": unsupported version " +
                             std::to_string(version));
  Checkpoint<S> ck;
  for (std::uint32_t* f :
       {&ck.shape.elevations, &ck.shape.azimuths, &ck.shape.channels, &ck.shape.height,
        &ck.shape.width, &ck.shape.actions, &ck.shape.scalar_bytes})
    *f = r.get<std::uint32_t>("the geometry");
  if (!(ck.shape == expected))
    throw std::runtime_error("checkpoint " + r.path() + ": made for another geometry (" +
                             ck.shape.describe() + "), expected " + expected.describe());
  const std::size_t meta_count = r.check_count(r.get<std::uint32_t>("meta"), 8, "meta");
  for (std::size_t k = 0; k < meta_count; ++k) {
    std::string key = r.string("a meta key");
    ck.meta[key] = r.string("a meta value");
  }
  const std::size_t count = r.check_count(r.get<std::uint32_t>("tensors"), 20, "tensor list");
  for (std::size_t k = 0; k < count; ++k) {
    const std::string name = r.string("a tensor name");
    const auto rows = r.get<std::uint64_t>("tensor rows");
    const auto cols = r.get<std::uint64_t>("tensor cols");
    // Each dimension must fit Eigen::Index, even when the other is 0 and the size check passes.
    constexpr auto max_dim = static_cast<std::uint64_t>(std::numeric_limits<Eigen::Index>::max());
    if (rows > max_dim || cols > max_dim)
      throw std::runtime_error("checkpoint " + r.path() + ": corrupt shape of tensor '" + name +
                               "' (" + std::to_string(rows) + "x" + std::to_string(cols) + ")");
    if (rows != 0 && cols > r.remaining() / sizeof(S) / rows)
      throw std::runtime_error("checkpoint " + r.path() + ": truncated in tensor '" + name + "' (" +
                               std::to_string(rows) + "x" + std::to_string(cols) + ")");
    nn::Tensor<S> t(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    r.bytes(t.data(), rows * cols * sizeof(S), "tensor data");
    if (!ck.tensors.emplace(name, std::move(t)).second)
      throw std::runtime_error("checkpoint " + r.path() + ": tensor '" + name + "' twice");
  }
  if (r.remaining() != 0)
    throw std::runtime_error("checkpoint " + r.path() + ": " + std::to_string(r.remaining()) +
                             " unexpected bytes after the last tensor");
  return ck;
}

}  // namespace lookaround::model
