#include "value_range.hpp"

#include <charconv>
#include <cmath>

namespace rths::analysis {
namespace {

// Shortest text that reads back to the same double: "1e-06", "nan", "-1".
std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

bool in_range(double value, const ValueRange& r) {
  if (!std::isfinite(value)) return false;
  const bool above_lo = r.lo_open ? value > r.lo : value >= r.lo;
  return above_lo && value <= r.hi;
}

std::string describe(const ValueRange& r) {
  // Appended piece by piece: g++ 12 -O3 sees a false overlap (-Wrestrict) in "(" + std::string.
  std::string s(r.lo_open ? "(" : "[");
  s += number_text(r.lo);
  s += ", ";
  s += number_text(r.hi);
  s += ']';
  if (*r.unit != '\0') {
    s += ' ';
    s += r.unit;
  }
  return s;
}

std::string range_error(std::string_view name, double value, const ValueRange& r) {
  if (in_range(value, r)) return {};
  return std::string(name) + " must be in " + describe(r) + " (got " + number_text(value) + ")";
}

double require_in_range(std::string_view name, double value, const ValueRange& r) {
  if (std::string e = range_error(name, value, r); !e.empty()) throw ValueRangeError(e);
  return value;
}

}  // namespace rths::analysis
