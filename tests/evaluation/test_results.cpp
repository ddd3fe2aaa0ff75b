// The protocol's arithmetic on hand-computed errors, and the table / JSON / CSV renderings.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/evaluation/results.hpp>

using namespace lookaround::evaluation;

TEST_CASE("average, adversarial and per-glimpse errors from hand-made episodes", "[evaluation]") {
  // 2 viewgrids x 3 starts x 2 glimpses.
  EpisodeErrors e(2, 3, 2);
  const double v[2][3][2] = {{{0.010, 0.004}, {0.020, 0.006}, {0.030, 0.011}},
                             {{0.040, 0.020}, {0.050, 0.015}, {0.060, 0.010}}};
  for (std::size_t g = 0; g < 2; ++g)
    for (int s = 0; s < 3; ++s)
      for (int t = 0; t < 2; ++t) e.at(g, s, t) = v[g][s][t];
  const MethodResult r = summarize(e);
  // Final errors: 4, 6, 11 and 20, 15, 10 (x 1000): mean 66 / 6 = 11; worst 11 and 20: 15.5.
  CHECK(r.average == Approx(11.0));
  CHECK(r.adversarial == Approx(15.5));
  REQUIRE(r.per_t.size() == 2);
  CHECK(r.per_t[0] == Approx(35.0));  // (10 + 20 + 30 + 40 + 50 + 60) / 6
  CHECK(r.per_t[1] == Approx(11.0));
  CHECK(summarize(e, 1.0).average == Approx(0.011));
  // Standard errors over the 2 viewgrids (sample deviation / sqrt 2). Final errors per viewgrid:
  // means 7 and 15 -> deviation sqrt(32), error 4; worst 11 and 20 -> 4.5; glimpse 1: means 20
  // and 50 -> 15.
  CHECK(r.average_sem == Approx(4.0));
  CHECK(r.adversarial_sem == Approx(4.5));
  REQUIRE(r.per_t_sem.size() == 2);
  CHECK(r.per_t_sem[0] == Approx(15.0));
  CHECK(r.per_t_sem[1] == Approx(4.0));
  CHECK(summarize(e, 1.0).average_sem == Approx(0.004));
  CHECK(improvement_percent(8.0, 10.0) == Approx(20.0));
  CHECK(improvement_percent(12.0, 10.0) == Approx(-20.0));
  CHECK_THROWS(improvement_percent(1.0, 0.0));
  CHECK_THROWS_WITH(e.at(2, 0, 0), Catch::Contains("outside"));
  e.at(1, 1, 1) = std::nan("");
  CHECK_THROWS_WITH(summarize(e), Catch::Contains("non-finite"));
  CHECK_THROWS(summarize(EpisodeErrors()));
}

TEST_CASE("the standard error is over viewgrids, unknown for one", "[evaluation]") {
  CHECK(standard_error({1.0, 2.0, 3.0}) == Approx(1.0 / std::sqrt(3.0)));
  CHECK(standard_error({5.0, 5.0}) == 0.0);
  CHECK(std::isnan(standard_error({5.0})));
  CHECK(std::isnan(standard_error({})));
  // 3 viewgrids x 2 starts: the starts of a viewgrid are averaged first, so a viewgrid whose
  // starts differ wildly but average the same as the others adds no spread.
  EpisodeErrors e(3, 2, 1);
  const double v[3][2] = {{0.001, 0.003}, {0.000, 0.004}, {0.005, 0.001}};
  for (std::size_t g = 0; g < 3; ++g)
    for (int s = 0; s < 2; ++s) e.at(g, s, 0) = v[g][s];
  const MethodResult r = summarize(e);
  CHECK(r.average == Approx(2.0 + 1.0 / 3.0));               // means 2, 2, 3
  CHECK(r.average_sem == Approx(1.0 / 3.0));                 // deviation sqrt(1/3), over sqrt(3)
  CHECK(r.adversarial_sem == Approx(1.0 / std::sqrt(3.0)));  // worst 3, 4, 5: deviation 1
  EpisodeErrors one(1, 4, 2);
  CHECK(std::isnan(summarize(one).average_sem));
}

namespace {
Results sample() {
  Results r;
  r.set("one-view", {10.0, 20.0, {10.0}});
  r.set("look \"around\"", {7.5, 12.25, {10.0, 8.0, 7.5}, 0.5, 1.25, {1.0, 0.75, 0.5}});
  return r;
}
}  // namespace

TEST_CASE("results keep the insertion order and render as table, JSON and CSV", "[evaluation]") {
  Results r = sample();
  r.set("one-view", {10.0, 20.0, {10.0}});  // replacing keeps the place
  REQUIRE(r.names() == std::vector<std::string>{"one-view", "look \"around\""});
  CHECK(r.max_glimpses() == 3);
  CHECK_THROWS_WITH(r.at("nope"), Catch::Contains("nope"));
  const std::string table = markdown_table(r);
  CHECK(table.find("| method | average | ± | adversarial | ± | % better than one-view (average) "
                   "| per-t |") == 0);
  // Unknown standard errors stay blank.
  CHECK(table.find("| one-view | 10.00 |  | 20.00 |  |  | 10.00 |") != std::string::npos);
  CHECK(table.find("| look \"around\" | 7.50 | 0.50 | 12.25 | 1.25 | 25.0 | 10.00 8.00 7.50 |") !=
        std::string::npos);
  CHECK(to_json(r) ==
        "{\n  \"methods\": {\n"
        "    \"one-view\": {\"average\": 10, \"average_sem\": null, \"adversarial\": 20, "
        "\"adversarial_sem\": null, \"per_t\": [10], \"per_t_sem\": []},\n"
        "    \"look \\\"around\\\"\": {\"average\": 7.5, \"average_sem\": 0.5, "
        "\"adversarial\": 12.25, \"adversarial_sem\": 1.25, \"per_t\": [10, 8, 7.5], "
        "\"per_t_sem\": [1, 0.75, 0.5]}\n  }\n}\n");
  CHECK(to_csv(r) ==
        "method,average,average_sem,adversarial,adversarial_sem,improvement_percent,error_t1,"
        "error_t2,error_t3,sem_t1,sem_t2,sem_t3\n"
        "one-view,10,,20,,,10,,,,,\n"
        "\"look \"\"around\"\"\",7.5,0.5,12.25,1.25,25,10,8,7.5,1,0.75,0.5\n");
  // Without a one-view entry the improvement column stays blank.
  Results alone;
  alone.set("x", {1.0, 2.0, {1.0}});
  CHECK(to_csv(alone) ==
        "method,average,average_sem,adversarial,adversarial_sem,improvement_percent,error_t1,"
        "sem_t1\nx,1,,2,,,1,\n");
  CHECK(to_json(Results()) == "{\n  \"methods\": {}\n}\n");
  CHECK_THROWS(r.set("", {}));
}
