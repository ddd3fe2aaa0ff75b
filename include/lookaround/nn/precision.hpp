// Precision: what the layers that offer a choice multiply in — fp32 throughout, or bf16 operands
// with fp32 sums (the weights stay fp32 and are rounded as they are packed).
#pragma once

namespace lookaround::nn {

/// bf16 keeps fp32's exponent range with an 8-bit mantissa: a product of two bf16 values is
/// exact in fp32, so only the operands are rounded (to nearest even) and the sums are fp32's.
/// On a CPU with AVX512_BF16 the kernels then run twice as many multiply-adds per instruction
/// (vdpbf16ps); elsewhere they round the operands and compute in fp32, the same numerics
/// (up to the order of fp32 additions) without the speed.
enum class Precision { fp32, bf16 };

/// "fp32" or "bf16".
inline const char* to_string(Precision p) {
  return p == Precision::bf16 ? "bf16" : "fp32";
}

/// Whether this build has the bf16 multiply-add instructions (AVX512_BF16).
constexpr bool bf16_hardware() {
#if defined(__AVX512BF16__) && defined(__AVX512BW__)
  return true;
#else
  return false;
#endif
}

}  // namespace lookaround::nn
