// The library's version: version() and its numbers. Checked in rather than generated, so that
// include/ works as it is without CMake; CMakeLists.txt refuses to configure when these numbers
// are not project(... VERSION), and tests/experiment checks version() against it.
#pragma once

namespace lookaround {

inline constexpr int version_major = 0;  ///< incompatible changes (once past 1.0)
inline constexpr int version_minor = 2;  ///< each release of user-visible changes
inline constexpr int version_patch = 0;  ///< fixes only

/// "major.minor.patch", e.g. "0.2.0" (CHANGELOG.md says what each one changed).
constexpr const char* version() {
  return "0.2.0";
}

}  // namespace lookaround
