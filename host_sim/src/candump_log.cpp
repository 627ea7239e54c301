#include "candump_log.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

namespace rths::sim {

CandumpLog parse_candump_log(std::string_view text, const std::string& source) {
  CandumpLog log;
  std::size_t no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++no;
    CandumpLogEntry e{hal::CandumpLine{}, no};
    const hal::CandumpParseResult r = hal::parse_candump_line(line.data(), line.size(), e.line);
    if (!r.ok())
      throw CandumpLogError(source + ":" + std::to_string(no) + ":" + std::to_string(r.column + 1) + ": " +
                            hal::describe(r.error));
    if (e.line.kind == hal::CandumpLineKind::comment) {
      if (e.line.drop_kind == hal::CandumpDropKind::log_queue) log.queue_drops += e.line.dropped;
      if (e.line.drop_kind == hal::CandumpDropKind::socket) log.socket_drops += e.line.dropped;
    }
    if (e.line.kind == hal::CandumpLineKind::frame) log.frames.push_back(e);
  }
  return log;
}

CandumpLog read_candump_log(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CandumpLogError(path + ": cannot open" + (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CandumpLogError(path + ": read error");
  return parse_candump_log(text, path);
}

}  // namespace rths::sim
