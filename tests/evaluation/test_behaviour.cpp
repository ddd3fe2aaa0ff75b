// The behaviour statistics on hand-made trajectories (a known return, a non-turning episode, a
// stay, azimuth wrap-around), trajectories.json read back and refused when inconsistent, the
// behaviour picture's cells against the glimpse positions, and the median rule of the pictures.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <lookaround/evaluation/behaviour.hpp>
#include <lookaround/evaluation/behaviour_plot.hpp>
#include <lookaround/evaluation/episode_picture.hpp>
#include <random>

using namespace lookaround;
using namespace lookaround::evaluation;
using Catch::Matchers::Contains;

namespace behaviour_test {
// An episode from its start and motions on an N x M grid, elevation clamped.
Trajectory walk(int N, int M, GridPosition start, std::vector<Motion> motions) {
  Trajectory tr;
  tr.start = start;
  tr.views.push_back(start);
  for (const Motion& d : motions) {
    const GridPosition q = tr.views.back();
    tr.views.push_back(
        {std::clamp(q.elevation + d.elevation, 0, N - 1), ((q.azimuth + d.azimuth) % M + M) % M});
  }
  tr.motions = std::move(motions);
  tr.errors.assign(tr.views.size(), 1.0);
  return tr;
}

// N = 4, M = 8, T = 4. A returns to its start at t = 3; B never turns; C stays once and is
// clamped once; D wraps from azimuth 7 to 0 and 1, then turns back by two.
TrajectorySet hand_made() {
  TrajectorySet set;
  set.elevations = 4;
  set.azimuths = 8;
  MethodTrajectories m{"agent", 4, {}};
  m.episodes.push_back(walk(4, 8, {1, 0}, {{0, 1}, {0, -1}, {1, 0}}));   // A
  m.episodes.push_back(walk(4, 8, {0, 3}, {{1, 0}, {1, 0}, {1, 0}}));    // B
  m.episodes.push_back(walk(4, 8, {2, 5}, {{0, 0}, {0, 2}, {2, 0}}));    // C
  m.episodes.push_back(walk(4, 8, {3, 7}, {{0, 1}, {0, 1}, {-1, -2}}));  // D
  MethodTrajectories still{"one-view", 1, {}};
  still.episodes.push_back(walk(4, 8, {0, 0}, {}));
  set.methods = {still, m};
  return set;
}

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() /
                 ("lookaround_behaviour_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace behaviour_test

using behaviour_test::hand_made;
using behaviour_test::walk;

TEST_CASE("relative azimuths wrap the shorter way round", "[evaluation][behaviour]") {
  CHECK(relative_azimuth(0, 7, 8) == 1);
  CHECK(relative_azimuth(7, 0, 8) == -1);
  CHECK(relative_azimuth(4, 0, 8) == 4);  // half way: counted positive
  CHECK(relative_azimuth(5, 0, 8) == -3);
  CHECK(relative_azimuth(3, 0, 5) == -2);
  CHECK(relative_azimuth_column(-3, 8) == 0);
  CHECK(relative_azimuth_column(4, 8) == 7);
  CHECK(relative_azimuth_column(0, 10) == 4);
}

TEST_CASE("behaviour statistics of hand-made trajectories", "[evaluation][behaviour]") {
  const Behaviour b = behaviour(hand_made());
  REQUIRE(b.methods.size() == 1);  // one-view makes no motion: left out
  const MethodBehaviour& m = b.methods[0];
  CHECK(m.name == "agent");
  const BehaviourStats& s = m.all;
  CHECK(s.episodes == 4);
  CHECK(s.motions == 12);
  CHECK(s.turn_share == Approx(6.0 / 12));        // A 2, B 0, C 1, D 3
  CHECK(s.mean_abs_azimuth == Approx(8.0 / 12));  // D's wrap 7 -> 0 counts 1, not 7
  CHECK(s.mean_abs_elevation == Approx(6.0 / 12));
  CHECK(s.stay_share == Approx(1.0 / 12));         // C's (0, 0)
  CHECK(s.return_share == Approx(1.0 / 12));       // A back on its start
  CHECK(s.clamped_share == Approx(1.0 / 12));      // C's +2 from the row below the top
  CHECK(s.mean_distinct_azimuths == Approx(2.0));  // A 2, B 1, C 2, D 3
  CHECK(s.mean_distinct_views == Approx(3.5));     // A 3, B 4, C 3, D 4
  CHECK_THAT(s.distinct_azimuths,
             Catch::Matchers::Approx(std::vector<double>{0.25, 0.5, 0.25, 0.0}));
  CHECK_THAT(s.distinct_views, Catch::Matchers::Approx(std::vector<double>{0.0, 0.0, 0.5, 0.5}));
  // The window spans the motions made: d-el -1..2, d-az -2..2.
  CHECK(b.window.min_elevation == -1);
  CHECK(b.window.max_elevation == 2);
  CHECK(b.window.min_azimuth == -2);
  CHECK(b.window.max_azimuth == 2);
  CHECK(s.motion_share[b.window.index({1, 0})] == Approx(4.0 / 12));  // A 1, B 3
  CHECK(s.motion_share[b.window.index({0, 1})] == Approx(3.0 / 12));  // A 1, D 2
  CHECK(s.motion_share[b.window.index({2, 2})] == 0.0);
  const auto [top, share] = top_motion(s, b.window);
  CHECK(top == Motion{1, 0});
  CHECK(share == Approx(4.0 / 12));
  // By start elevation: B alone starts at 0 (never turns), A at 1 (the return), D at 3.
  REQUIRE(m.by_start_elevation.size() == 4);
  CHECK(m.by_start_elevation[0].episodes == 1);
  CHECK(m.by_start_elevation[0].turn_share == 0.0);
  CHECK(m.by_start_elevation[0].mean_distinct_azimuths == 1.0);
  CHECK(m.by_start_elevation[1].return_share == Approx(1.0 / 3));
  CHECK(m.by_start_elevation[2].stay_share == Approx(1.0 / 3));
  CHECK(m.by_start_elevation[3].turn_share == 1.0);
  CHECK(m.by_start_elevation[3].mean_abs_azimuth == Approx(4.0 / 3));
  // Landing at t = 2: A (1, +1), B (1, 0), C (2, 0), D (3, +1); at t = 4 D is back at 0.
  const auto cell = [&](int e, int d) { return static_cast<std::size_t>(e * 8 + d + 3); };
  CHECK(m.landing[1][cell(1, 1)] == 0.25);
  CHECK(m.landing[1][cell(1, 0)] == 0.25);
  CHECK(m.landing[1][cell(2, 0)] == 0.25);
  CHECK(m.landing[1][cell(3, 1)] == 0.25);
  CHECK(m.landing[3][cell(2, 0)] == 0.5);   // A at (2, 0), D at (2, 7) = start
  CHECK(m.landing[3][cell(3, 2)] == 0.25);  // C
  for (const auto& map : m.landing) {
    double sum = 0;
    for (double x : map) sum += x;
    CHECK(sum == Approx(1.0));
  }
}

TEST_CASE("behaviour.md and behaviour.json carry the statistics", "[evaluation][behaviour]") {
  const Behaviour b = behaviour(hand_made());
  const std::string md = behaviour_markdown(b);
  CHECK_THAT(md, Contains("| agent | 4 | 50.0 % | 0.67 | 0.50 | 2.00 | 3.50 | 8.3 % | 8.3 % | "
                          "8.3 % | (+1, 0) 33.3 % |"));
  CHECK_THAT(md, Contains("| agent, e0 (-67.5 deg) | 1 | 0.0 % |"));
  CHECK_THAT(md, Contains("| agent | all | 25.0 % | 50.0 % | 25.0 % | 0.0 % | 2.00 |"));
  CHECK_FALSE(Contains("one-view").match(md));
  const std::string json = behaviour_json(b);
  CHECK_THAT(json, Contains("\"motion_window\": {\"elevation\": [-1, 2], \"azimuth\": [-2, 2]}"));
  CHECK_THAT(json, Contains("\"return_share\": 0.0833333"));
  CHECK_THAT(json, Contains("{\"start_elevation\": 0, \"episodes\": 1"));
  const JsonValue doc = parse_json(json, "behaviour.json");  // well-formed
  const JsonValue* agent = doc.find("methods")->find("agent");
  REQUIRE(agent);
  CHECK(agent->find("landing")->array.size() == 4);
  CHECK(agent->find("all")->find("motion_histogram")->array.size() == 4);
}

TEST_CASE("trajectories.json round-trips and inconsistent files are refused",
          "[evaluation][behaviour]") {
  const auto dir = behaviour_test::temp_dir();
  const TrajectorySet set = hand_made();
  write_trajectories(dir / "trajectories.json", set);
  const TrajectorySet back = read_trajectories(dir / "trajectories.json");
  REQUIRE(back.methods.size() == 2);
  CHECK(back.methods[1].episodes[3].views == set.methods[1].episodes[3].views);
  CHECK(behaviour_markdown(behaviour(back)) == behaviour_markdown(behaviour(set)));
  const std::string good =
      "{\"elevations\": 4, \"azimuths\": 8, \"methods\": {\"m\": {\"glimpses\": 2, \"episodes\": "
      "[{\"viewgrid\": 0, \"start\": [3, 7], \"motions\": [[1, 1]], \"views\": [[3, 7], [3, 0]], "
      "\"error\": [1, 2]}]}}}";
  CHECK(parse_trajectories(good).methods[0].episodes[0].views[1] == GridPosition{3, 0});
  const auto bad = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  CHECK_THROWS_WITH(parse_trajectories(bad("[3, 0]]", "[3, 1]]")),
                    Contains("m, episode 0: view 1 does not follow"));
  CHECK_THROWS_WITH(parse_trajectories(bad("[3, 0]]", "[4, 0]]")), Contains("outside the 4 x 8"));
  CHECK_THROWS_WITH(parse_trajectories(bad("[1, 2]", "[1]")), Contains("1 errors for T = 2"));
  CHECK_THROWS_WITH(parse_trajectories(bad("\"start\": [3, 7]", "\"start\": [2, 7]")),
                    Contains("not the start view"));
  CHECK_THROWS_WITH(parse_trajectories(bad("\"glimpses\": 2", "\"glimpses\": \"2\"")),
                    Contains("\"glimpses\" has the wrong type"));
  CHECK_THROWS_WITH(parse_trajectories(bad("[1, 1]]", "[1.5, 1]]")), Contains("an integer"));
  CHECK_THROWS_WITH(parse_trajectories(bad("[1, 1]]", "[1, 17]]")),
                    Contains("motion 0 is larger than the grid"));
  CHECK_THROWS_WITH(parse_trajectories(bad("\"azimuths\": 8", "\"azimuths\": 100000")),
                    Contains("1 to 256 elevations and azimuths, not 4 x 100000"));
  CHECK_THROWS_WITH(parse_trajectories(bad("\"glimpses\": 2", "\"glimpses\": 5000")),
                    Contains("glimpses must be 1 to 1024"));
  // 300 glimpses on a 256 x 256 grid would make behaviour()'s landing map 150 MiB; 256 fit.
  const std::string big =
      bad("\"elevations\": 4, \"azimuths\": 8", "\"elevations\": 256, \"azimuths\": 256");
  const auto glimpses = [&](const std::string& t) {
    std::string s = big;
    s.replace(s.find("\"glimpses\": 2"), 13, "\"glimpses\": " + t);
    return s;
  };
  CHECK_THROWS_WITH(parse_trajectories(glimpses("300")),
                    Contains("300 glimpses on a 256 x 256 grid are more than 2^24 landing cells"));
  CHECK_THROWS_WITH(parse_trajectories(glimpses("256")),
                    Contains("2 views, 1 motions and 2 errors for T = 256"));
  CHECK_THROWS_WITH(parse_trajectories(good.substr(0, 60), "run/trajectories.json"),
                    Contains("run/trajectories.json: malformed JSON at byte"));
  CHECK_THROWS_WITH(read_trajectories(dir / "missing.json"), Contains("cannot open"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("behaviour.png paints each glimpse's cell and nothing else", "[evaluation][behaviour]") {
  // One episode (D): every panel holds one cell of share 1, the darkest colour.
  TrajectorySet set;
  set.elevations = 4;
  set.azimuths = 8;
  const Trajectory d = walk(4, 8, {3, 7}, {{0, 1}, {0, 1}, {-1, -2}});
  set.methods.push_back({"d", 4, {d}});
  const Behaviour b = behaviour(set);
  BehaviourPictureOptions o;
  o.numbers = false;
  const Image img = behaviour_picture(b, o);
  const BehaviourPictureLayout L(b, o);
  CHECK(img.width == L.width);
  CHECK(img.height == L.height);
  CHECK(L.scale_top == 1.0);
  const auto dark = behaviour_colour(1.0, 1.0), blank = behaviour_colour(0.0, 1.0);
  CHECK(dark == std::array<std::uint8_t, 3>{8, 48, 107});
  for (int t = 0; t < 4; ++t) {
    const GridPosition p = d.views[static_cast<std::size_t>(t)];
    const int column = relative_azimuth_column(relative_azimuth(p.azimuth, 7, 8), 8);
    for (int e = 0; e < 4; ++e)
      for (int c = 0; c < 8; ++c) {
        const auto [x, y] = L.cell_origin(0, t, e, c);
        const bool glimpsed = e == p.elevation && c == column;
        for (int ch = 0; ch < 3; ++ch)
          CHECK(img.at(x + L.cell / 2, y + L.cell / 2, ch) ==
                (glimpsed ? dark : blank)[static_cast<std::size_t>(ch)]);
      }
  }
  // Shares between the ends are in between, and the scale is monotone.
  const auto mid = behaviour_colour(0.5, 1.0);
  CHECK(mid[0] < blank[0]);
  CHECK(mid[0] > dark[0]);
  CHECK_THROWS_WITH(behaviour_picture(Behaviour{}), Contains("no method"));
}

TEST_CASE("the pictures' episodes are the ones nearest the median", "[evaluation][behaviour]") {
  CHECK(median({5, 1, 9, 4, 7}) == 5.0);
  CHECK(median({3, 1, 2, 4}) == 2.5);
  CHECK(std::isnan(median({})));
  // Median 5: itself, then 4 (1 away), then 7 (2 away).
  CHECK(nearest_median({5, 1, 9, 4, 7}, 3) == std::vector<std::size_t>{0, 3, 4});
  // Median 6 of an even count: 2 and 10 are both 4 away; the lower index goes first.
  CHECK(nearest_median({1, 2, 10, 11}, 4) == std::vector<std::size_t>{1, 2, 0, 3});
  CHECK(nearest_median({1, 2}, 5).size() == 2);
  CHECK(nearest_median({}, 2).empty());
  CHECK_THROWS_WITH(nearest_median({1, std::nan(""), 3}, 1), Contains("non-finite"));
}
