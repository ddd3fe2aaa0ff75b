// Prints the parameter count and the forward multiply-adds per glimpse (batch 1) of the 2019
// LookAroundModel and the MaskedCompletionModel on the SUN360 and ModelNet geometries, beside each
// other. Multiply-adds are counted from the layers' shapes (GEMMs, convolutions, attention's two
// products); element-wise work (norms, activations, softmax, pooling) is left out. Parameter
// counts are the models' own; the program checks its formulas against them. It then times one
// training episode (batch 32, T = 4, decoding and both heads at every glimpse, forward and
// backward) of each, the median of 5, as a ratio (a shared machine: the ratio, not the seconds).
#include <chrono>
#include <cstdio>
#include <lookaround/model/look_around_model.hpp>
#include <lookaround/model/masked_completion_model.hpp>
#include <lookaround/nn/mse_loss.hpp>
#include <stdexcept>
#include <string>
#include <support/timing.hpp>
#include <vector>

using namespace lookaround;

namespace {

template <class M>
long long count_parameters(M& m) {
  long long n = 0;
  for (auto* p : m.parameters()) n += p->size();
  return n;
}

// One PolicyHead: Linear(in, 128), Linear(128, 128), BatchNorm, Linear(128, out).
long long head_macs(long long in, long long out) {
  return in * 128 + 128 * 128 + 128 * out;
}

// The 2019 model, one glimpse with every part: SENSE, FUSE, the LSTM, ACT, critic, DECODE.
template <ViewgridGeometry G>
long long lookaround_macs() {
  using Enc = model::ImageEncoder<G, float>;
  using Dec = model::ViewgridDecoder<G, float>;
  long long macs = 0, size = G::height, in = G::channels;
  for (int s = 0; s < Enc::pools; ++s) {  // Conv(5, pad 2) at the current size, then a pool
    const long long out = Enc::stage_channels(s);
    macs += in * out * 25 * size * size;
    size = (size - 3) / 2 + 1;
    in = out;
  }
  macs += Enc::flat_features * 256 + 3 * 16 + (256 + 16) * 256 + 256 * 256;
  macs += 4LL * 256 * (256 + 256);  // the LSTM's gates
  const long long act = model::LookAroundModel<G>::act_features;
  macs += head_macs(act, paper_actions::size) + head_macs(act, 1);
  macs += 256LL * 64 * 16;  // DECODE's Linear to 64 x 4 x 4
  for (int k = 0; k < Dec::ups; ++k) {
    const long long side = 4LL << k;  // a transposed convolution scatters each input pixel
    macs += Dec::up_in(k) * Dec::up_out(k) * 25 * side * side;
  }
  return macs;
}

// One pre-norm transformer block over n tokens of e features.
long long block_macs(long long n, long long e, long long ratio) {
  return n * (4 * e * e + 2 * ratio * e * e) + 2 * n * n * e;
}

// The masked completion model's glimpse t (0-based): L = (t + 1) P tokens in memory.
template <ViewgridGeometry G>
long long mae_macs(const model::MaskedCompletionOptions& a, int t) {
  const long long E = model::MaskedCompletionModel<G>::hidden, Ed = a.decoder_embed;
  const long long p = a.patch == 0 ? G::height / 2 : a.patch;
  const long long P = (G::height / p) * (G::width / p), L = (t + 1) * P, Q = G::views * P;
  long long macs = P * E * G::channels * p * p;  // patch embedding
  for (int i = 0; i < a.depth; ++i) macs += block_macs(L, E, a.mlp_ratio);
  const long long act = model::MaskedCompletionModel<G>::act_features;
  macs += head_macs(act, paper_actions::size) + head_macs(act, 1);
  macs += L * E * Ed;  // decoder.embed
  for (int i = 0; i < a.decoder_depth; ++i) macs += block_macs(L + Q, Ed, a.mlp_ratio);
  macs += Q * Ed * G::channels * p * p;  // decoder.pred
  return macs;
}

// The formula's parameter count of the masked completion model, checked against the model's.
template <ViewgridGeometry G>
long long mae_parameters(const model::MaskedCompletionOptions& a) {
  const long long E = model::MaskedCompletionModel<G>::hidden, Ed = a.decoder_embed;
  const long long p = a.patch == 0 ? G::height / 2 : a.patch, r = a.mlp_ratio;
  const auto block = [r](long long e) {
    return 4 * e + 4 * e * e + 4 * e + 2 * r * e * e + r * e + e;
  };
  const long long act = model::MaskedCompletionModel<G>::act_features;
  const auto head = [](long long in, long long out) {
    return in * 128 + 128 + 128 * 128 + 128 + 2 * 128 + 128 * out + out;
  };
  return E * G::channels * p * p + E + a.depth * block(E) + 2 * E + head(act, paper_actions::size) +
         head(act, 1) + E * Ed + Ed + Ed + a.decoder_depth * block(Ed) + 2 * Ed +
         Ed * G::channels * p * p + G::channels * p * p;
}

// Seconds of one training episode: T glimpses forward (random views and motions), the MSE at
// every glimpse and random logit and value gradients, backward through time.
template <class Model>
double episode_seconds(Model& m, int B, int T, Rng& rng) {
  using G = typename Model::geometry;
  using Tensor = nn::Tensor<float>;
  std::vector<typename Model::StepCache> caches(static_cast<std::size_t>(T));
  std::vector<Tensor> views, proprio;
  for (int t = 0; t < T; ++t) {
    Tensor v(B, G::view_size), p(B, 4);
    for (Eigen::Index k = 0; k < v.size(); ++k) v.data()[k] = static_cast<float>(uniform01(rng));
    for (int b = 0; b < B; ++b)
      p.row(b) << 0, static_cast<float>(t > 0), static_cast<float>(b % G::elevations),
          static_cast<float>(t % G::azimuths);
    views.push_back(v);
    proprio.push_back(p);
  }
  const Tensor target = Tensor::Zero(B, G::grid_size);
  const Tensor d_logits = Tensor::Constant(B, paper_actions::size, 1e-3f);
  const Tensor d_value = Tensor::Constant(B, 1, 1e-3f);
  std::vector<double> runs;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto zero = m.zero_state(B);
    for (int t = 0; t < T; ++t)
      m.step(views[t], proprio[t], t, t == 0 ? zero : caches[t - 1].state, caches[t]);
    Tensor dp, dh, dc;
    for (int t = T - 1; t >= 0; --t) {
      nn::mse_loss(caches[t].prediction, target, dp, 1.0);
      m.backward_step(caches[t], &dp, &d_logits, &d_value, dh, dc);
    }
    runs.push_back(bench::seconds_since(t0));
  }
  return bench::median(runs);
}

template <ViewgridGeometry G>
void report(const char* name, int T) {
  model::LookAroundModel<G> paper;
  model::MaskedCompletionModel<G> mae;
  const auto& a = mae.architecture();
  const long long np = count_parameters(paper), nm = count_parameters(mae);
  if (nm != mae_parameters<G>(a))
    throw std::logic_error(std::string("model_size: the MAE parameter formula is off for ") + name);
  const double paper_m = lookaround_macs<G>() * 1e-6;
  double mean = 0;
  std::string per;
  for (int t = 0; t < T; ++t) {
    const double m = mae_macs<G>(a, t) * 1e-6;
    mean += m / T;
    per += (t ? ", " : "") + std::to_string(m).substr(0, 5);
  }
  std::printf("%-9s 2019 model: %9lld parameters, %6.2f M multiply-adds per glimpse\n", name, np,
              paper_m);
  std::printf(
      "%-9s MAE model:  %9lld parameters (x%.2f), %6.2f M multiply-adds per glimpse on "
      "average over T = %d (x%.2f; glimpse by glimpse %s)\n",
      name, nm, static_cast<double>(nm) / np, mean, T, mean / paper_m, per.c_str());
  std::printf(
      "          MAE: E %d, %d encoder blocks, %d heads, decoder E %d x %d blocks, patch %d,"
      " %d tokens per view\n",
      model::MaskedCompletionModel<G>::hidden, a.depth, a.heads, a.decoder_embed, a.decoder_depth,
      a.patch, mae.tokens_per_view());
  Rng rng(1);
  paper.reset_parameters(rng);
  mae.reset_parameters(rng);
  paper.set_training(true);
  mae.set_training(true);
  const double sp = episode_seconds(paper, 32, T, rng), sm = episode_seconds(mae, 32, T, rng);
  std::printf(
      "          training episode (batch 32, T = %d, forward + backward): 2019 %.3f s, "
      "MAE %.3f s (x%.2f)\n",
      T, sp, sm, sm / sp);
}

}  // namespace

int main() {
  report<sun360>("sun360", 4);
  report<modelnet>("modelnet", 4);
  return 0;
}
