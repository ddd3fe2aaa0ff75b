// with_constant: a runtime size turned into a compile-time one, for the kernels whose register
// blocks need their sizes at compile time.
#pragma once

#include <type_traits>
#include <utility>

namespace lookaround::nn::kernels {

/// Calls f(std::integral_constant<int, v>{}) with v = n clamped to [Lo, Hi]: a runtime size
/// picks the kernel compiled for it (register blocks need their sizes at compile time).
template <int Lo, int Hi, class F>
void with_constant(int n, F&& f) {
  if constexpr (Lo == Hi)
    f(std::integral_constant<int, Lo>{});
  else if (n <= Lo)
    f(std::integral_constant<int, Lo>{});
  else
    with_constant<Lo + 1, Hi>(n, std::forward<F>(f));
}

}  // namespace lookaround::nn::kernels
