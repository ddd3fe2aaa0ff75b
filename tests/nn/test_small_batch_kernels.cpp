// The act path's kernels at one or two rows: the blocked transpose that packs weights, the
// weight-split product of Linear and LSTM, and Conv2d's row split, each against the plain path.
#include <catch2/catch.hpp>
#include <lookaround/core/parallel.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/kernels/row_product.hpp>
#include <lookaround/nn/kernels/transpose.hpp>
#include <lookaround/nn/linear.hpp>
#include <lookaround/nn/lstm.hpp>
#include <vector>

using namespace lookaround;

namespace {

nn::Tensor<float> normal_tensor(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  nn::Tensor<float> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = static_cast<float>(normal01(rng));
  return t;
}

// The thread count restored however the test ends.
struct Threads {
  int saved = thread_count();
  explicit Threads(int n) { set_thread_count(n); }
  ~Threads() { set_thread_count(saved); }
};

}  // namespace

TEST_CASE("transpose copies every shape exactly, tiles and edges", "[nn][kernels]") {
  Rng rng(3);
  // Whole 16 x 16 tiles, edges of every width, and leading dimensions past the block.
  for (auto [rows, cols] : {std::pair{32, 800}, {16, 16}, {17, 33}, {3, 75}, {64, 5}, {1, 1}}) {
    INFO(rows << " x " << cols);
    const Eigen::Index lds = cols + 3, ldd = rows + 5;
    std::vector<float> src(static_cast<std::size_t>(rows * lds)), dst(cols * ldd, -1.0f);
    for (auto& v : src) v = static_cast<float>(normal01(rng));
    nn::kernels::transpose(src.data(), rows, cols, lds, dst.data(), ldd);
    bool exact = true, untouched = true;
    for (int c = 0; c < cols; ++c) {
      for (int r = 0; r < rows; ++r) exact = exact && dst[c * ldd + r] == src[r * lds + c];
      for (Eigen::Index r = rows; r < ldd; ++r) untouched = untouched && dst[c * ldd + r] == -1.0f;
    }
    CHECK(exact);
    CHECK(untouched);  // the padding between rows of dst is not written
  }
}

TEST_CASE("times_transposed at one or two rows: same bits on any thread count", "[nn][kernels]") {
  Rng rng(4);
  // 1024 x 256 is the LSTM's weight (split), 40 x 30 below the split threshold, 1000 rows not
  // a multiple of the split's block.
  for (auto [out, in] : {std::pair{1024, 256}, {40, 30}, {1000, 200}}) {
    const auto w = normal_tensor(out, in, rng);
    for (int rows : {1, 2, 3}) {
      INFO(out << " x " << in << ", " << rows << " rows");
      const auto x = normal_tensor(rows, in, rng);
      const auto start = normal_tensor(rows, out, rng);
      nn::Tensor<float> one, two, acc1 = start, acc2 = start;
      {
        Threads t(1);
        nn::kernels::times_transposed(x, w, one);
        nn::kernels::times_transposed(x, w, acc1, true);
      }
      {
        Threads t(2);
        nn::kernels::times_transposed(x, w, two);
        nn::kernels::times_transposed(x, w, acc2, true);
      }
      CHECK(one == two);
      CHECK(acc1 == acc2);
      const nn::Tensor<double> exact = x.cast<double>() * w.cast<double>().transpose();
      CHECK((one.cast<double>() - exact).cwiseAbs().maxCoeff() < 1e-4);
      CHECK((acc1.cast<double>() - exact - start.cast<double>()).cwiseAbs().maxCoeff() < 1e-4);
    }
  }
}

TEST_CASE("Linear and LSTM at batch 1 give the rows of the batched pass", "[nn][kernels]") {
  Rng rng(5);
  Threads t(2);
  nn::Linear<float> fc(576, 256);
  fc.reset_parameters(nn::Init::pytorch, rng);
  nn::LSTM<float> lstm(256, 256);
  lstm.reset_parameters(nn::Init::pytorch, rng);
  const auto x = normal_tensor(5, 576, rng);
  nn::Tensor<float> y, y1;
  fc.forward(x, y);
  auto state = lstm.zero_state(5);
  state.h = normal_tensor(5, 256, rng);
  state.c = normal_tensor(5, 256, rng);
  decltype(state) next, next1;
  lstm.forward_step(y, state, next);
  for (Eigen::Index r = 0; r < 5; ++r) {
    fc.forward(x.row(r), y1);
    CHECK((y1 - y.row(r)).cwiseAbs().maxCoeff() < 1e-5f);
    auto one = lstm.zero_state(1);
    one.h = state.h.row(r);
    one.c = state.c.row(r);
    lstm.forward_step(y.row(r), one, next1);
    CHECK((next1.h - next.h.row(r)).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK((next1.c - next.c.row(r)).cwiseAbs().maxCoeff() < 1e-5f);
  }
}

TEST_CASE("Conv2d at batch 1 splits rows over the threads: the batched pass's bits",
          "[nn][conv2d][kernels]") {
  Rng rng(6);
  // SENSE's three layers (the first with 3 input channels: direct forward, lowered input
  // gradient) and a shape whose rows do not split evenly.
  struct Shape {
    int cin, cout, size;
  };
  for (auto s : {Shape{3, 32, 32}, Shape{32, 32, 15}, Shape{32, 64, 7}, Shape{16, 20, 5}}) {
    INFO(s.cin << " -> " << s.cout << " at " << s.size);
    nn::Conv2d<float> layer(s.cin, s.cout, 5, 1, 2, s.size, s.size, "c");
    layer.reset_parameters(nn::Init::pytorch, rng);
    const auto x = normal_tensor(9, layer.in_features(), rng);
    nn::Tensor<float> batched, alone, alone_one_thread;
    Threads t(2);
    layer.forward(x, batched);
    for (Eigen::Index b = 0; b < x.rows(); ++b) {
      layer.forward(x.row(b), alone);
      CHECK(alone == batched.row(b));
    }
    set_thread_count(1);
    layer.forward(x.row(0), alone_one_thread);
    CHECK(alone_one_thread == batched.row(0));
  }
}
