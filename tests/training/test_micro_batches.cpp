// Steps cut into pieces (TrainOptions::micro_batches), the unit a Communicator spreads over
// processes: options checked, runs repeatable, validation still the evaluator's average.
#include <catch2/catch.hpp>
#include <lookaround/evaluation/evaluator.hpp>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>
#include <support/toy_train_options.hpp>

using namespace lookaround;

namespace micro_batches_test {
using G = Geometry<4, 8, 8, 8, 3>;
using Model = model::LookAroundModel<G, paper_actions, float>;

training::TrainOptions options(int pieces) {
  return testing::toy_train_options(pieces);
}

// Two processes in name only: enough to be refused before any collective call.
struct TwoRanks final : Communicator {
  int rank() const override { return 0; }
  int size() const override { return 2; }
  void all_gather(std::span<const float>, std::span<float>, std::size_t) override { fail(); }
  void all_gather(std::span<const double>, std::span<double>, std::size_t) override { fail(); }
  void all_gather(std::span<const std::uint64_t>, std::span<std::uint64_t>, std::size_t) override {
    fail();
  }
  void broadcast(std::span<float>) override { fail(); }
  void broadcast(std::span<double>) override { fail(); }
  void broadcast(std::span<std::uint64_t>) override { fail(); }
  void barrier() override { fail(); }
  [[noreturn]] static void fail() { throw std::logic_error("TwoRanks: no collectives"); }
};

std::vector<float> flat(Model& m) {
  std::vector<float> v;
  for (auto* p : m.parameters()) v.insert(v.end(), p->value.data(), p->value.data() + p->size());
  for (auto* b : m.buffers()) v.insert(v.end(), b->value.data(), b->value.data() + b->size());
  return v;
}

TEST_CASE("micro_batches must cut the batch into pieces BatchNorm can use", "[training]") {
  Model m;
  CHECK_THROWS_WITH(training::Trainer<G>(m, options(3)), Catch::Contains("must divide batch_size"));
  CHECK_THROWS_WITH(training::Trainer<G>(m, options(8)), Catch::Contains("pieces of at least 2"));
  CHECK_THROWS_WITH(training::Trainer<G>(m, options(-1)), Catch::Contains("micro_batches (-1)"));
  training::Trainer<G> whole(m, options(0));
  TwoRanks two;
  CHECK_THROWS_WITH(whole.set_communicator(two), Catch::Contains("needs options.micro_batches"));
  training::Trainer<G> pieces(m, options(4));
  CHECK_NOTHROW(pieces.set_communicator(two));
}

TEST_CASE("training in pieces repeats bit for bit and depends on the piece count", "[training]") {
  const auto data = testing::scene_splits<G>(16, 8, 2);
  auto run = [&](int pieces) {
    Model m;
    Rng rng(3);
    m.reset_parameters(rng);
    training::Trainer<G> t(m, options(pieces));
    t.fit(data);
    CHECK(std::isfinite(t.history().back().val_error));
    return flat(m);
  };
  const auto four = run(4);
  CHECK(run(4) == four);
  CHECK(run(2) != four);  // each piece normalises with its own BatchNorm statistics
  CHECK(run(0) != four);
}

TEST_CASE("validation in pieces from every start view is the evaluator's average", "[training]") {
  const auto data = testing::scene_splits<G>(16, 12, 5);
  Model m;
  Rng rng(4);
  m.reset_parameters(rng);
  auto o = options(2);
  o.val_starts = 0;
  o.greedy_validation = true;
  training::Trainer<G> t(m, o);
  t.set_mean(data.mean());
  evaluation::EvaluationOptions eo;
  eo.episode_length = 3;
  policies::LearnedPolicy greedy;
  greedy.greedy = true;
  const auto e = evaluation::evaluate_errors(m, data.val.viewgrids, data.mean(), greedy, eo);
  CHECK(t.validate(data.val) == Approx(evaluation::summarize(e, 1.0).average).epsilon(1e-5));
}

}  // namespace micro_batches_test
