#pragma once
// A comma-separated list of numbers as the command lines take them (--direction D1,D2,
// --delay-s T1,T2): every item a whole number text, none empty. Header-only.

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace rths::analysis {

// The numbers of `text`, or nothing when an item is empty or not a number.
inline std::optional<std::vector<double>> number_list(const std::string& text) {
  std::vector<double> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') return std::nullopt;
    out.push_back(v);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

}  // namespace rths::analysis
