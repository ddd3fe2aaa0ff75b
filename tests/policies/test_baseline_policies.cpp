// Large-action and horizon-sweep motions, at the poles and in the middle rows.
#include <catch2/catch.hpp>
#include <lookaround/policies/horizon_sweep_policy.hpp>
#include <lookaround/policies/large_action_policy.hpp>
#include <vector>

using namespace lookaround;
using policies::Choice;

namespace {
template <class G>
using Env = LookAroundEnv<G, paper_actions, float>;

// Runs `steps` motions of `policy` from `start` and returns every position, start included.
template <class G, class Policy>
std::vector<GridPosition> trajectory(Policy policy, GridPosition start, int steps) {
  const ViewgridBatch<G, float> grids(1);
  Env<G> env(grids);
  const std::vector<GridPosition> starts{start};
  env.reset(starts);
  Rng rng(1);
  std::vector<GridPosition> path{env.position(0)};
  std::vector<int> action(1);
  for (int t = 0; t < steps; ++t) {
    policy.choose(Choice<Env<G>, float>{env, nullptr, t, steps + 1}, action, rng);
    env.step(action);
    path.push_back(env.position(0));
  }
  return path;
}
using P = std::vector<GridPosition>;
using Sun = Geometry<4, 8, 8, 8, 1>;
using Objects = Geometry<6, 10, 8, 8, 1>;
}  // namespace

static_assert(policies::ExplorationPolicy<policies::LargeActionPolicy, Env<Sun>, float>);
static_assert(policies::ExplorationPolicy<policies::HorizonSweepPolicy, Env<Sun>, float>);
static_assert(!policies::LargeActionPolicy::learned && !policies::LargeActionPolicy::needs_logits);
static_assert(!policies::HorizonSweepPolicy::learned &&
              !policies::HorizonSweepPolicy::needs_logits);

TEST_CASE("large-action repeats (+2, +2) and sweeps the pole row once clamped", "[policies]") {
  const policies::LargeActionPolicy large;
  // From the bottom row: +2 rows, then clamped at the top after one more row.
  CHECK(trajectory<Sun>(large, {0, 0}, 4) == P{{0, 0}, {2, 2}, {3, 4}, {3, 6}, {3, 0}});
  // Starting at the top pole, elevation stays clamped: only the azimuth moves.
  CHECK(trajectory<Sun>(large, {3, 7}, 3) == P{{3, 7}, {3, 1}, {3, 3}, {3, 5}});
  // Downward, at the bottom pole.
  policies::LargeActionPolicy down;
  down.elevation_direction = -1;
  down.azimuth_direction = -1;
  CHECK(trajectory<Sun>(down, {0, 1}, 3) == P{{0, 1}, {0, 7}, {0, 5}, {0, 3}});
  CHECK(trajectory<Sun>(down, {3, 0}, 2) == P{{3, 0}, {1, 6}, {0, 4}});
}

TEST_CASE("large-action with the bounce rule reverses at the poles", "[policies]") {
  policies::LargeActionPolicy bounce;
  bounce.pole_rule = policies::PoleRule::bounce;
  // At the top pole it turns down at once; clamped at the bottom it turns up again.
  CHECK(trajectory<Sun>(bounce, {3, 0}, 4) == P{{3, 0}, {1, 2}, {0, 4}, {2, 6}, {3, 0}});
  CHECK(trajectory<Sun>(bounce, {0, 0}, 3) == P{{0, 0}, {2, 2}, {3, 4}, {1, 6}});
  CHECK(trajectory<Objects>(bounce, {5, 9}, 3) == P{{5, 9}, {3, 1}, {1, 3}, {0, 5}});
}

TEST_CASE("horizon sweep leaves the poles for the middle rows, then keeps +2 azimuth",
          "[policies]") {
  using H = policies::HorizonSweepPolicy;
  // Middle bands: rows 1-2 of 4, 2-3 of 6, row 1 of 3 and row 0 of 1.
  CHECK(H::elevation_step(0, 4, 2) == 1);
  CHECK(H::elevation_step(3, 4, 2) == -1);
  CHECK(H::elevation_step(1, 4, 2) == 0);
  CHECK(H::elevation_step(2, 4, 2) == 0);
  CHECK(H::elevation_step(0, 6, 2) == 2);
  CHECK(H::elevation_step(0, 6, 1) == 1);
  CHECK(H::elevation_step(5, 6, 2) == -2);
  CHECK(H::elevation_step(0, 3, 2) == 1);
  CHECK(H::elevation_step(2, 3, 2) == -1);
  CHECK(H::elevation_step(0, 1, 2) == 0);
  const H sweep;
  CHECK(trajectory<Sun>(sweep, {0, 0}, 3) == P{{0, 0}, {1, 2}, {1, 4}, {1, 6}});
  CHECK(trajectory<Sun>(sweep, {3, 7}, 2) == P{{3, 7}, {2, 1}, {2, 3}});
  CHECK(trajectory<Sun>(sweep, {2, 0}, 4) == P{{2, 0}, {2, 2}, {2, 4}, {2, 6}, {2, 0}});
  CHECK(trajectory<Objects>(sweep, {5, 0}, 2) == P{{5, 0}, {3, 2}, {3, 4}});
  H left;
  left.azimuth_direction = -1;
  CHECK(trajectory<Objects>(left, {0, 1}, 2) == P{{0, 1}, {2, 9}, {2, 7}});
}
