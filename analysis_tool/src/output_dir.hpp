#pragma once
// Writing a command's output files: everything is computed first, then each file is written
// atomically (temporary file + rename), so a failed run leaves no half-written file.

#include <string>
#include <utility>
#include <vector>

namespace rths::analysis {

using OutputFiles = std::vector<std::pair<std::string, std::string>>;  // name in dir, content

// Creates dir if needed and writes the files. Throws std::runtime_error naming the path.
void write_outputs(const std::string& dir, const OutputFiles& files);

}  // namespace rths::analysis
