// The demonstration sidekick on hand-made coverage tables: set coverage saturates at 1 per
// target view, the greedy trajectory is the one computed by hand, and the t_sup schedule.
#include <catch2/catch.hpp>
#include <lookaround/sidekicks/demonstration_policy.hpp>
#include <lookaround/sidekicks/demonstration_sidekick.hpp>
#include <lookaround/training/trainer_hooks.hpp>

using namespace lookaround;
using namespace lookaround::sidekicks;

namespace {
using Toy = Geometry<2, 4, 8, 8, 1>;  // views 0..3 on elevation 0, 4..7 on elevation 1
using ToyActions = ActionSpace<3, 3>;
using ToyEnv = LookAroundEnv<Toy, ToyActions, float>;
using Demo = DemonstrationSidekick<Toy, ToyActions>;
static_assert(training::Imitation<DemonstrationSidekick<Toy, ToyActions>, ToyEnv>);
static_assert(policies::ExplorationPolicy<DemonstrationPolicy<Toy, ToyActions>, ToyEnv, float>);

int toy_action(int de, int da) {
  return ToyActions::index({de, da});
}

// Every view covers itself fully; view 5 also covers views 6 and 2 by half, view 3 covers
// view 7 by 0.9, view 1 covers view 2 by 0.8.
std::vector<float> hand_coverage() {
  std::vector<float> c(64, 0.0f);
  auto at = [&](int i, int j) -> float& { return c[static_cast<std::size_t>(i * 8 + j)]; };
  for (int i = 0; i < 8; ++i) at(i, i) = 1.0f;
  at(5, 6) = 0.5f;
  at(5, 2) = 0.5f;
  at(3, 7) = 0.9f;
  at(1, 2) = 0.8f;
  return c;
}
}  // namespace

TEST_CASE("set coverage saturates at 1 per target view", "[sidekicks][coverage]") {
  // Four views: coverage rows of views 0 and 1.
  const std::vector<float> c{1.0f, 0.6f, 0.2f, 0.0f,  //
                             0.6f, 1.0f, 0.0f, 0.3f,  //
                             0.0f, 0.0f, 1.0f, 0.0f,  //
                             1.0f, 1.0f, 1.0f, 1.0f};
  SetCoverage set(c, 4);
  CHECK(set.value() == 0.0);
  CHECK(set.gain(0) == Approx(1.8));
  set.add(0);
  CHECK(set.value() == Approx(1.8));
  // Adding view 1: views 0 and 1 would sum to 1.6 each but count 1; 0.2 + 0.3 on the others.
  CHECK(set.gain(1) == Approx(0.7));
  set.add(1);
  CHECK(set.value() == Approx(2.5));
  CHECK(set.gain(0) == 0.0);  // already in the set
  set.add(0);
  CHECK(set.value() == Approx(2.5));
  // View 3 covers everything: the total stops at one per target view.
  CHECK(set.gain(3) == Approx(1.5));
  set.add(3);
  CHECK(set.value() == Approx(4.0));
  CHECK(set.gain(2) == 0.0);
  CHECK_THROWS(set.add(4));
  CHECK_THROWS(SetCoverage(c, 3));
}

TEST_CASE("the greedy demonstration is the trajectory computed by hand", "[sidekicks][coverage]") {
  const auto c = hand_coverage();
  // From (0, 0) the reachable views are 3, 0, 1 (elevation 0) and 7, 4, 5 (elevation 1).
  // Gains: 3 -> 1.9, 1 -> 1.8, 5 -> 2.0, 7 and 4 -> 1: go to view 5 = (1, 1), motion (+1, +1).
  // From (1, 1): views 0, 1, 2, 4, 5, 6. View 1 adds 1 + 0.5 (view 2 reaches 1.3 but counts 1),
  // view 2 adds 0.5, 4 adds 1, 6 adds 0.5: go to view 1 = (0, 1), motion (-1, 0).
  // From (0, 1): view 2 is saturated already (gain 0), view 4 adds 1, view 6 adds 0.5:
  // go to view 4 = (1, 0), motion (+1, -1). Without saturation view 2 would tie with view 4
  // and win (lower action index).
  const std::vector<int> expected{toy_action(1, 1), toy_action(-1, 0), toy_action(1, -1)};
  CHECK(demonstration_actions<Toy, ToyActions>(c, {0, 0}, 4) == expected);
  CHECK(demonstration_actions<Toy, ToyActions>(c, {0, 0}, 1).empty());

  // The sidekick gives the same actions step by step from an environment, item 1 of a batch
  // whose tables are [other, hand].
  std::vector<float> tables(128, 0.5f);
  std::copy(c.begin(), c.end(), tables.begin() + 64);
  DemonstrationOptions o;
  o.episode_length = 4;
  const DemonstrationSidekick<Toy, ToyActions> sidekick(tables, o);
  ViewgridBatch<Toy, float> grids(1);
  ToyEnv env(grids);
  env.reset(std::vector<GridPosition>{{0, 0}});
  const std::vector<std::size_t> items{1};
  std::vector<int> out(1);
  for (int t = 0; t < 3; ++t) {
    sidekick.targets(env, items, t, out);
    CHECK(out[0] == expected[static_cast<std::size_t>(t)]);
    env.step(out);
  }
  CHECK(env.position(0) == GridPosition{1, 0});
  CHECK_THROWS_WITH(sidekick.targets(env, std::vector<std::size_t>{2}, 0, out),
                    Catch::Contains("item 2"));
}

TEST_CASE("t_sup starts at T - 1 and drops by one every 50 epochs", "[sidekicks][schedule]") {
  DemonstrationOptions o;
  o.episode_length = 4;
  const DemonstrationSidekick<Toy, ToyActions> s(std::vector<float>(64, 0.0f), o);
  CHECK(s.supervised_steps(0) == 3);
  CHECK(s.supervised_steps(49) == 3);
  CHECK(s.supervised_steps(50) == 2);
  CHECK(s.supervised_steps(149) == 1);
  CHECK(s.supervised_steps(150) == 0);
  CHECK(s.supervised_steps(1000) == 0);
  CHECK(s.supervises(2, 0));
  CHECK_FALSE(s.supervises(3, 0));
  CHECK(s.supervises(0, 100));  // t_sup = 1
  CHECK_FALSE(s.supervises(1, 100));
  CHECK_FALSE(s.supervises(0, 150));
  CHECK(s.weight() == 1e-3);
  o.initial_supervised_steps = 1;
  o.drop_every = 2;
  const DemonstrationSidekick<Toy, ToyActions> t(std::vector<float>(64, 0.0f), o);
  CHECK(t.supervised_steps(1) == 1);
  CHECK(t.supervised_steps(2) == 0);
  CHECK_THROWS_WITH(Demo(std::vector<float>(63, 0.0f)), Catch::Contains("whole"));
  CHECK_THROWS_WITH(Demo(std::vector<float>(64, -1.0f)), Catch::Contains("[0, 1]"));
}

TEST_CASE("coverage from one-view errors, normalised over all pairs or per target",
          "[sidekicks][coverage]") {
  // Errors 0.001, 0.002, 0.004 give raw coverage 1, 1/2, 1/4 (1 / (1000 e)).
  OneViewTables<Toy> t(1);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) t.error(0, i, j) = i == j ? 0.001f : 0.004f;
  t.error(0, 2, 5) = 0.002f;
  const auto all = t.coverage(0);
  CHECK(all[2 * 8 + 2] == Approx(1.0f));
  CHECK(all[2 * 8 + 5] == Approx(1.0f / 3.0f));  // (1/2 - 1/4) / (1 - 1/4)
  CHECK(all[2 * 8 + 6] == Approx(0.0f).margin(1e-6));
  // Per target view 5: sources give 1/4 except view 2 (1/2) and view 5 itself (1).
  const auto per = t.coverage(0, CoverageNormalization::per_target);
  CHECK(per[2 * 8 + 5] == Approx(1.0f / 3.0f));
  CHECK(per[5 * 8 + 5] == Approx(1.0f));
  // Target view 6 sees only 1/4 and 1: normalised to 0 and 1.
  CHECK(per[0 * 8 + 6] == Approx(0.0f).margin(1e-6));
  t.error(0, 0, 0) = std::nanf("");
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("finite"));
}
