// Checkpoints: exact round trips, errors that name the problem, and resuming a run exactly.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <lookaround/agent/agent.hpp>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
using G = Geometry<4, 8, 8, 8, 3>;
using Model = model::LookAroundModel<G, paper_actions, float>;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("lookaround_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

training::TrainOptions options(const fs::path& dir, int epochs) {
  training::TrainOptions o;
  o.episode_length = 3;
  o.batch_size = 8;
  o.epochs = epochs;
  o.freeze_sense_fuse = false;
  o.run_dir = dir;
  o.label = "run";
  o.progress = false;
  return o;
}
}  // namespace

TEST_CASE("save -> load gives identical predictions through the Agent", "[training][checkpoint]") {
  const auto dir = scratch_dir("roundtrip");
  const auto data = testing::scene_splits<G>(64, 16, 3);
  Model m;
  Rng rng(1);
  m.reset_parameters(rng);
  training::Trainer<G> trainer(m, options(dir, 1));
  trainer.fit(data);
  REQUIRE(fs::exists(trainer.last_checkpoint()));
  REQUIRE(fs::exists(trainer.best_checkpoint()));
  REQUIRE(fs::exists(dir / "run.csv"));

  Agent<G> a(trainer.last_checkpoint()), b(trainer.last_checkpoint());
  m.set_training(false);
  const auto& raw = data.val.viewgrids;
  const auto view = raw.view(0, 1, 2);
  const int act_a = a.observe(view.data(), {0, 0, 1});
  CHECK(act_a == b.observe(view.data(), {0, 0, 1}));
  CHECK(a.prediction() == b.prediction());
  // The agent reproduces the trained model itself.
  nn::Tensor<float> v(1, G::view_size), p(1, 3);
  for (int k = 0; k < G::view_size; ++k)
    v(0, k) = static_cast<float>((view[k] - data.mean()[static_cast<std::size_t>(k / G::pixels)]) /
                                 255.0);
  p << 0, 0, 1;
  Model::StepCache c;
  m.step(v, p, 0, m.zero_state(1), c);
  CHECK(a.prediction().isApprox(c.prediction, 1e-5f));
  CHECK(a.probabilities().isApprox(nn::Categorical<float>(c.logits).probs(), 1e-5f));
  CHECK_THROWS_WITH([] { Agent<G> fresh_check(fs::path("/nonexistent/lookaround.ckpt")); }(),
                    Catch::Contains("cannot read"));
}

TEST_CASE("bad checkpoints fail with an error that names the problem", "[training][checkpoint]") {
  const auto dir = scratch_dir("bad");
  model::Checkpoint<float> ck;
  ck.shape = model::checkpoint_shape<G, paper_actions, float>();
  ck.meta["mean"] = "1,2,3";
  ck.tensors["w"] = nn::Tensor<float>::Ones(3, 4);
  const auto good = dir / "good.ckpt";
  model::save_checkpoint(good, ck);
  const auto loaded = model::load_checkpoint<float>(good, ck.shape);
  CHECK(loaded.tensor("w") == ck.tensors["w"]);
  CHECK(loaded.value("mean") == "1,2,3");

  // Truncated.
  const auto size = fs::file_size(good);
  fs::copy_file(good, dir / "short.ckpt");
  fs::resize_file(dir / "short.ckpt", size - 5);
  CHECK_THROWS_WITH(model::load_checkpoint<float>(dir / "short.ckpt", ck.shape),
                    Catch::Contains("truncated"));
  // Another geometry.
  CHECK_THROWS_WITH(
      model::load_checkpoint<float>(good, model::checkpoint_shape<sun360, paper_actions, float>()),
      Catch::Contains("made for another geometry (4x8 views of 3x8x8"));
  // Another scalar type.
  CHECK_THROWS_WITH(
      model::load_checkpoint<double>(good, model::checkpoint_shape<G, paper_actions, double>()),
      Catch::Contains("4-byte scalars"));
  // Wrong magic.
  {
    std::fstream f(dir / "good.ckpt", std::ios::in | std::ios::out | std::ios::binary);
    f.write("XXXX", 4);
  }
  CHECK_THROWS_WITH(model::load_checkpoint<float>(good, ck.shape), Catch::Contains("wrong magic"));
  // A checkpoint without the model's parameters cannot be loaded into a model.
  model::save_checkpoint(good, ck);
  Model m;
  CHECK_THROWS_WITH(training::restore_tensors(m.parameters(), ck),
                    Catch::Contains("no tensor 'sense_im.0.weight'"));
  // A tensor of the wrong shape is named.
  ck.tensors["sense_im.0.weight"] = nn::Tensor<float>::Ones(2, 2);
  CHECK_THROWS_WITH(training::restore_tensors(m.parameters(), ck),
                    Catch::Contains("'sense_im.0.weight' is 2x2"));
  // A dimension of 2^63 with the other 0 passes the size check (0 bytes); it must still be
  // refused before it reaches Eigen as a negative size (found by fuzzing; 69 bytes).
  for (const std::uint64_t dims : {std::uint64_t{1} << 63, ~std::uint64_t{0}})
    for (const bool rows_huge : {true, false}) {
      model::Checkpoint<float> empty;
      empty.shape = ck.shape;
      empty.tensors["w"] = nn::Tensor<float>(0, 0);
      model::save_checkpoint(dir / "huge.ckpt", empty);
      std::fstream f(dir / "huge.ckpt", std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(fs::file_size(dir / "huge.ckpt") - (rows_huge ? 16 : 8)));
      f.write(reinterpret_cast<const char*>(&dims), 8);
      f.close();
      REQUIRE(fs::file_size(dir / "huge.ckpt") == 69);
      CHECK_THROWS_WITH(model::load_checkpoint<float>(dir / "huge.ckpt", ck.shape),
                        Catch::Contains("corrupt shape of tensor 'w'"));
    }
  // Nothing already written is lost: a failed save leaves the old file.
  CHECK_THROWS(model::save_checkpoint(dir / "no_such_dir" / "x.ckpt", ck));
  CHECK(fs::exists(good));
}

TEST_CASE("same seed gives bit-identical metrics and resume gives the uninterrupted run",
          "[training][checkpoint]") {
  const auto data = testing::scene_splits<G>(64, 16, 3);
  auto run = [&](const fs::path& dir, int epochs, bool resume) {
    Model m;
    Rng rng(9);
    m.reset_parameters(rng);
    training::Trainer<G> t(m, options(dir, epochs));
    if (resume) t.resume(t.last_checkpoint());
    t.fit(data);
    std::vector<float> params;
    for (auto* p : m.parameters())
      params.insert(params.end(), p->value.data(), p->value.data() + p->size());
    return std::make_pair(t.best_val_error(), params);
  };
  const auto a = run(scratch_dir("seed_a"), 2, false);
  const auto b = run(scratch_dir("seed_b"), 2, false);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  const auto dir = scratch_dir("resume");
  run(dir, 1, false);                // interrupted after one epoch
  const auto c = run(dir, 2, true);  // a new process resumes from the last checkpoint
  CHECK(c.first == a.first);
  CHECK(c.second == a.second);
  // The metrics CSV holds both epochs.
  std::ifstream csv(dir / "run.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  CHECK(lines == 3);
}
