// The largest single allocation of the test program while a probe runs: replaces the global
// operator new, so it is compiled on its own (outside the folder's unity translation unit, where
// GCC would see free() meet operator new and warn).
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> probing{false};
std::atomic<std::size_t> largest{0};
}  // namespace

void allocation_probe_start() {
  largest = 0;
  probing = true;
}
std::size_t allocation_probe_stop() {
  probing = false;
  return largest;
}

void* operator new(std::size_t n) {
  if (probing.load(std::memory_order_relaxed) && n > largest.load(std::memory_order_relaxed))
    largest.store(n, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
// The nothrow forms too (Catch2 uses them): every allocation form that pairs with the deletes
// above must come from malloc, or AddressSanitizer reports a mismatch.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (probing.load(std::memory_order_relaxed) && n > largest.load(std::memory_order_relaxed))
    largest.store(n, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
