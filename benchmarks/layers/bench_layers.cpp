// Forward + backward (input gradient included) of every layer of the published network at its
// published shape and batch 32, named as in the model's state_dict. GFLOP/s counts the
// multiply-adds of forward, weight gradient and input gradient (2 flops each); for layers
// without a GEMM it counts one flop per input element touched, a rough rate only.
// benchmarks/compare_pytorch.py times the same shapes in PyTorch.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <charconv>
#include <cstdio>

#include <lookaround/core/parallel.hpp>
#include <lookaround/nn/avg_pool2d.hpp>
#include <lookaround/nn/batch_norm1d.hpp>
#include <lookaround/nn/conv2d.hpp>
#include <lookaround/nn/conv_transpose2d.hpp>
#include <lookaround/nn/leaky_relu.hpp>
#include <lookaround/nn/linear.hpp>
#include <lookaround/nn/lstm.hpp>
#include <lookaround/nn/max_pool2d.hpp>
#include <lookaround/nn/multi_head_attention.hpp>
#include <lookaround/nn/relu.hpp>
#include <string>
#include <support/fp32_peak.hpp>

namespace {

using namespace lookaround;
constexpr int batch = 32;

nn::Tensor<float> filled(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  nn::Tensor<float> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = static_cast<float>(normal01(rng));
  return t;
}

// Times forward(x, y, cache) + backward(dy, &dx, cache) of a layer with in/out widths.
template <class Layer>
void run_layer(benchmark::State& state, Layer& layer, Eigen::Index in, Eigen::Index out,
               double flops) {
  Rng rng(1);
  const auto x = filled(batch, in, rng);
  const auto dy = filled(batch, out, rng);
  nn::Tensor<float> y, dx;
  typename Layer::Cache cache;
  // One untimed pass first: it sizes y, dx and the cache, which then persist as in training.
  // Otherwise a run of few iterations (large layers) mostly times the page faults of first
  // touching tens of MB, which cost ~20 us each on this virtual machine.
  layer.forward(x, y, cache);
  layer.backward(dy, &dx, cache);
  for (auto _ : state) {
    layer.forward(x, y, cache);
    layer.backward(dy, &dx, cache);
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

template <class Layer>
void reset(Layer& layer) {
  Rng rng(2);
  layer.reset_parameters(nn::Init::pytorch, rng);
}

void conv(benchmark::State& state, int cin, int cout, int size) {
  nn::Conv2d<float> layer(cin, cout, 5, 1, 2, size, size);
  reset(layer);
  const double macs = double(batch) * cout * layer.out_height() * layer.out_width() * cin * 25;
  run_layer(state, layer, layer.in_features(), layer.out_features(), 3 * 2 * macs);
}

void deconv(benchmark::State& state, int cin, int cout, int size,
            nn::Precision precision = nn::Precision::fp32) {
  nn::ConvTranspose2d<float> layer(cin, cout, 5, 2, 2, 1, size, size);
  reset(layer);
  layer.set_precision(precision);
  const double macs = double(batch) * cin * size * size * cout * 25;
  run_layer(state, layer, layer.in_features(), layer.out_features(), 3 * 2 * macs);
}

// Forward only (inference: the evaluator's and the deployed agent's DECODE).
void deconv_forward(benchmark::State& state, int cin, int cout, int size, nn::Precision precision) {
  nn::ConvTranspose2d<float> layer(cin, cout, 5, 2, 2, 1, size, size);
  reset(layer);
  layer.set_precision(precision);
  Rng rng(1);
  const auto x = filled(batch, layer.in_features(), rng);
  nn::Tensor<float> y;
  layer.forward(x, y);
  for (auto _ : state) {
    layer.forward(x, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  const double macs = double(batch) * cin * size * size * cout * 25;
  state.counters["GFLOP/s"] =
      benchmark::Counter(2 * macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void max_pool(benchmark::State& state, int channels, int size) {
  nn::MaxPool2d<float> layer(channels, 3, 2, size, size);
  run_layer(state, layer, layer.in_features(), layer.out_features(),
            2.0 * batch * layer.out_features() * 9);
}

void avg_pool(benchmark::State& state, int channels, int size) {
  nn::AvgPool2d<float> layer(channels, 3, 2, size, size);
  run_layer(state, layer, layer.in_features(), layer.out_features(),
            2.0 * batch * layer.out_features() * 9);
}

void linear(benchmark::State& state, int in, int out) {
  nn::Linear<float> layer(in, out);
  reset(layer);
  run_layer(state, layer, in, out, 3 * 2.0 * batch * in * out);
}

void batch_norm(benchmark::State& state, int features) {
  nn::BatchNorm1d<float> layer(features);
  run_layer(state, layer, features, features, 10.0 * batch * features);
}

void relu(benchmark::State& state, int features) {
  nn::ReLU<float> layer;
  run_layer(state, layer, features, features, 2.0 * batch * features);
}

void leaky_relu(benchmark::State& state, double slope, int features) {
  nn::LeakyReLU<float> layer(slope);
  run_layer(state, layer, features, features, 2.0 * batch * features);
}

// Self-attention over rows of `tokens` tokens of `embed` features; the multiply-adds of the
// projections (4 E^2 per token) and of the scores and their weighted sum (2 L E per token),
// three times (forward, weight and input gradients).
void attention(benchmark::State& state, int tokens, int embed, int heads) {
  nn::MultiHeadAttention<float> layer(embed, heads);
  Rng rng(1);
  layer.reset_parameters(rng);
  const double per_token = 4.0 * embed * embed + 2.0 * tokens * embed;
  run_layer(state, layer, tokens * embed, tokens * embed, 3 * 2.0 * batch * tokens * per_token);
}

// One LSTM step forward and its backward step (gradient from h only).
void lstm_step(benchmark::State& state, int in, int hidden) {
  nn::LSTM<float> layer(in, hidden);
  reset(layer);
  Rng rng(1);
  const auto x = filled(batch, in, rng);
  const auto dh = filled(batch, hidden, rng);
  const nn::Tensor<float> none;
  auto prev = layer.zero_state(batch);
  prev.h = filled(batch, hidden, rng);
  prev.c = filled(batch, hidden, rng);
  nn::LSTM<float>::State next;
  nn::LSTM<float>::StepCache cache;
  nn::Tensor<float> dx, dh_prev, dc_prev;
  layer.forward_step(x, prev, next, cache);  // untimed, sizes the buffers (see run_layer)
  layer.backward_step(dh, none, cache, &dx, dh_prev, dc_prev);
  for (auto _ : state) {
    layer.forward_step(x, prev, next, cache);
    layer.backward_step(dh, none, cache, &dx, dh_prev, dc_prev);
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(3 * 2.0 * batch * (in + hidden) * 4 * hidden * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate);
}

// Forward alone at batch 1 (the deployed agent's act-only glimpse), layer by layer.
template <class Layer>
void forward_1(benchmark::State& state, const Layer& layer, Eigen::Index in) {
  Rng rng(1);
  const auto x = filled(1, in, rng);
  nn::Tensor<float> y;
  layer.forward(x, y);  // untimed, sizes y
  for (auto _ : state) {
    layer.forward(x, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}

void conv_1(benchmark::State& state, int cin, int cout, int size) {
  nn::Conv2d<float> layer(cin, cout, 5, 1, 2, size, size);
  reset(layer);
  forward_1(state, layer, layer.in_features());
  const double macs = double(cout) * layer.out_height() * layer.out_width() * cin * 25;
  state.counters["GFLOP/s"] =
      benchmark::Counter(2 * macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The FP32 peak of the same threads (support/fp32_peak.hpp), the reference of each layer's
// share of peak; its GFLOP/s counter is the peak, its time is meaningless.
void fp32_peak(benchmark::State& state) {
  double peak = 0;
  for (auto _ : state) peak = std::max(peak, bench::measured_fp32_peak_gflops());
  state.counters["GFLOP/s"] = peak;
}

// name, function; in the order the network runs them, after the peak.
void register_all() {
  const auto add = [](const std::string& name, auto fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMillisecond);
  };
  benchmark::RegisterBenchmark("fp32.peak", fp32_peak)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  add("sense.conv1", [](benchmark::State& s) { conv(s, 3, 32, 32); });
  add("sense.pool1", [](benchmark::State& s) { max_pool(s, 32, 32); });
  add("sense.relu1", [](benchmark::State& s) { relu(s, 32 * 15 * 15); });
  add("sense.conv2", [](benchmark::State& s) { conv(s, 32, 32, 15); });
  add("sense.pool2", [](benchmark::State& s) { avg_pool(s, 32, 15); });
  add("sense.conv3", [](benchmark::State& s) { conv(s, 32, 64, 7); });
  add("sense.pool3", [](benchmark::State& s) { avg_pool(s, 64, 7); });
  add("sense.fc", [](benchmark::State& s) { linear(s, 576, 256); });
  add("proprio.fc", [](benchmark::State& s) { linear(s, 3, 16); });
  add("fuse.fc1", [](benchmark::State& s) { linear(s, 272, 256); });
  add("fuse.fc2", [](benchmark::State& s) { linear(s, 256, 256); });
  add("fuse.bn", [](benchmark::State& s) { batch_norm(s, 256); });
  add("aggregate.lstm_step", [](benchmark::State& s) { lstm_step(s, 256, 256); });
  add("act.fc1", [](benchmark::State& s) { linear(s, 261, 128); });
  add("act.fc2", [](benchmark::State& s) { linear(s, 128, 128); });
  add("act.bn", [](benchmark::State& s) { batch_norm(s, 128); });
  add("act.fc3", [](benchmark::State& s) { linear(s, 128, 25); });
  add("decode.bn", [](benchmark::State& s) { batch_norm(s, 256); });
  add("decode.fc", [](benchmark::State& s) { linear(s, 256, 1024); });
  add("decode.lrelu0", [](benchmark::State& s) { leaky_relu(s, 0.2, 1024); });
  add("decode.deconv1", [](benchmark::State& s) { deconv(s, 64, 256, 4); });
  add("decode.deconv2", [](benchmark::State& s) { deconv(s, 256, 128, 8); });
  add("decode.deconv3", [](benchmark::State& s) { deconv(s, 128, 96, 16); });
  // bf16 operands in the forward and input gradient (the weight gradient stays fp32).
  constexpr auto bf16 = nn::Precision::bf16;
  add("decode.deconv1.bf16", [=](benchmark::State& s) { deconv(s, 64, 256, 4, bf16); });
  add("decode.deconv2.bf16", [=](benchmark::State& s) { deconv(s, 256, 128, 8, bf16); });
  add("decode.deconv3.bf16", [=](benchmark::State& s) { deconv(s, 128, 96, 16, bf16); });
  for (const auto p : {nn::Precision::fp32, bf16}) {
    const std::string tag = std::string(".forward.") + nn::to_string(p);
    add("decode.deconv2" + tag, [=](benchmark::State& s) { deconv_forward(s, 256, 128, 8, p); });
    add("decode.deconv3" + tag, [=](benchmark::State& s) { deconv_forward(s, 128, 96, 16, p); });
  }
  add("decode.lrelu3", [](benchmark::State& s) { leaky_relu(s, 0.8, 96 * 32 * 32); });
  // A transformer encoder's self-attention (not in the 2019 network): 16 tokens of 128, 4 heads.
  add("mae.attn", [](benchmark::State& s) { attention(s, 16, 128, 4); });
  // SENSE forward at batch 1, in microseconds: most of an act-only glimpse.
  const auto add_us = [](const std::string& name, auto fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMicrosecond);
  };
  add_us("batch1.sense.conv1", [](benchmark::State& s) { conv_1(s, 3, 32, 32); });
  add_us("batch1.sense.pool1", [](benchmark::State& s) {
    forward_1(s, nn::MaxPool2d<float>(32, 3, 2, 32, 32), 32 * 32 * 32);
  });
  add_us("batch1.sense.conv2", [](benchmark::State& s) { conv_1(s, 32, 32, 15); });
  add_us("batch1.sense.pool2", [](benchmark::State& s) {
    forward_1(s, nn::AvgPool2d<float>(32, 3, 2, 15, 15), 32 * 15 * 15);
  });
  add_us("batch1.sense.conv3", [](benchmark::State& s) { conv_1(s, 32, 64, 7); });
  add_us("batch1.sense.fc", [](benchmark::State& s) {
    nn::Linear<float> layer(576, 256);
    reset(layer);
    forward_1(s, layer, 576);
  });
}

}  // namespace

int main(int argc, char** argv) {
  // --threads=N (ours; default min(2, hardware threads)) is taken out before Google Benchmark
  // reads the rest.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--threads=", 0) != 0) {
      argv[kept++] = argv[i];
      continue;
    }
    const std::string value = arg.substr(10);
    int threads = 0;
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), threads);
    if (error != std::errc() || end != value.data() + value.size() || threads < 1) {
      std::fprintf(stderr, "bench_layers: --threads wants a positive integer, got '%s'\n",
                   value.c_str());
      return 1;
    }
    lookaround::set_thread_count(threads);
  }
  argc = kept;
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
