// The trainer's memory reset: a fresh phase 2 re-draws the LSTM's recurrence, a resumed one not.
#include <catch2/catch.hpp>
#include <filesystem>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>

using namespace lookaround;
namespace fs = std::filesystem;

namespace memory_reset_test {
using G = Geometry<4, 8, 8, 8, 3>;
using Model = model::LookAroundModel<G, paper_actions, float>;

training::TrainOptions memory_options(std::optional<double> forget_bias, int T = 3) {
  training::TrainOptions o;
  o.episode_length = T;
  o.batch_size = 8;
  o.epochs = 1;
  o.memory_forget_bias = forget_bias;
  o.progress = false;
  return o;
}

// A model as one-view pretraining under weight decay leaves it: no recurrence, no forget gate.
Model pretrained_like() {
  Model m;
  Rng rng(2);
  m.reset_parameters(rng);
  for (auto* p : m.parameters())
    if (p->name == "aggregate.weight_hh_l0") p->value.setZero();
  return m;
}

const nn::Tensor<float>& tensor(Model& m, const std::string& name) {
  for (auto* p : m.parameters())
    if (p->name == name) return p->value;
  throw std::logic_error("no parameter " + name);
}

// Mean forget-gate bias (bias_ih + bias_hh) of the model's LSTM.
double forget_bias(Model& m) {
  const auto& a = tensor(m, "aggregate.bias_ih_l0");
  const auto& b = tensor(m, "aggregate.bias_hh_l0");
  const Eigen::Index H = a.cols() / 4;
  return static_cast<double>((a.middleCols(H, H) + b.middleCols(H, H)).mean());
}

TEST_CASE("a fresh phase 2 starts with a forget-gate bias and a recurrence", "[training]") {
  const auto data = testing::scene_splits<G>(16, 8, 6);
  Model with = pretrained_like(), without = pretrained_like();
  training::Trainer<G>(with, memory_options(1.0)).fit(data);
  training::Trainer<G>(without, memory_options(std::nullopt)).fit(data);
  // Two Adam steps at lr 1e-4 move a parameter by ~2e-4 at most.
  CHECK(forget_bias(with) == Approx(1.0).margin(1e-3));
  CHECK(std::abs(forget_bias(without)) < 1e-3);
  CHECK(tensor(with, "aggregate.weight_hh_l0").cwiseAbs().maxCoeff() > 1e-2f);
  CHECK(tensor(without, "aggregate.weight_hh_l0").cwiseAbs().maxCoeff() < 1e-3f);
  // One-view training (T = 1) leaves the LSTM alone.
  Model one_view = pretrained_like();
  training::Trainer<G>(one_view, memory_options(1.0, 1)).fit(data);
  CHECK(tensor(one_view, "aggregate.weight_hh_l0").isZero());
}

TEST_CASE("a resumed phase 2 keeps the memory it was trained with", "[training]") {
  const auto data = testing::scene_splits<G>(16, 8, 6);
  const fs::path dir = fs::temp_directory_path() / "lookaround_test_memory_reset";
  fs::remove_all(dir);
  auto o = memory_options(1.0);
  o.run_dir = dir;
  o.label = "run";
  Model first = pretrained_like();
  training::Trainer<G>(first, o).fit(data);
  // Resume for a second epoch with and without the option: the reset must not run again.
  auto resumed = [&](std::optional<double> fb) {
    auto o2 = memory_options(fb);
    o2.epochs = 2;
    Model m = pretrained_like();
    training::Trainer<G> t(m, o2);
    t.resume(dir / "run_last.ckpt");
    t.fit(data);
    return std::vector<float>(
        tensor(m, "aggregate.weight_hh_l0").data(),
        tensor(m, "aggregate.weight_hh_l0").data() + tensor(m, "aggregate.weight_hh_l0").size());
  };
  CHECK(resumed(2.0) == resumed(std::nullopt));
}
}  // namespace memory_reset_test
