#include "toml_characters.hpp"

#include <cstddef>
#include <cstdio>

namespace rths::analysis {

namespace {

// Length of the well-formed UTF-8 sequence at text[i] (2..4) and its code point, or 0.
std::size_t utf8_sequence(std::string_view text, std::size_t i, std::uint32_t& cp) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  std::size_t n = 0;
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2, cp = b0 & 0x1FU;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3, cp = b0 & 0x0FU;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4, cp = b0 & 0x07U;
  } else {
    return 0;  // a continuation byte, C0/C1 (overlong) or F5..FF
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0U) != 0x80U) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3FU);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return n;
}

std::string code_point_name(std::uint32_t cp) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
  return buf;
}

enum class Where { plain, comment, basic, literal, multi_basic, multi_literal };

}  // namespace

std::optional<TomlCharacterProblem> find_unsafe_toml_character(std::string_view text) {
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  std::uint32_t line = 1, column = 1;
  Where where = Where::plain;
  char last = '\0';  // the last character on this line outside strings and comments, other than blanks
  const auto starts = [&](std::string_view s) { return text.substr(i, s.size()) == s; };
  while (i < text.size()) {
    const char c = text[i];
    if (static_cast<unsigned char>(c) >= 0x80) {
      std::uint32_t cp = 0;
      const std::size_t n = utf8_sequence(text, i, cp);
      if (n == 0) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(c)));
        return TomlCharacterProblem{line, column, std::string("malformed UTF-8 at byte ") + hex + " (the file must be UTF-8 text)", true};
      }
      if (where != Where::comment) {
        const char* place = where == Where::plain ? "outside a string or comment (TOML allows only ASCII there)"
                                                  : "in a string (model files are ASCII outside comments)";
        return TomlCharacterProblem{line, column, "non-ASCII character " + code_point_name(cp) + " " + place};
      }
      i += n, ++column;
      continue;
    }
    std::size_t step = 1;
    switch (where) {
      case Where::plain: {
        // A quote opens a string only where TOML has a key or a value: at the start of a line or
        // after '=', '[', ',', '{' or '.'. Elsewhere (e.g. "0.0'") it is a syntax error that
        // toml++ reports, and what follows it is checked as plain text.
        const bool opens = last == '\0' || last == '=' || last == '[' || last == ',' || last == '{' || last == '.';
        if (c == '#') where = Where::comment;
        else if (opens && starts("\"\"\"")) where = Where::multi_basic, step = 3;
        else if (opens && starts("'''")) where = Where::multi_literal, step = 3;
        else if (opens && c == '"') where = Where::basic;
        else if (opens && c == '\'') where = Where::literal;
        if (c == '\n') last = '\0';
        else if (c != ' ' && c != '\t' && c != '\r') last = c;
        break;
      }
      case Where::comment:
        if (c == '\n') where = Where::plain, last = '\0';
        break;
      case Where::basic:  // an escape takes the next character; a line end ends it (toml++ reports that)
        if (c == '\\' && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) < 0x80 && text[i + 1] != '\n') step = 2;
        else if (c == '"') where = Where::plain, last = c;
        else if (c == '\n') where = Where::plain, last = '\0';
        break;
      case Where::literal:
        if (c == '\'') where = Where::plain, last = c;
        else if (c == '\n') where = Where::plain, last = '\0';
        break;
      case Where::multi_basic:
        if (c == '\\' && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) < 0x80 && text[i + 1] != '\n') step = 2;
        else if (starts("\"\"\"")) where = Where::plain, step = 3, last = '"';
        break;
      case Where::multi_literal:
        if (starts("'''")) where = Where::plain, step = 3, last = '\'';
        break;
    }
    for (std::size_t k = 0; k < step && i < text.size(); ++k, ++i) {
      if (text[i] == '\n') {
        ++line, column = 1;
      } else {
        ++column;
      }
    }
  }
  return std::nullopt;
}

}  // namespace rths::analysis
