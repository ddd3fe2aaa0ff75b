// Shared by the libFuzzer targets: a scratch file per process for readers that take a path, and
// the rule that a thrown exception must carry a message (anything else is a finding).
#pragma once

#include <unistd.h>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

namespace lookaround::fuzz {

/// A file in /dev/shm (or the temporary folder) private to this process, ending in `ext`.
inline std::filesystem::path scratch_path(const std::string& ext) {
  const std::filesystem::path dir =
      std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
  return dir / ("lookaround_fuzz_" + std::to_string(::getpid()) + ext);
}

inline void write_file(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the machine, not the input: stop the run
}

/// Runs `f`; a std::exception with a message is a correct outcome for hostile input.
template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    if (std::strlen(e.what()) == 0) std::abort();  // an error must say what went wrong
  }
}

}  // namespace lookaround::fuzz
