#include <catch2/catch.hpp>
#include <lookaround/objects/off_reader.hpp>

using namespace lookaround;

namespace {
// A unit cube [0,1]^3 as six quads: 8 vertices, 12 triangles once triangulated.
const char* cube_body =
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";

void check_cube(const Mesh& m) {
  CHECK(m.vertex_count() == 8);
  CHECK(m.triangle_count() == 12);
  CHECK(m.vertices[6].isApprox(Eigen::Vector3f(1, 1, 1)));
  // Fan triangulation of the first quad 0 3 2 1: (0 3 2), (0 2 1).
  CHECK(m.triangles[0] == std::array<int, 3>{0, 3, 2});
  CHECK(m.triangles[1] == std::array<int, 3>{0, 2, 1});
}

std::string error_of(const std::string& text) {
  try {
    parse_off(text, "bad.off");
  } catch (const OffError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("OFF header forms", "[off]") {
  SECTION("counts on the next line") {
    check_cube(parse_off(std::string("OFF\n8 6 12\n") + cube_body));
  }
  SECTION("counts on the header line") {
    check_cube(parse_off(std::string("OFF 8 6 0\n") + cube_body));
  }
  SECTION("counts glued to the keyword, as in some ModelNet files") {
    check_cube(parse_off(std::string("OFF8 6 0\n") + cube_body));
  }
  SECTION("two counts only") {
    check_cube(parse_off(std::string("OFF\n8 6\n") + cube_body));
  }
  SECTION("COFF: vertex and face colours are ignored") {
    const Mesh m = parse_off(
        "COFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 9 9 9 9\n"
        "3 0 1 2 0.5 0.5 0.5 1\n3 0 2 3 255 0 0\n");
    CHECK(m.vertex_count() == 4);
    CHECK(m.triangle_count() == 2);
    CHECK(m.vertices[1].isApprox(Eigen::Vector3f(1, 0, 0)));
    CHECK(m.triangles[1] == std::array<int, 3>{0, 2, 3});
  }
  SECTION("NOFF: normals are ignored") {
    const Mesh m = parse_off("NOFF\n3 1 0\n0 0 0 0 0 1\n2 0 0 0 0 1\n0 3 0 0 0 1\n3 0 1 2\n");
    CHECK(m.vertices[2].isApprox(Eigen::Vector3f(0, 3, 0)));
    CHECK(m.triangle_count() == 1);
  }
}

TEST_CASE("OFF comments, blank lines, CRLF, polygons", "[off]") {
  SECTION("comments and blank lines anywhere") {
    check_cube(parse_off("# a cube\n\nOFF # header\n# counts follow\n8 6 0\n\n" +
                         std::string(cube_body).replace(6, 0, "# comment line\n\n")));
  }
  SECTION("CRLF line ends") {
    std::string text = std::string("OFF\n8 6 0\n") + cube_body, crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    check_cube(parse_off(crlf));
  }
  SECTION("a pentagon becomes three triangles; exponents and signs parse") {
    const Mesh m = parse_off(
        "OFF\n5 1 0\n1e0 0 0\n+0.3 0.95 0\n-0.8 .59 0\n-0.8 -0.59 0\n"
        "0.31 -9.5E-1 0\n5 0 1 2 3 4\n");
    CHECK(m.triangle_count() == 3);
    CHECK(m.triangles[2] == std::array<int, 3>{0, 3, 4});
    CHECK(m.vertices[1].x() == Approx(0.3f));
    CHECK(m.vertices[4].y() == Approx(-0.95f));
  }
  SECTION("a face repeating a vertex loses only its empty triangles") {
    const Mesh m = parse_off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 0 1 1 2 3\n");
    CHECK(m.triangle_count() == 2);
  }
}

TEST_CASE("OFF malformations are errors naming the line", "[off]") {
  const std::string ok_vertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  CHECK(error_of("") == "bad.off:1: empty file, expected an OFF header");
  CHECK(error_of("PLY\n4 1 0\n") == "bad.off:1: bad header 'PLY', expected OFF, COFF or NOFF");
  CHECK(error_of("4 1 0\n") == "bad.off:1: bad header '4', expected OFF, COFF or NOFF");
  CHECK(error_of("OFF\n") == "bad.off:1: file ends before the vertex and face counts");
  CHECK(error_of("OFF\n4\n") ==
        "bad.off:2: expected the counts 'vertices faces [edges]', got 1 values");
  CHECK(error_of("OFF\n-4 1 0\n") == "bad.off:2: negative vertex count -4");
  CHECK(error_of("OFF\n4 -1 0\n") == "bad.off:2: negative face count -1");
  CHECK(error_of("OFF\n90000000000 1 0\n") ==
        "bad.off:2: vertex count 90000000000 exceeds the limit of 20000000");
  CHECK(error_of("OFF\n4 9000000000000 0\n") ==
        "bad.off:2: face count 9000000000000 exceeds the limit of 20000000");
  CHECK(error_of("OFF\n99999999999999999999999 1 0\n") ==
        "bad.off:2: vertex count '99999999999999999999999' is out of range");
  CHECK(error_of("OFF\nfour 1 0\n") == "bad.off:2: expected an integer vertex count, got 'four'");
  CHECK(error_of("OFF\n4 1.5 0\n") == "bad.off:2: expected an integer face count, got '1.5'");
  CHECK(error_of("OFF\n2 1 0\n") ==
        "bad.off:2: a mesh needs at least 3 vertices and 1 face, the header says 2 and 1");
  // Truncated lists: the count promised more than the file holds.
  CHECK(error_of("OFF\n4 1 0\n0 0 0\n1 0 0\n") == "bad.off:4: file ends after 2 of 4 vertices");
  CHECK(error_of("OFF\n4 2 0\n" + ok_vertices + "3 0 1 2\n") ==
        "bad.off:7: file ends after 1 of 2 faces");
  CHECK(error_of("OFF\n4 1 0\n0 0\n") == "bad.off:3: vertex 0 has 2 values, expected x y z");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "4 0 1 2\n") ==
        "bad.off:7: face 0 lists 3 of its 4 vertex indices");
  // Non-numbers and non-finite values.
  CHECK(error_of("OFF\n4 1 0\n0 0 0\n1 abc 0\n") ==
        "bad.off:4: expected a vertex coordinate, got 'abc'");
  CHECK(error_of("OFF\n4 1 0\n0 0 0\n1 0 nan\n") ==
        "bad.off:4: vertex coordinate 'nan' is not finite");
  CHECK(error_of("OFF\n4 1 0\n0 0 0\n1 0 1e999\n") ==
        "bad.off:4: vertex coordinate '1e999' is not finite");
  CHECK(error_of("OFF\n4 1 0\n0 0 0\n1 0 1e300\n") ==
        "bad.off:4: vertex coordinate '1e300' is not finite");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "3 0 x 2\n") ==
        "bad.off:7: expected an integer vertex index, got 'x'");
  // Indices and face sizes out of range.
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "3 0 1 4\n") ==
        "bad.off:7: face 0 uses vertex 4, out of range [0, 4)");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "3 -1 1 2\n") ==
        "bad.off:7: face 0 uses vertex -1, out of range [0, 4)");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "2 0 1\n") ==
        "bad.off:7: face 0 has 2 vertices, expected 3 to 1000");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "99999 0 1 2\n") ==
        "bad.off:7: face 0 has 99999 vertices, expected 3 to 1000");
  CHECK(error_of("OFF\n4 1 0\n" + ok_vertices + "3 1 1 1\n") ==
        "bad.off:7: every face is degenerate");
}

TEST_CASE("load_off names the path, a huge count in a short file fails fast", "[off]") {
  CHECK_THROWS_WITH(load_off("/nonexistent/x.off"), "/nonexistent/x.off: cannot open");
  // 19 million promised vertices, three present: an error at the end of the data, not an
  // allocation of 19 million vertices up front.
  CHECK(error_of("OFF\n19000000 1 0\n0 0 0\n1 0 0\n0 1 0\n") ==
        "bad.off:5: file ends after 3 of 19000000 vertices");
}

TEST_CASE("normalize_to_unit_sphere centres and scales", "[off][mesh]") {
  Mesh m = parse_off(std::string("OFF\n8 6 0\n") + cube_body);
  m.vertices.emplace_back(100, 100, 100);  // unused by any face: ignored
  normalize_to_unit_sphere(m);
  // The cube [0,1]^3 has centre (0.5, 0.5, 0.5) and half-diagonal sqrt(3)/2.
  CHECK(m.vertices[0].isApprox(Eigen::Vector3f::Constant(-1.0f / std::sqrt(3.0f))));
  CHECK(m.vertices[6].norm() == Approx(1.0f));
  Mesh point;
  point.vertices.assign(3, Eigen::Vector3f(1, 2, 3));
  point.triangles.push_back({0, 1, 2});
  CHECK_THROWS_WITH(normalize_to_unit_sphere(point), Catch::Contains("no extent"));
  Mesh empty;
  CHECK_THROWS_WITH(normalize_to_unit_sphere(empty), Catch::Contains("no faces"));
}
