// bf16 inference forward of Conv2d's direct kernels (kernels/direct_conv_bf16.hpp): emulated it
// is fp32 on rounded weights and inputs bit for bit, the vdpbf16ps kernel matches that up to the
// order of fp32 additions on every split (samples, rows, channel blocks), and the error against
// fp32 is bf16's. (Test cases inside the namespace: a folder's test files build as one unit.)
#include <catch2/catch.hpp>
#include <lookaround/core/parallel.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/kernels/bf16.hpp>

using namespace lookaround;

namespace conv2d_bf16_test {

nn::Tensor<float> normal_of(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  nn::Tensor<float> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = static_cast<float>(normal01(rng));
  return t;
}
nn::Tensor<float> rounded(nn::Tensor<float> t) {
  nn::kernels::round_to_bf16(t.data(), t.size());
  return t;
}

struct Threads {
  int saved = thread_count();
  explicit Threads(int n) { set_thread_count(n); }
  ~Threads() { set_thread_count(saved); }
};

struct Shape {
  int cin, cout, kernel, padding, size;
};

nn::Tensor<float> run(const nn::kernels::DirectConvLayer<float>& k, const nn::Tensor<float>& w,
                      const nn::Tensor<float>& b, const nn::Tensor<float>& x, nn::Precision p,
                      bool emulate, Eigen::Index out_features) {
  nn::Tensor<float> y = nn::Tensor<float>::Constant(x.rows(), out_features, -7.0f);
  k.run_forward(w.data(), b.data(), x.data(), x.rows(), y.data(), p, emulate);
  return y;
}

TEST_CASE("bf16 Conv2d forward: emulated = fp32 on rounded operands, vdpbf16ps matches it",
          "[nn][kernels][bf16]") {
  Rng rng(12);
  // SENSE's second and third convolutions, an odd input channel count (a half-empty pair), a
  // 3 x 3 kernel, and output channels that do not fill the last register block.
  const Shape shapes[] = {{32, 32, 5, 2, 15},
                          {32, 64, 5, 2, 7},
                          {17, 32, 5, 2, 9},
                          {16, 48, 3, 1, 10},
                          {32, 40, 5, 2, 8}};
  for (const Shape& s : shapes)
    for (int batch : {1, 2, 5})
      for (int threads : {1, 2}) {
        INFO(s.cin << "->" << s.cout << " k" << s.kernel << " at " << s.size << ", batch " << batch
                   << ", " << threads << " threads");
        const Threads t(threads);
        nn::Conv2d<float> layer(s.cin, s.cout, s.kernel, 1, s.padding, s.size, s.size, "c");
        layer.reset_parameters(nn::Init::pytorch, rng);
        const nn::Tensor<float> w = layer.weight().value, b = normal_of(1, s.cout, rng);
        const auto x = normal_of(batch, layer.in_features(), rng);
        const nn::kernels::DirectConvLayer<float> k(s.cin, s.cout, s.kernel, s.padding, s.size,
                                                    s.size);
        REQUIRE_FALSE(k.forward.along_rows);
        const Eigen::Index n = layer.out_features();
        const auto fp32 = run(k, w, b, x, nn::Precision::fp32, true, n);
        const auto on_rounded = run(k, rounded(w), b, rounded(x), nn::Precision::fp32, true, n);
        const auto emulated = run(k, w, b, x, nn::Precision::bf16, true, n);
        CHECK(emulated == on_rounded);
        // bf16's error: each operand rounded to 8 bits of mantissa, sums of ~400 products.
        const double scale = fp32.cwiseAbs().maxCoeff();
        CHECK((emulated - fp32).cwiseAbs().maxCoeff() <= 2e-2 * scale);
        CHECK((emulated - fp32).cwiseAbs().maxCoeff() > 0);  // it did round
        if (nn::bf16_hardware()) {
          const auto hardware = run(k, w, b, x, nn::Precision::bf16, false, n);
          CHECK((hardware - emulated).cwiseAbs().maxCoeff() <= 1e-5 * scale);
        }
      }
}

TEST_CASE("Conv2d's inference forward takes a precision; fp32 is the default's bits",
          "[nn][bf16]") {
  Rng rng(13);
  const Threads t(2);
  nn::Conv2d<float> conv2(32, 32, 5, 1, 2, 15, 15, "conv2");
  conv2.reset_parameters(nn::Init::xavier, rng);
  const auto x = normal_of(1, conv2.in_features(), rng);
  nn::Tensor<float> by_default, fp32, bf16;
  conv2.forward(x, by_default);
  conv2.forward(x, fp32, nn::Precision::fp32);
  conv2.forward(x, bf16, nn::Precision::bf16);
  CHECK(fp32 == by_default);
  CHECK(bf16 != fp32);
  CHECK((bf16 - fp32).cwiseAbs().maxCoeff() <= 2e-2 * fp32.cwiseAbs().maxCoeff());

  // SENSE's first convolution (3 input channels) runs along rows, which has no bf16 kernel:
  // it stays fp32, bit for bit.
  nn::Conv2d<float> conv1(3, 32, 5, 1, 2, 32, 32, "conv1");
  conv1.reset_parameters(nn::Init::xavier, rng);
  const auto image = normal_of(1, conv1.in_features(), rng);
  nn::Tensor<float> a, c;
  conv1.forward(image, a);
  conv1.forward(image, c, nn::Precision::bf16);
  CHECK(a == c);
}

}  // namespace conv2d_bf16_test
