// shuffle: a Fisher-Yates permutation drawn from the library's Rng, portable across standard
// libraries (std::shuffle's draws are not specified), and the shuffled order 0..n-1.
#pragma once

#include <numeric>
#include <utility>
#include <vector>

#include "lookaround/core/random.hpp"

namespace lookaround {

/// Permutes v uniformly: for k = n..2, swaps v[k - 1] with v[uniform_index(rng, k)].
template <class T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (std::size_t k = v.size(); k > 1; --k) std::swap(v[k - 1], v[uniform_index(rng, k)]);
}

/// 0..n-1 in an order drawn by shuffle.
inline std::vector<std::size_t> shuffled_order(std::size_t n, Rng& rng) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  shuffle(order, rng);
  return order;
}

}  // namespace lookaround
