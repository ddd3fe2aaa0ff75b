// What the ONNX Runtime check compares against (ctest onnx.*, tools/weights/onnx_check.sh): for a
// randomly initialised sun360 and modelnet model, recorded episodes of the deployed Agent (batch
// 1) and of the model at batch 8, every glimpse's inputs and outputs, with the model itself as
// safetensors. Hidden ([.]): onnx_check.sh runs it; writing 60 MB is no test of its own.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <lookaround/adapters/model_weights.hpp>
#include <lookaround/agent/agent.hpp>

using namespace lookaround;
using namespace lookaround::adapters;

namespace {
template <class G>
struct OnnxRecorder {
  using Model = model::LookAroundModel<G, paper_actions, float>;
  static constexpr int T = 8;
  std::vector<std::vector<float>> values;
  std::vector<SafetensorsOut> out;
  OnnxRecorder() { values.reserve(16 * T); }
  void add(const std::string& name, std::vector<std::uint64_t> shape, std::vector<float> v) {
    values.push_back(std::move(v));
    out.push_back({name, std::move(shape), values.back().data()});
  }
  void add(const std::string& name, const nn::Tensor<float>& x) {
    add(name, {static_cast<std::uint64_t>(x.rows()), static_cast<std::uint64_t>(x.cols())},
        std::vector<float>(x.data(), x.data() + x.size()));
  }
};

// A model with every tensor random: weights (Xavier), BatchNorm scales, shifts and statistics.
template <class G>
void onnx_randomize(model::LookAroundModel<G, paper_actions, float>& m, std::uint64_t seed) {
  Rng rng(seed);
  m.reset_parameters(rng);
  std::set<std::string> bn;
  for (auto* b : m.buffers())
    if (b->name.ends_with(".running_mean")) bn.insert(b->name.substr(0, b->name.size() - 13));
  for (auto* b : m.buffers())
    if (b->name.ends_with("running_var"))
      b->value = (b->value.array().setRandom().abs() + 0.5f).matrix();
    else if (b->name.ends_with("running_mean"))
      b->value = 0.1f * b->value.setRandom();
  for (auto* p : m.parameters()) {
    const std::string layer = p->name.substr(0, p->name.rfind('.'));
    if (!bn.count(layer)) continue;
    if (p->name.ends_with(".weight"))
      p->value = (1.0f + 0.2f * p->value.setRandom().array()).matrix();
    else
      p->value = 0.1f * p->value.setRandom();
  }
}

template <class G>
void onnx_record(const std::string& tag, std::uint64_t seed, const std::vector<double>& mean) {
  using R = OnnxRecorder<G>;
  using Model = typename R::Model;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(LOOKAROUND_TEST_OUTPUT_DIR) / "onnx";
  fs::create_directories(dir);
  Model m;
  onnx_randomize(m, seed);
  std::string mean_text;
  for (double v : mean) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    mean_text += (mean_text.empty() ? "" : ",") + std::string(b);
  }
  save_safetensors(m, dir / (tag + ".safetensors"), {{"mean", mean_text}, {"geometry", tag}});

  // The recorded viewgrids: random pixels, one per batch member.
  Rng rng(seed + 1);
  std::vector<std::uint8_t> grid(8 * G::views * G::view_size);
  for (auto& px : grid) px = static_cast<std::uint8_t>(rng() >> 56);
  auto view_of = [&](int member, GridPosition q) {
    return grid.data() + (static_cast<std::size_t>(member) * G::views +
                          static_cast<std::size_t>(q.elevation * G::azimuths + q.azimuth)) *
                             G::view_size;
  };
  for (const int batch : {1, 8}) {
    R rec;
    Model loaded(options_for(weights_layout(dir / (tag + ".safetensors"))));
    load_model_weights(loaded, dir / (tag + ".safetensors"));
    Model twin = loaded;  // the same weights at the batch size, with the critic and DECODE
    std::array<double, G::channels> mean_c{};
    for (int c = 0; c < G::channels; ++c) mean_c[c] = mean[c];
    Agent<G> agent(std::move(loaded), mean_c);
    twin.set_training(false);
    std::vector<GridPosition> pos(batch);
    std::vector<Proprioception> pro(batch);
    for (int b = 0; b < batch; ++b) {
      pos[b] = {(b + 1) % G::elevations, (3 * b) % G::azimuths};
      pro[b].elevation = pos[b].elevation;
    }
    std::set<int> chosen;
    int agent_action = 0;
    typename Model::State state = twin.zero_state(batch);
    typename Model::StepCache cache;
    nn::Tensor<float> views(batch, G::view_size), proprio(batch, 3), time(batch, 1),
        raw(batch, G::view_size);
    for (int t = 0; t < R::T; ++t) {
      const std::string k = std::to_string(t);
      for (int b = 0; b < batch; ++b) {
        const std::uint8_t* v = view_of(b, pos[b]);
        for (int c = 0; c < G::channels; ++c)
          for (int q = 0; q < G::pixels; ++q) {
            const int at = c * G::pixels + q;
            raw(b, at) = v[at];
            views(b, at) = static_cast<float>((static_cast<double>(v[at]) - mean[c]) / 255.0);
          }
        proprio.row(b) << static_cast<float>(pro[b].delta_elevation),
            static_cast<float>(pro[b].delta_azimuth), static_cast<float>(pro[b].elevation);
      }
      time.setConstant(static_cast<float>(t));
      twin.step(views, proprio, t, state, cache,
                {.decode = true, .act = true, .critic = true, .keep_caches = false});
      state = cache.state;
      if (batch == 1) {  // the deployed Agent: the same logits, state and prediction
        agent_action = agent.observe(view_of(0, pos[0]), pro[0], /*greedy=*/false);
        CHECK(agent.logits() == cache.logits);
        CHECK(agent.state().h == cache.state.h);
        CHECK(agent.state().c == cache.state.c);
        CHECK(agent.prediction() == cache.prediction);
      }
      const auto u = static_cast<std::uint64_t>(batch);
      rec.add("view/" + k, {u, G::channels, G::height, G::width},
              std::vector<float>(raw.data(), raw.data() + raw.size()));
      rec.add("proprioception/" + k, proprio);
      rec.add("time/" + k, time);
      rec.add("logits/" + k, batch == 1 ? agent.logits() : cache.logits);
      rec.add("value/" + k, cache.value);
      rec.add("h/" + k, batch == 1 ? agent.state().h : cache.state.h);
      rec.add("c/" + k, batch == 1 ? agent.state().c : cache.state.c);
      rec.add("prediction/" + k, batch == 1 ? agent.prediction() : cache.prediction);
      // Sampled moves on each member's viewgrid (the Agent's own at batch 1); the next glimpse's
      // proprioception is the motion.
      const nn::Categorical<float> dist(cache.logits);
      auto actions = dist.sample(rng);
      if (batch == 1) actions[0] = agent_action;
      for (int b = 0; b < batch; ++b) {
        chosen.insert(actions[b]);
        const GridPosition next = paper_actions::move<G>(pos[b], actions[b]);
        pro[b] = {next.elevation - pos[b].elevation, paper_actions::motion(actions[b]).azimuth,
                  next.elevation};
        pos[b] = next;
      }
    }
    // Not degenerate: the policy moves in several directions over the episode.
    CHECK(chosen.size() >= (batch == 1 ? 3u : 6u));
    write_safetensors(dir / (tag + "_episode_b" + std::to_string(batch) + ".safetensors"), rec.out,
                      {{"glimpses", std::to_string(R::T)}, {"batch", std::to_string(batch)}});
  }
}
}  // namespace

TEST_CASE("onnx: recorded episodes of the Agent for the ONNX Runtime check", "[.][onnx]") {
  onnx_record<sun360>("sun360", 41, {119.16, 107.68, 95.12});
  onnx_record<modelnet>("modelnet", 43, {193.0162338615919});
}
