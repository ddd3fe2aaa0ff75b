// Fingerprint: a 64-bit FNV-1a style hash over 8-byte words, for cache keys and file names
// (not for security: anyone can make two inputs collide).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace lookaround {

/// A 64-bit FNV-1a style hash for cache keys and file names (not for security).
class Fingerprint {
 public:
  /// Mixes n bytes (whole 8-byte words, then the rest one by one), then n itself.
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t k = 0;
    for (; k + 8 <= n; k += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + k, 8);
      mix(w);
    }
    for (; k < n; ++k) mix(p[k]);
    mix(n);
  }
  void u64(std::uint64_t v) { mix(v); }
  std::uint64_t value() const { return h_; }

 private:
  void mix(std::uint64_t w) { h_ = (h_ ^ w) * 0x100000001b3ULL; }
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

/// The fingerprint of n bytes.
inline std::uint64_t fingerprint_bytes(const void* data, std::size_t n) {
  Fingerprint f;
  f.bytes(data, n);
  return f.value();
}

}  // namespace lookaround
