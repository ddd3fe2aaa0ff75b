// libFuzzer target: PNG and JPEG decoding (io/image_decoder.hpp); the size picks the channels
// asked for, so that every conversion is reached.
#include <lookaround/io/image_decoder.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lookaround::fuzz::expect_clean([&] {
    const lookaround::Image img =
        lookaround::decode_image(data, size, static_cast<int>(size % 5), "fuzz");
    img.validate("fuzz");
  });
  return 0;
}
