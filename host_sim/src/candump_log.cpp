#include "candump_log.hpp"

#include <cinttypes>
#include <cstdio>

#include "input_file.hpp"

namespace rths::sim {

namespace {

std::string seconds(std::uint64_t ns) {
  char b[48];
  if (ns % 1000 == 0)
    std::snprintf(b, sizeof b, "%" PRIu64 ".%06" PRIu64, ns / 1000000000u, ns % 1000000000u / 1000u);
  else
    std::snprintf(b, sizeof b, "%" PRIu64 ".%09" PRIu64, ns / 1000000000u, ns % 1000000000u);
  return b;
}

}  // namespace

void CandumpLogParser::fail(std::size_t line_no, std::size_t column, const std::string& reason) const {
  throw CandumpLogError(source_ + ":" + std::to_string(line_no) + ":" + std::to_string(column) + ": " + reason);
}

bool CandumpLogParser::parse(std::string_view text, std::size_t line_no, CandumpLogEntry& out) {
  out.line_no = line_no;
  const hal::CandumpParseResult r = hal::parse_candump_line(text.data(), text.size(), out.line);
  if (!r.ok()) fail(line_no, r.column + 1, hal::describe(r.error));
  switch (out.line.kind) {
    case hal::CandumpLineKind::blank: return false;
    case hal::CandumpLineKind::comment: {
      // The HAL parser follows canplayer, for which every line not starting with '(' is a comment.
      if (out.line.drop_kind == hal::CandumpDropKind::log_queue) totals_.queue_drops += out.line.dropped;
      if (out.line.drop_kind == hal::CandumpDropKind::socket) totals_.socket_drops += out.line.dropped;
      if (text.front() == '#' || out.line.drop_kind == hal::CandumpDropKind::socket) return false;
      const std::size_t first = text.find_first_not_of(" \t");
      if (text[first] == '(') fail(line_no, 1, "a frame line must start with '(' in column 1, not after spaces");
      fail(line_no, 1, "not a frame line, a comment (first character '#') or candump's DROPCOUNT line");
    }
    case hal::CandumpLineKind::frame: break;
  }
  const std::uint64_t t = out.line.frame.timestamp_ns;
  if (order_ == CandumpOrder::monotonic && last_line_ != 0 && t < last_ns_)
    fail(line_no, 2, "timestamp " + seconds(t) + " s is earlier than " + seconds(last_ns_) + " s on line " +
                         std::to_string(last_line_) + ": frames must be in time order to be replayed");
  last_ns_ = t;
  last_line_ = line_no;
  ++totals_.frames;
  return true;
}

CandumpLog parse_candump_log(std::string_view text, const std::string& source, CandumpOrder order) {
  CandumpLog log;
  CandumpLogParser parser(source, order);
  std::size_t no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    CandumpLogEntry e{hal::CandumpLine{}, ++no};
    if (parser.parse(line, no, e)) log.frames.push_back(e);
  }
  static_cast<CandumpLogTotals&>(log) = parser.totals();
  return log;
}

CandumpLogTotals scan_candump_log(const std::string& path, CandumpOrder order,
                                  const std::function<void(const CandumpLogEntry&)>& on_frame) {
  CandumpLogParser parser(path, order);
  try {
    // One character more than the parser takes, so that it reports the line as too long.
    analysis::LineReader in(path, "log", hal::kCandumpMaxParsedLine);
    std::string_view line;
    bool too_long = false;
    CandumpLogEntry e{hal::CandumpLine{}, 0};
    while (in.next(line, too_long)) {
      if (parser.parse(line, static_cast<std::size_t>(in.line_number()), e)) on_frame(e);
    }
  } catch (const analysis::InputFileError& err) {
    throw CandumpLogError(path + ": " + err.what());
  }
  return parser.totals();
}

}  // namespace rths::sim
