// Data-parallel training over MPI: the parameters of a 2-rank run equal a 1-process run's at the
// same global batch, bit for bit, and so do 1-, 2-, 3- and 4-rank runs' (the ordered
// reduce-scatter); BatchNorm's running statistics and the average-reward baseline too; a 2-rank
// run resumes on one.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <lookaround/adapters/mpi.hpp>
#include <lookaround/training/trainer.hpp>
#include <support/scene_splits.hpp>
#include <support/toy_train_options.hpp>

#include "first_ranks.hpp"

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
using DpG = Geometry<4, 8, 8, 8, 3>;
using DpModel = model::LookAroundModel<DpG, paper_actions, float>;

const Dataset<DpG>& dp_data() {
  static const auto data = testing::scene_splits<DpG>(32, 8, 3);
  return data;
}

training::TrainOptions dp_options(int epochs) {
  training::TrainOptions o = testing::toy_train_options(4, epochs);
  o.label = "dp";
  return o;
}

// Rank 0 names the folder (pid), every rank uses it.
fs::path shared_dir(mpi::MpiCommunicator& comm, const std::string& name) {
  std::uint64_t id[1] = {static_cast<std::uint64_t>(::getpid())};
  comm.broadcast(std::span<std::uint64_t>(id));
  const fs::path dir =
      fs::temp_directory_path() / ("lookaround_mpi_" + name + "_" + std::to_string(id[0]));
  if (comm.root()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  comm.barrier();
  return dir;
}

void init(DpModel& m, std::uint64_t seed) {
  Rng rng(seed);
  m.reset_parameters(rng);
}

void require_same(DpModel& a, DpModel& b) {
  auto pa = a.parameters(), pb = b.parameters();
  REQUIRE(pa.size() == pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    INFO(pa[k]->name);
    REQUIRE(pa[k]->value == pb[k]->value);
  }
  auto ba = a.buffers(), bb = b.buffers();
  REQUIRE(ba.size() == bb.size());
  for (std::size_t k = 0; k < ba.size(); ++k) {
    INFO(ba[k]->name);
    REQUIRE(ba[k]->value == bb[k]->value);
  }
}

// Every parameter and buffer, bit for bit (no REQUIRE: ranks of a sub-communicator must all
// go on to the next collective).
bool same_bits(DpModel& a, DpModel& b) {
  const auto flat = [](DpModel& m) {
    std::vector<float> v;
    for (auto* p : m.parameters()) v.insert(v.end(), p->value.data(), p->value.data() + p->size());
    for (auto* x : m.buffers()) v.insert(v.end(), x->value.data(), x->value.data() + x->size());
    return v;
  };
  const auto fa = flat(a), fb = flat(b);
  return fa.size() == fb.size() &&
         std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(float)) == 0;
}
}  // namespace

TEST_CASE("1, 2, 3 and 4 ranks train the parameters of 1 process, bit for bit", "[mpi][ranks]") {
  mpi::MpiCommunicator world;
  // One epoch of 4 steps, each in 4 pieces of 2 episodes: on 3 ranks 1, 1 and 2 pieces. SENSE
  // and FUSE frozen (phase 2), so that the exchanged values (every other gradient and every
  // buffer) split into 3 or 4 unequal segments.
  auto o = dp_options(1);
  o.freeze_sense_fuse = true;
  DpModel alone, start;
  init(alone, 11);
  init(start, 11);
  training::Trainer<DpG> b(alone, o);  // one process: LocalCommunicator
  b.fit(dp_data());
  std::size_t width = 0;
  for (auto* p : alone.parameters())
    if (!p->frozen) width += static_cast<std::size_t>(p->size());
  for (auto* x : alone.buffers()) width += static_cast<std::size_t>(x->size());
  INFO(width << " values a piece");
  CHECK((width % 3 != 0 && width % 4 != 0));
  CHECK_FALSE(same_bits(alone, start));  // training moved the weights
  for (int n = 1; n <= world.size(); ++n) {
    testing::FirstRanks sub(world.comm(), n);
    if (!sub.member()) continue;
    INFO(n << " ranks");
    mpi::MpiCommunicator c(sub.comm());
    DpModel spread;
    init(spread, 11 + static_cast<std::uint64_t>(c.rank()));  // rank 0's weights broadcast
    training::Trainer<DpG> a(spread, o);
    a.set_communicator(c);
    a.fit(dp_data());
    CHECK(same_bits(spread, alone));
    CHECK(a.history().back().loss == b.history().back().loss);
    CHECK(a.history().back().val_error == b.history().back().val_error);
    if (n > 1) CHECK(c.total_traffic().received > 0);
  }
}

TEST_CASE("2 ranks train the parameters 1 process trains at the same global batch",
          "[mpi][training]") {
  mpi::MpiCommunicator world;
  REQUIRE(world.size() >= 2);
  // Ranks start from different weights: the broadcast from rank 0 must make them agree.
  DpModel spread, alone, start;
  init(spread, 1 + static_cast<std::uint64_t>(world.rank()));
  init(alone, 1);
  init(start, 1);
  training::Trainer<DpG> a(spread, dp_options(1));
  a.set_communicator(world);
  a.fit(dp_data());
  training::Trainer<DpG> b(alone, dp_options(1));  // one process: LocalCommunicator
  b.fit(dp_data());
  require_same(spread, alone);
  CHECK(a.history().back().val_error == b.history().back().val_error);
  CHECK(a.history().back().loss == b.history().back().loss);
  // Adam's moments agree too, so later steps will.
  const auto sa = a.optimizer().state(), sb = b.optimizer().state();
  for (std::size_t k = 0; k < sa.size(); ++k) {
    REQUIRE(sa[k].exp_avg == sb[k].exp_avg);
    REQUIRE(sa[k].exp_avg_sq == sb[k].exp_avg_sq);
  }
  // Training happened: the weights moved from the start.
  CHECK_FALSE(spread.parameters().front()->value == start.parameters().front()->value);
}

TEST_CASE("the average-reward baseline counts every rank's episodes alike", "[mpi][training]") {
  mpi::MpiCommunicator world;
  // Two epochs of four steps: from the second step on, each step subtracts the averages of the
  // steps before it, so a rank that counted only its own pieces would train other weights.
  DpModel spread, alone;
  init(spread, 7);
  init(alone, 7);
  auto o = dp_options(2);
  o.loss.advantage = training::Advantage::average;
  training::Trainer<DpG> a(spread, o), b(alone, o);
  a.set_communicator(world);
  a.fit(dp_data());
  b.fit(dp_data());
  CHECK(a.reward_baseline().episodes == 64);
  CHECK(a.reward_baseline().sum == b.reward_baseline().sum);
  require_same(spread, alone);
}

TEST_CASE("BatchNorm running statistics are per piece and the same on every rank",
          "[mpi][training]") {
  mpi::MpiCommunicator world;
  DpModel spread, alone;
  init(spread, 5);
  init(alone, 5);
  std::vector<std::size_t> items(8);
  for (std::size_t k = 0; k < items.size(); ++k) items[k] = k;
  auto opt = dp_options(1);
  training::Trainer<DpG> a(spread, opt), b(alone, opt);
  a.set_communicator(world);
  a.set_mean(dp_data().mean());
  b.set_mean(dp_data().mean());
  const std::vector<nn::Tensor<float>> before = [&] {
    std::vector<nn::Tensor<float>> v;
    for (auto* x : spread.buffers()) v.push_back(x->value);
    return v;
  }();
  a.iteration(dp_data().train, items, 0);
  b.iteration(dp_data().train, items, 0);
  require_same(spread, alone);
  bool moved = false;
  for (std::size_t k = 0; k < before.size(); ++k)
    moved |= !(before[k] == spread.buffers()[k]->value);
  CHECK(moved);
  // Per piece, not per batch: the same batch in 2 pieces normalises differently than in 4.
  DpModel other;
  init(other, 5);
  opt.micro_batches = 2;
  training::Trainer<DpG> c(other, opt);
  c.set_mean(dp_data().mean());
  c.iteration(dp_data().train, items, 0);
  bool differs = false;
  for (std::size_t k = 0; k < before.size(); ++k)
    differs |= !(other.buffers()[k]->value == spread.buffers()[k]->value);
  CHECK(differs);
}

TEST_CASE("a 2-rank run resumes on 1 process and continues identically", "[mpi][training]") {
  mpi::MpiCommunicator world;
  const fs::path dir = shared_dir(world, "resume");
  DpModel straight, first;
  init(straight, 3);
  init(first, 3);
  auto o2 = dp_options(2);
  o2.run_dir = dir / "straight";
  training::Trainer<DpG> a(straight, o2);
  a.set_communicator(world);
  a.fit(dp_data());
  auto o1 = dp_options(1);
  // Each rank names its own folder: only rank 0's may appear.
  o1.run_dir = dir / ("first_rank" + std::to_string(world.rank()));
  training::Trainer<DpG> b(first, o1);
  b.set_communicator(world);
  b.fit(dp_data());
  world.barrier();  // rank 0 wrote the checkpoint
  const fs::path last = dir / "first_rank0" / "dp_last.ckpt";
  REQUIRE(fs::exists(last));
  CHECK_FALSE(fs::exists(dir / "first_rank1"));
  DpModel resumed;
  init(resumed, 99);
  auto o3 = dp_options(2);
  training::Trainer<DpG> c(resumed, o3);  // one process
  c.resume(last);
  REQUIRE(c.epochs_done() == 1);
  c.fit(dp_data());
  require_same(resumed, straight);
  CHECK(c.history().back().val_error == a.history().back().val_error);
  world.barrier();
  if (world.root()) fs::remove_all(dir);
}

namespace {
fs::path kill_dir() {
  const char* d = std::getenv("LOOKAROUND_KILL_DIR");
  if (!d) throw std::runtime_error("kill test: set LOOKAROUND_KILL_DIR");
  return d;
}

// Kills this process (rank `victim`) when its `at`-th episode begins: a rank lost mid-epoch.
struct KillAtEpisode {
  static constexpr bool active = true;
  int rank = 0, victim = 1, at = 0, seen = 0;
  template <class Env>
  void begin_episode(const Env&, std::span<const std::size_t>, int) {
    if (rank != victim || ++seen != at) return;
    // When it died, for the script to time the job's end from.
    std::ofstream(kill_dir() / "killed_at") << std::time(nullptr) << '\n';
    std::raise(SIGKILL);
  }
  template <class Env>
  void rewards(const Env&, int, std::span<typename Env::scalar>) {}
};
}  // namespace

// Run by tests/mpi/run_kill.cmake only: 2 ranks, rank 1 killed in epoch 2 of 3.
TEST_CASE("kill: rank 1 dies mid-epoch", "[.kill]") {
  mpi::MpiCommunicator world;
  DpModel m;
  init(m, 7);
  auto o = dp_options(3);
  o.run_dir = kill_dir();
  // 4 steps an epoch, 2 of the 4 pieces on rank 1: its 11th piece is in step 2 of epoch 2.
  KillAtEpisode kill{world.rank(), 1, 11, 0};
  training::Trainer<DpG, paper_actions, float, policies::LearnedPolicy, KillAtEpisode> t(m, o, {},
                                                                                         kill);
  t.set_communicator(world);
  t.fit(dp_data());
  FAIL("rank 1 should have been killed");
}

// Then, on one process: what the killed job left loads and the run continues from it.
TEST_CASE("kill: the last checkpoint loads and the run resumes", "[.kill-check]") {
  DpModel m;
  init(m, 8);
  auto o = dp_options(3);
  o.run_dir = kill_dir();
  training::Trainer<DpG> t(m, o);
  t.resume(t.last_checkpoint());
  CHECK(t.epochs_done() == 1);
  t.fit(dp_data());
  CHECK(t.epochs_done() == 3);
}
