// What built and runs this program, for run.json: the library's version and git commit, the
// compiler, the instruction sets the kernels were compiled for, and the CPU.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "lookaround/nn/precision.hpp"
#include "lookaround/version.hpp"

// Generated under the build tree by cmake/lookaroundGitCommit.cmake (and installed beside this
// header); absent when include/ is used without CMake.
#if __has_include("lookaround/git_commit.hpp")
#include "lookaround/git_commit.hpp"
#endif

namespace lookaround::experiment {

/// The git commit the library was built from ("-dirty" when tracked files differed from it), or
/// "unknown" (a copy that is not a git checkout, or include/ used without CMake).
inline std::string git_commit() {
#ifdef LOOKAROUND_GIT_COMMIT
  return LOOKAROUND_GIT_COMMIT;
#else
  return "unknown";
#endif
}

/// The compiler and its version, e.g. "GCC 12.2.0" or "clang 14.0.6".
inline std::string compiler() {
#if defined(__clang__)
  return "clang " __clang_version__;
#elif defined(__GNUC__)
  return "GCC " __VERSION__;
#else
  return "unknown";
#endif
}

/// The register width the hand-written kernels compute in (nn/kernels/simd.hpp decides it at
/// compile time): "avx512", "avx2+fma" or "portable".
inline std::string kernel_isa() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "avx2+fma";
#else
  return "portable";
#endif
}

/// The instruction-set extensions this build was compiled for that the kernels use:
/// avx2, fma, avx512f, avx512bw and avx512_bf16 (bf16 multiply-adds run natively only with the
/// last two, nn::bf16_hardware(); elsewhere --precision bf16 is emulated in fp32).
inline std::vector<std::string> cpu_features() {
  std::vector<std::string> f;
#ifdef __AVX2__
  f.emplace_back("avx2");
#endif
#ifdef __FMA__
  f.emplace_back("fma");
#endif
#ifdef __AVX512F__
  f.emplace_back("avx512f");
#endif
#ifdef __AVX512BW__
  f.emplace_back("avx512bw");
#endif
#ifdef __AVX512BF16__
  f.emplace_back("avx512_bf16");
#endif
  return f;
}

/// The CPU's model name (Linux's /proc/cpuinfo), or "unknown".
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
    }
  return "unknown";
}

}  // namespace lookaround::experiment
