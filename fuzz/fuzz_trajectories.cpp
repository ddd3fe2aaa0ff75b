// libFuzzer target: trajectories.json (evaluation/trajectories.hpp, over io/json.hpp's parser),
// then the behaviour statistics and their markdown, which size their tables from what was read.
#include <lookaround/evaluation/behaviour.hpp>
#include <lookaround/evaluation/trajectories.hpp>

#include <string_view>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lookaround::fuzz::expect_clean([&] {
    const auto set = lookaround::evaluation::parse_trajectories(text);
    const auto b = lookaround::evaluation::behaviour(set);
    (void)lookaround::evaluation::behaviour_markdown(b);
  });
  return 0;
}
