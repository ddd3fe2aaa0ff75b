// OFF reader: Object File Format meshes as ModelNet ships them, read line by line into a
// triangle Mesh, with errors that name the file and line of every malformation.
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lookaround/objects/mesh.hpp"

namespace lookaround {

/// A malformed OFF file; the message reads "<name>:<line>: <problem>".
struct OffError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// What read_off accepts. Counts above the limits are rejected before anything is read.
struct OffLimits {
  std::int64_t max_vertices = 20'000'000;
  std::int64_t max_faces = 20'000'000;
  int max_face_vertices = 1000;  ///< longest polygon
};

namespace detail {
class OffLines {
 public:
  OffLines(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  // Next line with content: comments ('#' to the end) and CR stripped, blank lines skipped.
  // Returns false at the end of the stream.
  bool next(std::string_view& out) {
    while (std::getline(in_, line_)) {
      ++number_;
      if (const auto hash = line_.find('#'); hash != std::string::npos) line_.resize(hash);
      std::string_view v(line_);
      while (!v.empty() && is_space(v.front())) v.remove_prefix(1);
      while (!v.empty() && is_space(v.back())) v.remove_suffix(1);
      if (!v.empty()) {
        out = v;
        return true;
      }
    }
    if (in_.bad()) fail("read error");
    return false;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw OffError(name_ + ":" + std::to_string(std::max(1L, number_)) + ": " + what);
  }
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  }

 private:
  std::istream& in_;
  std::string name_, line_;
  long number_ = 0;
};

// Splits a line into whitespace-separated tokens (views into the line).
inline void off_tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && OffLines::is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !OffLines::is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

inline std::string off_quote(std::string_view token) {
  // Built by append: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string q(1, '\'');
  q.append(token.substr(0, 40));
  q.append(token.size() > 40 ? "...'" : "'");
  return q;
}

inline std::int64_t off_integer(const OffLines& lines, std::string_view token, const char* what) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec == std::errc::result_out_of_range)
    lines.fail(std::string(what) + " " + off_quote(token) + " is out of range");
  if (ec != std::errc() || end != token.data() + token.size())
    lines.fail(std::string("expected an integer ") + what + ", got " + off_quote(token));
  return value;
}

inline float off_coordinate(const OffLines& lines, std::string_view token) {
  // from_chars: locale-independent, no allocation; it rejects a leading '+', which we allow.
  std::string_view digits = token;
  if (digits.size() > 1 && digits.front() == '+') digits.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range)
    lines.fail("vertex coordinate " + off_quote(token) + " is not finite");
  if (ec != std::errc() || end != digits.data() + digits.size())
    lines.fail("expected a vertex coordinate, got " + off_quote(token));
  const float f = static_cast<float>(value);
  if (!std::isfinite(f)) lines.fail("vertex coordinate " + off_quote(token) + " is not finite");
  return f;
}
}  // namespace detail

/// Reads an OFF mesh. Accepts the headers OFF, COFF and NOFF (and the combinations CNOFF,
/// NCOFF), with the counts "vertices faces [edges]" on the header line — also glued to it as some
/// ModelNet files have it ("OFF490 518 0") — or on the next line; '#' comments, blank lines
/// and CRLF line ends anywhere. One vertex per line (x y z, then normals or colours, ignored);
/// one face per line (k i_1 .. i_k, then a colour, ignored); polygons are fan-triangulated.
/// Nothing is allocated from a count before the lines it announces have been read.
inline Mesh read_off(std::istream& in, const std::string& name = "<off>",
                     const OffLimits& limits = {}) {
  detail::OffLines lines(in, name);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.next(line)) lines.fail("empty file, expected an OFF header");

  // Header keyword: letters, optionally followed by the counts on the same line.
  std::size_t letters = 0;
  while (letters < line.size() && std::isalpha(static_cast<unsigned char>(line[letters])))
    ++letters;
  const std::string_view keyword = line.substr(0, letters);
  if (keyword != "OFF" && keyword != "COFF" && keyword != "NOFF" && keyword != "CNOFF" &&
      keyword != "NCOFF")
    lines.fail("bad header " +
               detail::off_quote(line.substr(0, std::max<std::size_t>(letters, 1))) +
               ", expected OFF, COFF or NOFF");
  detail::off_tokens(line.substr(letters), tok);
  if (tok.empty()) {
    if (!lines.next(line)) lines.fail("file ends before the vertex and face counts");
    detail::off_tokens(line, tok);
  }
  if (tok.size() < 2 || tok.size() > 3)
    lines.fail("expected the counts 'vertices faces [edges]', got " + std::to_string(tok.size()) +
               " values");
  const std::int64_t nv = detail::off_integer(lines, tok[0], "vertex count");
  const std::int64_t nf = detail::off_integer(lines, tok[1], "face count");
  if (tok.size() == 3) detail::off_integer(lines, tok[2], "edge count");
  if (nv < 0) lines.fail("negative vertex count " + std::to_string(nv));
  if (nf < 0) lines.fail("negative face count " + std::to_string(nf));
  if (nv > limits.max_vertices)
    lines.fail("vertex count " + std::to_string(nv) + " exceeds the limit of " +
               std::to_string(limits.max_vertices));
  if (nf > limits.max_faces)
    lines.fail("face count " + std::to_string(nf) + " exceeds the limit of " +
               std::to_string(limits.max_faces));
  if (nv < 3 || nf < 1)
    lines.fail("a mesh needs at least 3 vertices and 1 face, the header says " +
               std::to_string(nv) + " and " + std::to_string(nf));

  Mesh mesh;
  for (std::int64_t k = 0; k < nv; ++k) {
    if (!lines.next(line))
      lines.fail("file ends after " + std::to_string(k) + " of " + std::to_string(nv) +
                 " vertices");
    detail::off_tokens(line, tok);
    if (tok.size() < 3)
      lines.fail("vertex " + std::to_string(k) + " has " + std::to_string(tok.size()) +
                 " values, expected x y z");
    mesh.vertices.emplace_back(detail::off_coordinate(lines, tok[0]),
                               detail::off_coordinate(lines, tok[1]),
                               detail::off_coordinate(lines, tok[2]));
  }
  std::vector<int> poly;
  for (std::int64_t k = 0; k < nf; ++k) {
    if (!lines.next(line))
      lines.fail("file ends after " + std::to_string(k) + " of " + std::to_string(nf) + " faces");
    detail::off_tokens(line, tok);
    const std::int64_t n = detail::off_integer(lines, tok[0], "face size");
    if (n < 3 || n > limits.max_face_vertices)
      lines.fail("face " + std::to_string(k) + " has " + std::to_string(n) +
                 " vertices, expected 3 to " + std::to_string(limits.max_face_vertices));
    if (static_cast<std::int64_t>(tok.size()) - 1 < n)
      lines.fail("face " + std::to_string(k) + " lists " + std::to_string(tok.size() - 1) +
                 " of its " + std::to_string(n) + " vertex indices");
    poly.clear();
    for (std::int64_t j = 1; j <= n; ++j) {
      const std::int64_t i =
          detail::off_integer(lines, tok[static_cast<std::size_t>(j)], "vertex index");
      if (i < 0 || i >= nv)
        lines.fail("face " + std::to_string(k) + " uses vertex " + std::to_string(i) +
                   ", out of range [0, " + std::to_string(nv) + ")");
      poly.push_back(static_cast<int>(i));
    }
    // Fan triangulation; triangles that repeat a vertex have no area and are dropped.
    for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
      const std::array<int, 3> t{poly[0], poly[j], poly[j + 1]};
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) mesh.triangles.push_back(t);
    }
  }
  if (mesh.triangles.empty()) lines.fail("every face is degenerate");
  return mesh;
}

/// Reads an OFF file from disk (errors name the path).
inline Mesh load_off(const std::filesystem::path& path, const OffLimits& limits = {}) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OffError(path.string() + ": cannot open");
  return read_off(in, path.string(), limits);
}

/// Reads an OFF mesh held in a string (tests, embedded data).
inline Mesh parse_off(const std::string& text, const std::string& name = "<off>",
                      const OffLimits& limits = {}) {
  std::istringstream in(text);
  return read_off(in, name, limits);
}

}  // namespace lookaround
