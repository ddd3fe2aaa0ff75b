// libFuzzer target: the one-view error cache (sidekicks/one_view_cache.hpp), with the key the
// seed corpus was written for, so that mutations reach the tables past the key check.
#include <lookaround/sidekicks/one_view_cache.hpp>

#include "fuzz_seeds.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto path = lookaround::fuzz::scratch_path(".lkov");
  lookaround::fuzz::write_file(path, data, size);
  lookaround::fuzz::expect_clean([&] {
    (void)lookaround::sidekicks::load_one_view_tables<lookaround::sun360>(
        path, lookaround::fuzz::one_view_key);
  });
  return 0;
}
