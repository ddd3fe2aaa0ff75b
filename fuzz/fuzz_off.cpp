// libFuzzer target: the OFF mesh reader (objects/off_reader.hpp) on arbitrary text.
#include <lookaround/objects/off_reader.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lookaround::fuzz::expect_clean([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    (void)lookaround::parse_off(text, "fuzz.off");
  });
  return 0;
}
