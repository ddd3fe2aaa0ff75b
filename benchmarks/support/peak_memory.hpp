// The calling process's peak resident memory, for the benchmarks' memory figures.
#pragma once

#include <sys/resource.h>

#include <fstream>
#include <string>

namespace lookaround::bench {

/// Peak resident set size in MiB: /proc/self/status's VmHWM where there is one, else
/// getrusage's ru_maxrss. Why not ru_maxrss first: Linux keeps it across exec, so a program
/// started from a large parent (compare_pytorch.py, after it imported PyTorch) would report the
/// parent's resident size at the fork instead of its own (226 against 193 MiB, measured).
inline double peak_memory_mib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kib = 0;
      if (status >> kib) return kib / 1024.0;
      break;
    }
    std::getline(status, key);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

}  // namespace lookaround::bench
