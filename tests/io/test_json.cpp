// The small JSON reader: values of every kind, escapes, and malformed text refused with the byte
// where it goes wrong (never a crash, also for deep nesting).
#include <catch2/catch.hpp>
#include <lookaround/io/json.hpp>
#include <string>

using namespace lookaround;
using Catch::Matchers::Contains;

TEST_CASE("parse_json reads every kind of value", "[io][json]") {
  const JsonValue v = parse_json(
      " {\"a\": [1, -2.5e3, 0.25], \"b\": {\"c\": true, \"d\": false, \"e\": null},"
      " \"s\": \"x\\\"y\\\\z\\n\\u00e9\\ud83d\\ude00\"} ");
  REQUIRE(v.kind == JsonValue::Kind::object);
  const JsonValue* a = v.find("a");
  REQUIRE(a);
  REQUIRE(a->array.size() == 3);
  CHECK(a->array[0].number == 1.0);
  CHECK(a->array[1].number == -2500.0);
  CHECK(a->array[2].number == 0.25);
  const JsonValue* b = v.find("b");
  CHECK(b->find("c")->kind == JsonValue::Kind::boolean);
  CHECK(b->find("c")->boolean);
  CHECK_FALSE(b->find("d")->boolean);
  CHECK(b->find("e")->kind == JsonValue::Kind::null);
  CHECK(v.find("s")->string == "x\"y\\z\n\xc3\xa9\xf0\x9f\x98\x80");
  CHECK(v.find("missing") == nullptr);
  CHECK(v.keys[0] == "a");  // members in file order
  CHECK(v.keys.size() == v.values.size());
  CHECK(parse_json("[]").array.empty());
  CHECK(parse_json("{}").keys.empty());
}

TEST_CASE("parse_json refuses malformed text, naming where", "[io][json]") {
  CHECK_THROWS_WITH(parse_json("{\"a\": 1,}", "f.json"),
                    Contains("f.json: malformed JSON at byte 8: expected a member name"));
  CHECK_THROWS_WITH(parse_json("[1 2]"), Contains("expected ',' or ']'"));
  CHECK_THROWS_WITH(parse_json("[1] x"), Contains("text after the value"));
  CHECK_THROWS_WITH(parse_json("\"abc"), Contains("unterminated string"));
  CHECK_THROWS_WITH(parse_json("-"), Contains("a number needs digits"));
  CHECK_THROWS_WITH(parse_json("1e999"), Contains("out of range"));
  CHECK_THROWS_WITH(parse_json("\"\\q\""), Contains("unknown escape"));
  CHECK_THROWS_WITH(parse_json("\"\\u12\""), Contains("four hex digits"));
  CHECK_THROWS_WITH(parse_json("tru"), Contains("unexpected character 't'"));
  CHECK_THROWS_WITH(parse_json(""), Contains("unexpected end of text"));
  CHECK_THROWS_WITH(parse_json(std::string(100000, '[')), Contains("nested deeper than"));
}
