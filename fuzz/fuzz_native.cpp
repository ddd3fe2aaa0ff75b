// libFuzzer target: native dataset files (data/native_format.hpp) read for both presets.
#include <lookaround/data/native_format.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto path = lookaround::fuzz::scratch_path(".lkd");
  lookaround::fuzz::write_file(path, data, size);
  lookaround::fuzz::expect_clean([&] { (void)lookaround::load_native<lookaround::sun360>(path); });
  lookaround::fuzz::expect_clean(
      [&] { (void)lookaround::load_native<lookaround::modelnet>(path); });
  return 0;
}
