#pragma once
// A character check that runs before toml++ sees a model file.
//
// Debian 12's toml++ 3.3.0 reaches __builtin_unreachable (undefined behaviour: in a release build
// anything may follow) for many non-ASCII characters where it looks for whitespace: at the start
// of the document or of a line, after a key, after a line-ending backslash in a multi-line string,
// and for malformed UTF-8 (upstream issues 190 and 295; found here by fuzz_model_toml). Outside
// strings and comments TOML allows only ASCII anyway, and a model needs no more in its strings
// (names and a description), so the check refuses, with a clear message:
//   - malformed UTF-8 anywhere (overlong forms, surrogates, > U+10FFFF, cut sequences);
//   - a non-ASCII character anywhere but in a comment.
// Comments may hold any UTF-8 text (units, Greek letters, names).
// A UTF-8 byte-order mark at the very start is accepted.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace rths::analysis {

struct TomlCharacterProblem {
  std::uint32_t line = 0;    // 1-based
  std::uint32_t column = 0;  // 1-based, in characters (code points)
  std::string message;
  bool malformed = false;  // the line holds malformed UTF-8: do not echo it
};

// The first character the model reader refuses, or nothing. Cost: one pass over the text.
std::optional<TomlCharacterProblem> find_unsafe_toml_character(std::string_view text);

}  // namespace rths::analysis
