// Named scratch buffers (kernels/scratch.hpp): grow-only, and always on Eigen's largest packet
// alignment, which the kernels' bit-for-bit reproducibility across processes relies on.
#include <catch2/catch.hpp>
#include <cstdint>
#include <lookaround/nn/kernels/scratch.hpp>

namespace scratch_test {

struct TagA {};
struct TagB {};

template <class Tag, class S>
std::uintptr_t address(Eigen::Index n) {
  return reinterpret_cast<std::uintptr_t>(lookaround::nn::kernels::scratch<Tag, S>(n));
}

TEST_CASE("scratch buffers start on Eigen's largest packet alignment at every size", "[nn]") {
  // Growing reallocates; small sizes come from malloc's 16-byte bins, large ones from mmap.
  for (Eigen::Index n : {1, 3, 17, 1000, 4097, 300000, 2000000}) {
    CHECK(address<TagA, float>(n) % EIGEN_MAX_ALIGN_BYTES == 0);
    CHECK(address<TagB, double>(n + 1) % EIGEN_MAX_ALIGN_BYTES == 0);
  }
}

TEST_CASE("a scratch buffer keeps its address unless it must grow, and tags do not share", "[nn]") {
  const auto big = address<TagA, float>(5000);
  CHECK(address<TagA, float>(10) == big);
  CHECK(address<TagB, float>(10) != big);
  float* p = lookaround::nn::kernels::scratch<TagA, float>(5000);
  p[4999] = 1.5f;  // the whole requested size is usable
  CHECK(lookaround::nn::kernels::scratch<TagA, float>(5000)[4999] == 1.5f);
}

}  // namespace scratch_test
