// State dicts of the published code's era (torch 0.3.1): the checkpoint that
// tools/weights/torch03_checkpoint.py writes as 0.3.1 under Python 2.7 saves one, converted by
// tools/weights/convert_published.py, imports and acts exactly as the same weights saved by
// torch 1.13; and each difference such a file has (no BatchNorm step counters, no critic under the
// default baselineType 'average', DataParallel's "module." on every name) is taken alone.
#include <catch2/catch.hpp>
#include <lookaround/adapters/model_weights.hpp>
#include <lookaround/agent/agent.hpp>
#include <support/fixture.hpp>
#include <support/safetensors_rewrite.hpp>

using namespace lookaround;
using namespace lookaround::adapters;
using Catch::Matchers::Contains;

namespace {
using OldSmall = Geometry<2, 4, 8, 8, 3>;  // tools/fixtures/published_weights.py
using OldModel = model::LookAroundModel<OldSmall, paper_actions, float>;
const std::string old_dir = std::string(LOOKAROUND_FIXTURES_DIR) + "/weights/";

// The 1.13-style file rewritten: `keep` drops a name (false), `rename` changes it.
template <class Keep, class Rename>
std::vector<std::byte> old_rewrite(Keep keep, Rename rename) {
  const SafetensorsFile file(old_dir + "published_small.safetensors");
  return testing::rewrite_safetensors(
      file.view(),
      [&](const std::string& name, std::vector<float>&, std::vector<std::uint64_t>&) {
        return keep(name) ? std::string(rename(name)) : std::string();
      },
      {{"normalize_decoder_input", "true"}});
}

OldModel old_reference() {
  OldModel m;
  load_model_weights(m, old_dir + "published_small.safetensors");
  m.set_training(false);
  return m;
}

bool old_note(const std::vector<std::string>& notes, const std::string& part) {
  for (const auto& n : notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

// Every tensor of `a` equals `b`'s, but those `skip` names.
template <class Skip>
void old_same_tensors(OldModel& a, OldModel& b, Skip skip) {
  auto pa = a.parameters(), pb = b.parameters();
  nn::append_parameters(pa, a.buffers());
  nn::append_parameters(pb, b.buffers());
  REQUIRE(pa.size() == pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    CAPTURE(pa[k]->name);
    if (!skip(pa[k]->name)) CHECK(pa[k]->value == pb[k]->value);
  }
}

// The recorded episode (batch 2) through both models: logits and predictions bit for bit.
void old_same_episode(OldModel& a, OldModel& b) {
  const testing::Fixture f(old_dir + "published_small_episode.lkfx");
  a.set_training(false);
  b.set_training(false);
  OldModel::StepCache ca[4], cb[4];
  for (int t = 0; t < 4; ++t) {
    CAPTURE(t);
    const std::string k = std::to_string(t);
    const auto im = f["im/" + k].as_batch<float>(), pro = f["pro/" + k].as_batch<float>();
    const model::StepParts parts{
        .decode = true, .act = true, .critic = false, .keep_caches = false};
    a.step(im, pro, t, t == 0 ? a.zero_state(2) : ca[t - 1].state, ca[t], parts);
    b.step(im, pro, t, t == 0 ? b.zero_state(2) : cb[t - 1].state, cb[t], parts);
    CHECK(ca[t].logits == cb[t].logits);
    CHECK(ca[t].prediction == cb[t].prediction);
    CHECK(ca[t].state.c == cb[t].state.c);
  }
}
}  // namespace

TEST_CASE("old state dicts: the torch 0.3-era checkpoint acts exactly as the 1.13 file",
          "[weights][torch03]") {
  const auto path = old_dir + "published_small_torch03.safetensors";
  OldModel old(options_for(weights_layout(path)));
  const auto loaded = load_model_weights(old, path);
  CHECK(old_note(loaded.notes, "BatchNorm step counters absent (act.4, decode.0, fuse.3"));
  CHECK(old_note(loaded.notes, "num_batches_tracked set to 0"));
  CHECK(old_note(loaded.notes, "critic: none in the file (published baselineType 'average')"));
  CHECK(loaded.metadata.at("published.baselineType") == "average");
  for (auto* b : old.buffers())
    if (b->name.ends_with("num_batches_tracked")) CHECK(b->value(0, 0) == 0.0f);
  OldModel now = old_reference();
  old_same_tensors(old, now, [](const std::string& n) {
    return n.ends_with("num_batches_tracked") || n.starts_with("critic.");
  });
  old_same_episode(old, now);

  // Deployed: the Agent takes the channel mean the converter read from the pickled opts.
  const auto mean = channel_mean(loaded, 3);
  CHECK(mean == std::vector<double>{119.16, 107.68, 95.12});
  const std::array<double, 3> m3{mean[0], mean[1], mean[2]};
  Agent<OldSmall> from_old(std::move(old), m3), from_now(std::move(now), m3);
  std::vector<std::uint8_t> view(OldSmall::view_size);
  Proprioception p{};
  p.elevation = 1;
  for (int t = 0; t < 4; ++t) {
    CAPTURE(t);
    for (std::size_t k = 0; k < view.size(); ++k)
      view[k] = static_cast<std::uint8_t>((k * 37 + static_cast<std::size_t>(t) * 11) % 256);
    const int a = from_old.observe(view.data(), p);
    CHECK(a == from_now.observe(view.data(), p));
    CHECK(from_old.probabilities() == from_now.probabilities());
    CHECK(from_old.prediction() == from_now.prediction());
    const auto motion = paper_actions::motion(a);
    p.delta_elevation = 0;  // the view's elevation stays 1 of 2: only the azimuth moves
    p.delta_azimuth = motion.azimuth;
  }
}

TEST_CASE("old state dicts: no BatchNorm step counters (torch < 0.4.1) import with 0",
          "[weights][torch03]") {
  const auto bytes =
      old_rewrite([](const std::string& n) { return !n.ends_with("num_batches_tracked"); },
                  [](const std::string& n) { return n; });
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  CHECK(layout_of(view).counterless ==
        std::vector<std::string>{"act.4", "critic.4", "decode.0", "fuse.3"});
  OldModel m;
  for (auto* b : m.buffers()) b->value.setConstant(3);  // overwritten, counters included
  const auto notes = load_safetensors_into(m, view);
  CHECK(old_note(notes, "BatchNorm step counters absent (act.4, critic.4, decode.0, fuse.3"));
  for (auto* b : m.buffers())
    if (b->name.ends_with("num_batches_tracked")) CHECK(b->value(0, 0) == 0.0f);
  OldModel now = old_reference();
  old_same_tensors(m, now, [](const std::string& n) { return n.ends_with("num_batches_tracked"); });
  // One counter present, the others absent: each is taken as it is.
  const auto some = old_rewrite(
      [](const std::string& n) {
        return !n.ends_with("num_batches_tracked") || n == "fuse.3.num_batches_tracked";
      },
      [](const std::string& n) { return n; });
  OldModel s;
  const auto notes_some = load_safetensors_into(s, parse_safetensors(some.data(), some.size()));
  CHECK(old_note(notes_some, "absent (act.4, critic.4, decode.0;"));
  for (auto* b : s.buffers())
    if (b->name.ends_with("num_batches_tracked"))
      CHECK(b->value(0, 0) == (b->name == "fuse.3.num_batches_tracked" ? 7.0f : 0.0f));
}

TEST_CASE("old state dicts: no critic (the published baselineType 'average') imports",
          "[weights][torch03]") {
  const auto bytes = old_rewrite([](const std::string& n) { return !n.starts_with("critic."); },
                                 [](const std::string& n) { return n; });
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  CHECK(layout_of(view).critic_inputs == 0);
  OldModel m;
  const auto notes = load_safetensors_into(m, view);
  CHECK(old_note(notes, "critic: none in the file"));
  // The critic is a new model's (seed 1), not zeros: training can start from it.
  OldModel fresh;
  Rng rng(1);
  fresh.reset_parameters(rng);
  auto pm = m.parameters(), pf = fresh.parameters();
  bool nonzero = false;
  for (std::size_t k = 0; k < pm.size(); ++k)
    if (pm[k]->name.starts_with("critic.")) {
      CHECK(pm[k]->value == pf[k]->value);
      nonzero = nonzero || pm[k]->value.cwiseAbs().maxCoeff() > 0;
    }
  CHECK(nonzero);
  OldModel now = old_reference();
  old_same_tensors(m, now, [](const std::string& n) { return n.starts_with("critic."); });
  old_same_episode(m, now);
  // A file with only part of the critic is not the published default: refused by name.
  const auto part = old_rewrite([](const std::string& n) { return n != "critic.5.bias"; },
                                [](const std::string& n) { return n; });
  OldModel q;
  CHECK_THROWS_WITH(load_safetensors_into(q, parse_safetensors(part.data(), part.size())),
                    Contains("missing tensor 'critic.5.bias'"));
}

TEST_CASE("old state dicts: DataParallel's 'module.' prefix is stripped unasked",
          "[weights][torch03]") {
  const auto bytes = old_rewrite([](const std::string&) { return true; },
                                 [](const std::string& n) { return "module." + n; });
  const auto view = parse_safetensors(bytes.data(), bytes.size());
  OldModel m;
  const auto notes = load_safetensors_into(m, view);
  CHECK(old_note(notes,
                 "names carry the prefix 'module.' (nn.DataParallel / torch.compile): "
                 "stripped"));
  OldModel now = old_reference();
  old_same_tensors(m, now, [](const std::string&) { return false; });
  // Twice wrapped (DataParallel of a compiled module) is stripped alike.
  const auto twice = old_rewrite([](const std::string&) { return true; },
                                 [](const std::string& n) { return "module._orig_mod." + n; });
  OldModel t;
  CHECK_NOTHROW(load_safetensors_into(t, parse_safetensors(twice.data(), twice.size())));
  CHECK(WeightsLayout::is_wrapper("module."));
  CHECK_FALSE(WeightsLayout::is_wrapper("net."));
  CHECK_FALSE(WeightsLayout::is_wrapper(""));
}
