// safetensors in and out (the Hugging Face format PyTorch users share weights in): a strict
// parser of a memory buffer, a file reader and a writer. Needs nlohmann_json
// (lookaround::safetensors).
//
// Layout: u64 little-endian header length n, n bytes of JSON {name: {"dtype", "shape",
// "data_offsets": [begin, end]}, "__metadata__": {string: string}}, then the raw little-endian
// data; offsets are relative to the first byte after the header. Every length, offset, dtype and
// shape is checked against the buffer before anything is allocated from it.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::adapters {

static_assert(std::endian::native == std::endian::little, "safetensors: little-endian hosts only");

/// Every malformation of a safetensors file or buffer.
struct SafetensorsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bytes per element of a safetensors dtype name; 0 for a name the format does not know.
inline std::size_t safetensors_dtype_size(const std::string& dtype) {
  static const std::map<std::string, std::size_t> sizes = {
      {"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8}, {"I32", 4}, {"I16", 2},
      {"I8", 1},  {"U64", 8}, {"U32", 4}, {"U16", 2},  {"U8", 1},  {"BOOL", 1}};
  auto it = sizes.find(dtype);
  return it == sizes.end() ? 0 : it->second;
}

/// One tensor of a parsed buffer: a view of its bytes, valid while the buffer lives.
struct SafetensorsTensor {
  std::string name;
  std::string dtype;
  std::vector<std::uint64_t> shape;
  std::uint64_t elements = 0;
  std::uint64_t begin = 0, end = 0;  ///< data_offsets
  const std::byte* data = nullptr;

  std::string shape_string() const {
    std::string s = "[";
    for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
    return s + "]";
  }
};

/// A parsed buffer: metadata and tensors (sorted by name).
struct SafetensorsView {
  std::map<std::string, std::string> metadata;
  std::vector<SafetensorsTensor> tensors;

  const SafetensorsTensor* find(const std::string& name) const {
    auto it = std::lower_bound(
        tensors.begin(), tensors.end(), name,
        [](const SafetensorsTensor& t, const std::string& n) { return t.name < n; });
    return it != tensors.end() && it->name == name ? &*it : nullptr;
  }
};

namespace detail {
inline float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = (h & 0x8000u) << 16;
  std::uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
  std::uint32_t bits;
  if (exp == 0x1f) {
    bits = sign | 0x7f800000u | (mant << 13);
  } else if (exp != 0) {
    bits = sign | ((exp + 112) << 23) | (mant << 13);
  } else if (mant == 0) {
    bits = sign;
  } else {  // subnormal: normalise
    exp = 113;
    while (!(mant & 0x400u)) {
      mant <<= 1;
      --exp;
    }
    bits = sign | (exp << 23) | ((mant & 0x3ffu) << 13);
  }
  return std::bit_cast<float>(bits);
}

inline std::uint64_t json_count(const nlohmann::json& j, const std::string& where) {
  // (No j.dump() in messages: its 512-byte buffer would be the largest allocation of a parse.)
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer() && j.get<std::int64_t>() >= 0)
    return static_cast<std::uint64_t>(j.get<std::int64_t>());
  const std::string got = j.is_number_integer() ? "a negative number"
                          : j.is_number_float() ? "a fraction or a number beyond 2^64"
                                                : std::string("a ") + j.type_name();
  throw SafetensorsError("safetensors: " + where + " must be a non-negative integer, got " + got);
}
}  // namespace detail

/// Parses a whole safetensors buffer (the fuzz entry point): throws SafetensorsError naming the
/// problem for any malformation (truncation, absurd header length, bad JSON, unknown dtype, a shape
/// that disagrees with its byte range, offsets out of range, overlapping, leaving gaps or bytes
/// after the last tensor). Allocates only in proportion to the header it has checked.
inline SafetensorsView parse_safetensors(const std::byte* bytes, std::size_t size) {
  if (size < 8)
    throw SafetensorsError("safetensors: truncated: " + std::to_string(size) +
                           " bytes, the 8-byte header length is missing");
  std::uint64_t header_len = 0;
  std::memcpy(&header_len, bytes, 8);
  if (header_len > size - 8)
    throw SafetensorsError("safetensors: header length " + std::to_string(header_len) +
                           " exceeds the " + std::to_string(size - 8) +
                           " bytes after it (truncated or not a safetensors file)");
  if (header_len < 2)
    throw SafetensorsError("safetensors: header of " + std::to_string(header_len) +
                           " bytes cannot hold a JSON object");
  const char* text = reinterpret_cast<const char*>(bytes + 8);
  // Tensors are two levels deep and their fields three; anything deeper is not a safetensors
  // header (and unbounded nesting would only cost memory). Duplicate names are rejected too.
  std::set<std::string> names;
  const nlohmann::json::parser_callback_t check = [&](int depth,
                                                      nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    if (depth > 3) throw SafetensorsError("safetensors: header nests deeper than 3 levels");
    if (event == nlohmann::json::parse_event_t::key && depth == 1 &&
        !names.insert(parsed.get<std::string>()).second)
      throw SafetensorsError("safetensors: header names '" + parsed.get<std::string>() + "' twice");
    return true;
  };
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text, text + header_len, check);
  } catch (const nlohmann::json::exception& e) {
    throw SafetensorsError(std::string("safetensors: bad JSON header: ") + e.what());
  }
  if (!header.is_object()) throw SafetensorsError("safetensors: the header is not a JSON object");

  const std::uint64_t data_size = size - 8 - header_len;
  const std::byte* data = bytes + 8 + header_len;
  SafetensorsView view;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) throw SafetensorsError("safetensors: __metadata__ is not an object");
      for (const auto& [k, v] : entry.items()) {
        if (!v.is_string())
          throw SafetensorsError("safetensors: __metadata__ entry '" + k + "' is not a string");
        view.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + name + "'";
    if (!entry.is_object() || entry.size() != 3 || !entry.contains("dtype") ||
        !entry.contains("shape") || !entry.contains("data_offsets"))
      throw SafetensorsError("safetensors: " + where +
                             " must be an object of exactly dtype, shape and data_offsets");
    SafetensorsTensor t;
    t.name = name;
    if (!entry["dtype"].is_string())
      throw SafetensorsError("safetensors: " + where + ": dtype is not a string");
    t.dtype = entry["dtype"].get<std::string>();
    const std::size_t esize = safetensors_dtype_size(t.dtype);
    if (esize == 0) throw SafetensorsError("safetensors: " + where + ": unknown dtype " + t.dtype);
    const auto& shape = entry["shape"];
    if (!shape.is_array() || shape.size() > 8)
      throw SafetensorsError("safetensors: " + where + ": shape must be an array of rank <= 8");
    t.elements = 1;
    for (const auto& d : shape) {
      const std::uint64_t n = detail::json_count(d, where + " shape entry");
      if (n != 0 && t.elements > data_size / n)
        throw SafetensorsError("safetensors: " + where +
                               ": shape holds more elements than the file has bytes");
      t.elements *= n;
      t.shape.push_back(n);
    }
    const auto& off = entry["data_offsets"];
    if (!off.is_array() || off.size() != 2)
      throw SafetensorsError("safetensors: " + where + ": data_offsets must be [begin, end]");
    t.begin = detail::json_count(off[0], where + " data_offsets");
    t.end = detail::json_count(off[1], where + " data_offsets");
    if (t.begin > t.end || t.end > data_size)
      throw SafetensorsError("safetensors: " + where + ": data_offsets [" +
                             std::to_string(t.begin) + ", " + std::to_string(t.end) +
                             "] out of the data's " + std::to_string(data_size) + " bytes");
    if (t.end - t.begin != t.elements * esize)
      throw SafetensorsError("safetensors: " + where + ": shape " + t.shape_string() + " of " +
                             t.dtype + " needs " + std::to_string(t.elements * esize) +
                             " bytes, data_offsets give " + std::to_string(t.end - t.begin));
    t.data = data + t.begin;
    view.tensors.push_back(std::move(t));
  }
  // The data must be exactly the tensors' byte ranges laid end to end.
  std::vector<const SafetensorsTensor*> by_offset;
  for (const auto& t : view.tensors) by_offset.push_back(&t);
  std::sort(by_offset.begin(), by_offset.end(), [](auto* a, auto* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
  });
  std::uint64_t at = 0;
  const SafetensorsTensor* previous = nullptr;
  for (const auto* t : by_offset) {
    if (t->begin < at)
      throw SafetensorsError("safetensors: tensor '" + t->name + "' overlaps tensor '" +
                             previous->name + "'");
    if (t->begin > at)
      throw SafetensorsError("safetensors: " + std::to_string(t->begin - at) +
                             " unused bytes before tensor '" + t->name + "'");
    at = t->end;
    previous = t;
  }
  if (at != data_size)
    throw SafetensorsError("safetensors: " + std::to_string(data_size - at) +
                           " bytes after the last tensor's data");
  std::sort(view.tensors.begin(), view.tensors.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  return view;
}

/// The same for a libFuzzer-style (const uint8_t*, size) buffer.
inline SafetensorsView parse_safetensors(const std::uint8_t* bytes, std::size_t size) {
  return parse_safetensors(reinterpret_cast<const std::byte*>(bytes), size);
}

/// A tensor's values as floats (F32, F16, BF16, F64 or I64), written to `out` (elements values).
inline void safetensors_to_float(const SafetensorsTensor& t, float* out) {
  const std::byte* p = t.data;
  const std::uint64_t n = t.elements;
  if (t.dtype == "F32") {
    if (n) std::memcpy(out, p, 4 * n);  // (empty tensors may have null pointers)
  } else if (t.dtype == "F16" || t.dtype == "BF16") {
    const bool half = t.dtype == "F16";
    for (std::uint64_t k = 0; k < n; ++k) {
      std::uint16_t h;
      std::memcpy(&h, p + 2 * k, 2);
      out[k] = half ? detail::half_to_float(h)
                    : std::bit_cast<float>(static_cast<std::uint32_t>(h) << 16);
    }
  } else if (t.dtype == "F64") {
    for (std::uint64_t k = 0; k < n; ++k) {
      double d;
      std::memcpy(&d, p + 8 * k, 8);
      out[k] = static_cast<float>(d);
    }
  } else if (t.dtype == "I64") {
    for (std::uint64_t k = 0; k < n; ++k) {
      std::int64_t v;
      std::memcpy(&v, p + 8 * k, 8);
      out[k] = static_cast<float>(v);
    }
  } else {
    throw SafetensorsError("safetensors: tensor '" + t.name + "' has dtype " + t.dtype +
                           ", which cannot be read as float");
  }
}

/// A file read whole and parsed; tensors view into bytes().
class SafetensorsFile {
 public:
  explicit SafetensorsFile(const std::filesystem::path& path) : path_(path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec)
      throw SafetensorsError("safetensors " + path.string() + ": cannot read (" + ec.message() +
                             ")");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SafetensorsError("safetensors " + path.string() + ": cannot open");
    bytes_.resize(static_cast<std::size_t>(size));
    in.read(reinterpret_cast<char*>(bytes_.data()), static_cast<std::streamsize>(size));
    if (!in) throw SafetensorsError("safetensors " + path.string() + ": read error");
    try {
      view_ = parse_safetensors(bytes_.data(), bytes_.size());
    } catch (const SafetensorsError& e) {
      throw SafetensorsError(path.string() + ": " + e.what());
    }
  }
  SafetensorsFile(const SafetensorsFile&) = delete;  // the view points into bytes_
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const SafetensorsView& view() const { return view_; }
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t size() const { return bytes_.size(); }

 private:
  std::filesystem::path path_;
  std::vector<std::byte> bytes_;
  SafetensorsView view_;
};

/// A tensor to write: float values stored as F32, or as I64 (rounded) for integer buffers.
struct SafetensorsOut {
  std::string name;
  std::vector<std::uint64_t> shape;
  const float* values = nullptr;
  std::string dtype = "F32";
};

/// The bytes of a safetensors file holding `tensors` (in the given order) and `metadata`; the
/// header is padded with spaces to a multiple of 8 bytes, as the reference writer does.
inline std::vector<std::byte> safetensors_bytes(
    const std::vector<SafetensorsOut>& tensors,
    const std::map<std::string, std::string>& metadata = {}) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::uint64_t at = 0;
  for (const auto& t : tensors) {
    if (t.dtype != "F32" && t.dtype != "I64")
      throw std::invalid_argument("safetensors: writes F32 or I64, not " + t.dtype);
    std::uint64_t n = 1;
    for (auto d : t.shape) n *= d;
    const std::uint64_t bytes = n * (t.dtype == "F32" ? 4 : 8);
    header[t.name] = {{"dtype", t.dtype}, {"shape", t.shape}, {"data_offsets", {at, at + bytes}}};
    at += bytes;
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  std::vector<std::byte> out(8 + text.size() + at);
  const std::uint64_t len = text.size();
  std::memcpy(out.data(), &len, 8);
  std::memcpy(out.data() + 8, text.data(), text.size());
  std::byte* p = out.data() + 8 + text.size();
  for (const auto& t : tensors) {
    std::uint64_t n = 1;
    for (auto d : t.shape) n *= d;
    for (std::uint64_t k = 0; k < n; ++k) {
      if (t.dtype == "F32") {
        std::memcpy(p, &t.values[k], 4);
        p += 4;
      } else {
        const auto v = static_cast<std::int64_t>(std::llround(t.values[k]));
        std::memcpy(p, &v, 8);
        p += 8;
      }
    }
  }
  return out;
}

/// Writes atomically: a temporary file beside `path`, then a rename over it.
inline void write_safetensors(const std::filesystem::path& path,
                              const std::vector<SafetensorsOut>& tensors,
                              const std::map<std::string, std::string>& metadata = {}) {
  const auto bytes = safetensors_bytes(tensors, metadata);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw SafetensorsError("safetensors: cannot write " + tmp.string());
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw SafetensorsError("safetensors: write failed for " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace lookaround::adapters
