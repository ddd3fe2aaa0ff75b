// Weights through files: a PyTorch network with the published module structure (saved as
// safetensors by tools/) imported here reproduces PyTorch's outputs on a recorded episode, its
// variants are recognised and mapped, bad files are named, and export/import round-trip.
#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <lookaround/adapters/model_weights.hpp>
#include <lookaround/agent/agent.hpp>
#include <lookaround/nn/categorical.hpp>
#include <support/fixture.hpp>
#include <support/safetensors_rewrite.hpp>

using namespace lookaround;
using namespace lookaround::adapters;
using Catch::Matchers::Contains;

namespace {
using MwSmall = Geometry<2, 4, 8, 8, 3>;  // tools/fixtures/published_weights.py
using MwModel = model::LookAroundModel<MwSmall, paper_actions, float>;
const std::string mw_dir = std::string(LOOKAROUND_FIXTURES_DIR) + "/weights/";

template <class F>
std::vector<std::byte> mw_rewrite(const SafetensorsView& v, F edit,
                                  const std::map<std::string, std::string>& meta) {
  return testing::rewrite_safetensors(v, edit, meta);
}

// Runs the recorded episode; compares with the fixture's outputs under `tag`.
void mw_check_episode(MwModel& m, const testing::Fixture& f, const std::string& tag) {
  m.set_training(false);
  MwModel::StepCache c[4];
  double worst = 0;
  for (int t = 0; t < 4; ++t) {
    CAPTURE(tag, t);
    const std::string k = std::to_string(t);
    m.step(f["im/" + k].as_batch<float>(), f["pro/" + k].as_batch<float>(), t,
           t == 0 ? m.zero_state(2) : c[t - 1].state, c[t]);
    const auto probs = nn::Categorical<float>(c[t].logits).probs();
    const auto want_probs = f[tag + "probs/" + k].as_batch<float>();
    const auto want_pred = f[tag + "pred/" + k].as_batch<float>();
    CHECK(testing::max_abs_diff(probs, want_probs) < 1e-4);
    CHECK(testing::max_abs_diff(c[t].value, f[tag + "value/" + k].as_batch<float>()) < 1e-4);
    CHECK(testing::max_abs_diff(c[t].prediction, want_pred) < 1e-4);
    worst = std::max({worst, testing::max_abs_diff(probs, want_probs),
                      testing::max_abs_diff(c[t].value, f[tag + "value/" + k].as_batch<float>()),
                      testing::max_abs_diff(c[t].prediction, want_pred)});
    // Not degenerate: the policy is not uniform and the predictions vary.
    CHECK(want_probs.maxCoeff() - want_probs.minCoeff() > 1e-2f);
    CHECK(want_pred.cwiseAbs().maxCoeff() > 1e-2f);
  }
  std::printf("weights parity %s: worst |lookaround - pytorch| over 4 glimpses = %.3g\n",
              tag.empty() ? "(published)" : tag.c_str(), worst);
}

bool mw_has_note(const std::vector<std::string>& notes, const std::string& part) {
  for (const auto& n : notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("weights: a PyTorch network saved by tools/ reproduces PyTorch's episode",
          "[weights][pytorch]") {
  const testing::Fixture f(mw_dir + "published_small_episode.lkfx");
  const auto path = mw_dir + "published_small.safetensors";
  MwModel m(options_for(weights_layout(path)));
  const auto loaded = load_model_weights(m, path);
  CHECK(loaded.format == "safetensors");
  CHECK(mw_has_note(loaded.notes, "LSTM named 'aggregate.*' (published)"));
  CHECK(mw_has_note(loaded.notes, "act with the time input"));
  CHECK(mw_has_note(loaded.notes, "decoder on the L1-normalised h"));
  mw_check_episode(m, f, "");
}

TEST_CASE("weights: the variant without time input, LSTM 'lstm', decoder on h is mapped",
          "[weights][pytorch]") {
  const testing::Fixture f(mw_dir + "published_small_episode.lkfx");
  const SafetensorsFile file(mw_dir + "published_small.safetensors");
  const auto bytes = mw_rewrite(
      file.view(),
      [](const std::string& name, std::vector<float>& x, std::vector<std::uint64_t>& shape) {
        if (name == "act.0.weight" || name == "critic.0.weight") {  // drop the time column
          std::vector<float> y;
          for (std::uint64_t r = 0; r < shape[0]; ++r)
            for (std::uint64_t c = 0; c + 1 < shape[1]; ++c) y.push_back(x[r * shape[1] + c]);
          x = y;
          shape[1] -= 1;
        }
        return name.starts_with("aggregate.") ? "lstm." + name.substr(10) : name;
      },
      {{"normalize_decoder_input", "false"}});
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  const auto layout = layout_of(view);
  CHECK(layout.lstm == "lstm");
  CHECK(layout.act_inputs == 259);
  CHECK(layout.critic_inputs == 259);
  MwModel m(options_for(layout));
  CHECK_FALSE(m.options().normalize_decoder_input);
  const auto notes = load_safetensors_into(m, view);
  CHECK(mw_has_note(notes, "mapped to 'aggregate.*'"));
  CHECK(mw_has_note(notes, "act without the time input"));
  CHECK(mw_has_note(notes, "critic without the time input"));
  CHECK(mw_has_note(notes, "decoder on h"));
  mw_check_episode(m, f, "variant/");
  // The same file into a model whose decoder reads the normalised h is refused by name.
  MwModel published;
  CHECK_THROWS_WITH(load_safetensors_into(published, view),
                    Contains("wrong variant") && Contains("normalize_decoder_input = false"));
}

TEST_CASE("weights: a file that does not fit names the tensor", "[weights][malformed]") {
  const SafetensorsFile file(mw_dir + "published_small.safetensors");
  const auto& v = file.view();
  auto load = [](const std::vector<std::byte>& b, const WeightsOptions& o = {}) {
    const auto view = parse_safetensors(b.data(), b.size());
    MwModel m;
    return load_safetensors_into(m, view, o);
  };
  const std::map<std::string, std::string> meta;
  using Shape = std::vector<std::uint64_t>;
  const auto missing = mw_rewrite(
      v, [](const std::string& n, auto&, Shape&) { return n == "fuse.2.bias" ? std::string() : n; },
      meta);
  CHECK_THROWS_WITH(load(missing), Contains("missing tensor 'fuse.2.bias'"));
  // A prefix that is no known wrapper ("module." of DataParallel is stripped unasked).
  const auto wrapped = mw_rewrite(
      v, [](const std::string& n, auto&, Shape&) { return "net." + n; }, meta);
  CHECK_THROWS_WITH(load(wrapped), Contains("missing tensor 'sense_im.0.weight'") &&
                                       Contains("did you mean to strip the prefix 'net.'"));
  MwModel stripped;
  const auto wrapped_view = parse_safetensors(wrapped.data(), wrapped.size());
  CHECK_NOTHROW(load_safetensors_into(stripped, wrapped_view, {"net."}));
  const auto extra = mw_rewrite(
      v,
      [](const std::string& n, auto&, Shape&) {
        return n == "decode.1.bias" ? "module.decode.1.bias" : n;
      },
      meta);
  CHECK_THROWS_WITH(load(extra), Contains("missing tensor 'decode.1.bias'"));
  const auto also = mw_rewrite(
      v,
      [&](const std::string& n, auto&, Shape&) {
        return n == "decode.1.bias" ? "decode.1.bias_extra" : n;
      },
      meta);
  CHECK_THROWS_WITH(load(also), Contains("missing tensor 'decode.1.bias'"));
  // An unexpected tensor beside complete weights.
  const auto more = [&] {
    std::vector<std::vector<float>> values;
    std::vector<SafetensorsOut> out;
    values.reserve(v.tensors.size() + 1);
    for (const auto& t : v.tensors) {
      values.emplace_back(t.elements);
      safetensors_to_float(t, values.back().data());
      out.push_back({t.name, t.shape, values.back().data(), t.dtype == "I64" ? "I64" : "F32"});
    }
    values.emplace_back(1, 1.0f);
    out.push_back({"module.fuse.0.bias", {1}, values.back().data()});
    return safetensors_bytes(out);
  }();
  CHECK_THROWS_WITH(load(more), Contains("unexpected tensor 'module.fuse.0.bias'") &&
                                    Contains("did you mean 'fuse.0.bias'"));
  const auto reshaped = mw_rewrite(
      v,
      [](const std::string& n, auto&, Shape& s) {
        if (n == "fuse.0.weight") s = {272 * 2, 128};
        return n;
      },
      meta);
  CHECK_THROWS_WITH(load(reshaped),
                    Contains("tensor 'fuse.0.weight' is [544, 128], the model's is [256, 272]"));
  // Wrong dtype: an integer weight.
  const auto ints = [&] {
    std::vector<std::vector<float>> values;
    std::vector<SafetensorsOut> out;
    values.reserve(v.tensors.size());
    for (const auto& t : v.tensors) {
      values.emplace_back(t.elements);
      safetensors_to_float(t, values.back().data());
      out.push_back({t.name, t.shape, values.back().data(),
                     t.dtype == "I64" || t.name == "sense_pro.0.weight" ? "I64" : "F32"});
    }
    return safetensors_bytes(out);
  }();
  CHECK_THROWS_WITH(load(ints), Contains("tensor 'sense_pro.0.weight' has dtype I64"));
  // Another geometry: the small file into a sun360 model.
  model::LookAroundModel<sun360> big;
  CHECK_THROWS_WITH(load_safetensors_into(big, v),
                    Contains("wrong geometry") && Contains("3-channel 8x8 views, 24 decoder maps"));
}

TEST_CASE("weights: export, import and native checkpoints round-trip", "[weights]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(LOOKAROUND_TEST_OUTPUT_DIR) / "weights_roundtrip";
  fs::create_directories(dir);
  model::LookAroundModel<sun360_16> a;
  Rng rng(5);
  a.reset_parameters(rng);
  for (auto* b : a.buffers()) b->value.setRandom();
  save_safetensors(a, dir / "a.safetensors", {{"mean", "1,2,3"}});
  model::LookAroundModel<sun360_16> b;
  const auto loaded = load_model_weights(b, dir / "a.safetensors");
  CHECK(loaded.metadata.at("mean") == "1,2,3");
  CHECK(channel_mean(loaded, 3) == std::vector<double>{1, 2, 3});
  CHECK_THROWS_WITH(channel_mean(loaded, 1), Contains("has 3 values"));
  CHECK_THROWS_WITH(channel_mean(LoadedWeights{"x", {}, {{"mean", "1,zz,3"}}}, 3),
                    Contains("bad channel mean"));
  CHECK_THROWS_WITH(channel_mean(LoadedWeights{}, 3), Contains("no channel mean"));
  auto pa = a.parameters(), pb = b.parameters();
  nn::append_parameters(pa, a.buffers());
  nn::append_parameters(pb, b.buffers());
  REQUIRE(pa.size() == pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    CAPTURE(pa[k]->name);
    if (pa[k]->name.ends_with("num_batches_tracked"))
      CHECK(pb[k]->value(0, 0) == std::round(pa[k]->value(0, 0)));
    else
      CHECK(pa[k]->value == pb[k]->value);
  }
  // Through a native checkpoint and back: the same bytes as a direct export of the same model.
  import_safetensors<sun360_16, paper_actions>(dir / "a.safetensors", dir / "a.ckpt");
  CHECK(peek_checkpoint_shape(dir / "a.ckpt") ==
        model::checkpoint_shape<sun360_16, paper_actions, float>());
  model::LookAroundModel<sun360_16> c;
  CHECK(load_model_weights(c, dir / "a.ckpt").format == "lookaround checkpoint");
  export_safetensors<sun360_16, paper_actions>(dir / "a.ckpt", dir / "b.safetensors");
  save_safetensors(c, dir / "c.safetensors", {{"mean", "1,2,3"}});
  const SafetensorsFile fb(dir / "b.safetensors"), fc(dir / "c.safetensors");
  REQUIRE(fb.view().tensors.size() == fc.view().tensors.size());
  for (std::size_t k = 0; k < fb.view().tensors.size(); ++k) {
    const auto &x = fb.view().tensors[k], &y = fc.view().tensors[k];
    CHECK(x.name == y.name);
    CHECK(x.shape == y.shape);
    CHECK(std::memcmp(x.data, y.data, x.end - x.begin) == 0);
  }
  CHECK_THROWS_WITH(
      (export_safetensors<modelnet_16, paper_actions>(dir / "a.ckpt", dir / "d.safetensors")),
      Contains("another geometry"));
}

TEST_CASE("weights: a lookaround model and its outputs, exported for the PyTorch check",
          "[weights][pytorch]") {
  // tools/weights/check_export.py loads the model with load_state_dict(strict=True) and compares
  // PyTorch's outputs on the recorded episode with the ones written here.
  const testing::Fixture f(mw_dir + "published_small_episode.lkfx");
  MwModel m;
  Rng rng(11);
  m.reset_parameters(rng);
  for (auto* b : m.buffers())
    if (b->name.ends_with("running_var"))
      b->value = (b->value.array().setRandom().abs() + 0.5f).matrix();
    else if (b->name.ends_with("running_mean"))
      b->value = 0.1f * b->value.setRandom();
  m.set_training(false);
  std::vector<std::vector<float>> values;
  std::vector<SafetensorsOut> out;
  values.reserve(16);
  MwModel::StepCache c[4];
  for (int t = 0; t < 4; ++t) {
    const std::string k = std::to_string(t);
    m.step(f["im/" + k].as_batch<float>(), f["pro/" + k].as_batch<float>(), t,
           t == 0 ? m.zero_state(2) : c[t - 1].state, c[t]);
    auto add = [&](const std::string& name, const nn::Tensor<float>& x) {
      values.emplace_back(x.data(), x.data() + x.size());
      out.push_back({name,
                     {static_cast<std::uint64_t>(x.rows()), static_cast<std::uint64_t>(x.cols())},
                     values.back().data()});
    };
    add("probs/" + k, nn::Categorical<float>(c[t].logits).probs());
    add("value/" + k, c[t].value);
    add("pred/" + k, c[t].prediction);
  }
  const std::filesystem::path dir = LOOKAROUND_TEST_OUTPUT_DIR;
  save_safetensors(m, dir / "exported_small.safetensors");
  write_safetensors(dir / "exported_small_outputs.safetensors", out);
  const SafetensorsFile back(dir / "exported_small.safetensors");
  CHECK(back.view().tensors.size() == 50);
  CHECK(back.view().find("fuse.3.num_batches_tracked")->dtype == "I64");
  CHECK(back.view().find("sense_im.0.weight")->shape == std::vector<std::uint64_t>{64, 3, 5, 5});
  CHECK(back.view().find("decode.4.weight")->shape == std::vector<std::uint64_t>{64, 24, 5, 5});
}

TEST_CASE("weights: an Agent built from a safetensors file acts as one from its checkpoint",
          "[weights][agent]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(LOOKAROUND_TEST_OUTPUT_DIR) / "weights_agent";
  fs::create_directories(dir);
  model::LookAroundModel<sun360_16> m;
  Rng rng(11);
  m.reset_parameters(rng);
  // Random running statistics, variances kept positive so evaluation mode is finite.
  for (auto* b : m.buffers()) b->value = b->value.setRandom().array().abs() + 0.25f;
  const std::array<double, 3> mean{100, 110, 120};
  model::save_weights(dir / "m.ckpt", m, &mean);
  save_safetensors(m, dir / "m.safetensors", {{"mean", "100,110,120"}});

  Agent<sun360_16> from_ckpt(dir / "m.ckpt");
  model::LookAroundModel<sun360_16> loaded(options_for(weights_layout(dir / "m.safetensors")));
  const auto w = load_model_weights(loaded, dir / "m.safetensors");
  const auto mv = channel_mean(w, 3);
  Agent<sun360_16> from_file(std::move(loaded), {mv[0], mv[1], mv[2]});
  CHECK(from_file.mean() == from_ckpt.mean());

  std::vector<std::uint8_t> view(sun360_16::view_size);
  Proprioception p{};
  for (int t = 0; t < 3; ++t) {
    for (std::size_t k = 0; k < view.size(); ++k) view[k] = static_cast<std::uint8_t>(k * 7 + t);
    CHECK(from_file.observe(view.data(), p) == from_ckpt.observe(view.data(), p));
    CHECK(from_file.probabilities() == from_ckpt.probabilities());
    p.delta_azimuth = 1;
  }
  CHECK(from_file.prediction() == from_ckpt.prediction());
}

TEST_CASE("weights: a 261-wide ACT (published actOnAzim) is recognised and needs act_on_azimuth",
          "[weights]") {
  model::ModelOptions on;
  on.act_on_azimuth = true;
  MwModel wide(on);
  Rng rng(12);
  wide.reset_parameters(rng);
  const auto bytes = safetensors_from_model(wide);
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  const WeightsLayout layout = layout_of(view);
  CHECK(layout.act_inputs == 261);
  CHECK(options_for(layout).act_on_azimuth);
  MwModel again(options_for(layout));
  const auto notes = load_safetensors_into(again, view);
  CHECK(again.parameters(model::Part::act)[0]->value ==
        wide.parameters(model::Part::act)[0]->value);
  bool named = false;
  for (const auto& n : notes) named = named || n.find("actOnAzim") != std::string::npos;
  CHECK(named);
  MwModel plain;
  CHECK_THROWS_WITH(load_safetensors_into(plain, view), Contains("act.0.weight"));
}

TEST_CASE("weights: a 517-wide critic (published critic_full_obs) is recognised", "[weights]") {
  model::ModelOptions on;
  on.critic_full_observation = true;
  MwModel asymm(on);
  Rng rng(13);
  asymm.reset_parameters(rng);
  const auto bytes = safetensors_from_model(asymm);
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  const WeightsLayout layout = layout_of(view);
  CHECK(layout.critic_inputs == 517);
  CHECK(options_for(layout).critic_full_observation);
  MwModel again(options_for(layout));
  CHECK_NOTHROW(load_safetensors_into(again, view));
  CHECK(again.parameters(model::Part::critic).back()->value ==
        asymm.parameters(model::Part::critic).back()->value);
  MwModel plain;
  CHECK_THROWS(load_safetensors_into(plain, view));
}
