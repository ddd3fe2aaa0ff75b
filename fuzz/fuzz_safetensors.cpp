// libFuzzer target: a safetensors buffer (adapters/safetensors.hpp) parsed strictly, then loaded
// into a small LookAroundModel by the published names (adapters/model_weights.hpp).
#include <lookaround/adapters/model_weights.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using Small = lookaround::Geometry<2, 4, 8, 8, 3>;  // the tests' published_small geometry
  static lookaround::model::LookAroundModel<Small> model;
  lookaround::fuzz::expect_clean([&] {
    const auto view = lookaround::adapters::parse_safetensors(data, size);
    (void)lookaround::adapters::load_safetensors_into(model, view);
  });
  return 0;
}
