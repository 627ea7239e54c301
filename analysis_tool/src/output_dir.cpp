#include "output_dir.hpp"

#include <filesystem>
#include <stdexcept>

#include "limit_file.hpp"

namespace rths::analysis {

void write_outputs(const std::string& dir, const OutputFiles& files) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir + ": " + ec.message());
  for (const auto& [name, content] : files) write_file_atomically(dir + "/" + name, content);
}

}  // namespace rths::analysis
