// Learning, genuinely: the one-view model learns procedural scenes, and on a toy world where only
// one motion reveals anything the learned policy finds that motion and beats random motion.
#include <catch2/catch.hpp>
#include <lookaround/policies/random_policy.hpp>
#include <lookaround/scenes/scene_dataset.hpp>
#include <lookaround/training/trainer.hpp>

using namespace lookaround;

TEST_CASE("one-view pretraining halves the validation error on procedural scenes",
          "[training][learning]") {
  using G = Geometry<4, 8, 8, 8, 3>;  // sun360's grid, small views: a fast test
  SceneDatasetOptions so;
  so.train = 256;
  so.val = 64;
  so.test = 0;
  so.seed = 11;
  const auto data = make_scene_dataset<G>(so);
  model::LookAroundModel<G, paper_actions, float> m;
  Rng rng(1);
  m.reset_parameters(rng);
  training::TrainOptions o;
  o.episode_length = 1;
  o.batch_size = 16;
  // 12 epochs left clang 14's build at 0.52 of the start and g++ 12's at 0.48, and 16 left
  // g++ at 0.52 once DECODE's kernels summed in another order: the arithmetic's order moves the
  // end by that much, so the margin must not hang on it (24: 0.44).
  o.epochs = 24;
  o.lr = 2e-3;
  o.progress = false;
  training::Trainer<G, paper_actions, float> trainer(m, o);
  trainer.set_mean(data.mean());
  const double before = trainer.validate(data.val);
  trainer.fit(data);
  const double after = trainer.history().back().val_error;
  INFO("validation error before " << before << ", after " << after);
  CHECK(after < 0.5 * before);
  // Not just a scale fix: better than predicting every view as the training mean (zero here).
  const auto val = preprocess<float>(data.val.viewgrids, data.mean());
  double zero_error = 0;
  for (std::size_t k = 0; k < val.size() * G::grid_size; ++k)
    zero_error += static_cast<double>(val.data()[k]) * val.data()[k];
  zero_error /= static_cast<double>(val.size() * G::grid_size);
  CHECK(after < zero_error);
}

namespace {
// Two rows of views. Each row repeats one random image at every azimuth, so moving sideways
// reveals nothing; episodes start on the bottom row, so only moving up reveals anything.
using Toy = Geometry<2, 4, 8, 8, 1>;
using ToyActions = ActionSpace<3, 3>;

Dataset<Toy> toy_data(std::size_t train, std::size_t val, std::uint64_t seed) {
  Dataset<Toy> d;
  Rng rng(seed);
  for (auto* split : {&d.train, &d.val}) {
    const std::size_t n = split == &d.train ? train : val;
    split->viewgrids = ViewgridBatch<Toy, std::uint8_t>(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int e = 0; e < 2; ++e) {
        // A coarse random pattern: 2x2 blocks of 4x4 pixels.
        int block[2][2];
        for (auto& row : block)
          for (int& v : row) v = uniform_int(rng, 2) * 200 + 20;
        for (int a = 0; a < 4; ++a)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
              split->viewgrids(i, e, a, 0, y, x) = static_cast<std::uint8_t>(block[y / 4][x / 4]);
      }
  }
  return d;
}

using ToyModel = model::LookAroundModel<Toy, ToyActions, float>;

training::TrainOptions toy_options() {
  training::TrainOptions o;
  o.batch_size = 32;
  o.lr = 1e-3;
  o.start_elevations = {0};
  o.progress = false;
  return o;
}

// Phase 1, as published: the one-view model. Trained once; both policies start from it.
ToyModel toy_one_view(const Dataset<Toy>& data) {
  ToyModel m;
  Rng rng(2);
  m.reset_parameters(rng);
  auto o = toy_options();
  o.episode_length = 1;
  o.epochs = 6;
  training::Trainer<Toy, ToyActions, float> one_view(m, o);
  one_view.fit(data);
  return m;
}

template <class Explore>
double train_toy(ToyModel m, const Dataset<Toy>& data, double* up_probability) {
  // Phase 2: two glimpses, SENSE and FUSE frozen. Random motions for the first 4 epochs (the
  // decoder learns to use a second glimpse), then the policy; a larger reward scale and policy
  // learning rate than published so 160 iterations suffice. (Measured in Release: 4 + 6 epochs
  // move up with probability 0.996, error 0.011 against random's 0.059; 3 + 5 still 0.998;
  // 2 + 4 only 0.76. 8 + 12 took twice as long, 213 s under the sanitizers.)
  auto o = toy_options();
  o.episode_length = 2;
  o.epochs = 10;
  o.random_warmup_epochs = 4;
  o.policy_lr = 3e-3;
  o.loss.reward_scale = 10.0;
  training::Trainer<Toy, ToyActions, float, Explore> trainer(m, o);
  trainer.fit(data);
  if (up_probability) {
    // Probability of the upward motions at the first glimpse, over the validation starts.
    m.set_training(false);
    const auto views = preprocess<float>(data.val.viewgrids, data.mean());
    LookAroundEnv<Toy, ToyActions, float> env(views);
    std::vector<GridPosition> starts(views.size(), GridPosition{0, 1});
    env.reset(starts);
    nn::Tensor<float> v(static_cast<Eigen::Index>(views.size()), Toy::view_size), p;
    env.glimpses(v.data());
    rollout::proprio_tensor(env, p);
    typename decltype(m)::StepCache c;
    m.step(v, p, 0, m.zero_state(v.rows()), c, {false, true, false});
    const auto probs = nn::Categorical<float>(c.logits).probs();
    double up = 0;
    for (int a = 0; a < ToyActions::size; ++a)
      if (ToyActions::motion(a).elevation > 0) up += probs.col(a).mean();
    *up_probability = up;
  }
  return trainer.history().back().val_error;
}
}  // namespace

TEST_CASE("on a toy world the learned policy finds the one informative motion",
          "[training][learning]") {
  const auto data = toy_data(512, 64, 5);
  double up = 0;
  const auto one_view = toy_one_view(data);
  const double learned = train_toy<policies::LearnedPolicy>(one_view, data, &up);
  const double random = train_toy<policies::RandomPolicy>(one_view, data, nullptr);
  INFO("probability of moving up " << up << "; error learned " << learned << ", random " << random);
  CHECK(up > 0.8);
  CHECK(learned < random);
}
