// The candump -L log reader (host_sim/src/candump_log.hpp over hal/candump_format.hpp) on
// arbitrary text. A bad log may only ever raise CandumpLogError naming the file, line and column.
// Every frame it reads must be a valid frame that the formatter writes back as a line which reads
// back to the same frame: what rths-log decodes is what the log said. An accepted log has only
// frames, blank lines and comments ('#' first, or candump's DROPCOUNT): no line is skipped as junk.
// Read in time order (replay), it is accepted exactly when no frame is earlier than the one before.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "candump_log.hpp"
#include "fuzz_check.hpp"
#include "rths/hal/candump_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rths::sim::CandumpLog log;
  try {
    log = rths::sim::parse_candump_log(text, "fuzz.log");
  } catch (const rths::sim::CandumpLogError& e) {
    RTHS_FUZZ_CHECK(std::string_view(e.what()).substr(0, 9) == "fuzz.log:");
    return 0;
  }
  std::size_t frame_lines = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view l = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!l.empty() && l.front() == '(') {
      ++frame_lines;
    } else {
      RTHS_FUZZ_CHECK(l.find_first_not_of(" \t\r") == std::string_view::npos || l.front() == '#' ||
                      l.substr(0, 19) == "DROPCOUNT: dropped ");
    }
  }
  RTHS_FUZZ_CHECK(frame_lines == log.frames.size());
  bool in_order = true;
  for (std::size_t k = 1; k < log.frames.size(); ++k)
    in_order = in_order && log.frames[k].line.frame.timestamp_ns >= log.frames[k - 1].line.frame.timestamp_ns;
  try {
    const rths::sim::CandumpLog ordered = rths::sim::parse_candump_log(text, "fuzz.log", rths::sim::CandumpOrder::monotonic);
    RTHS_FUZZ_CHECK(in_order && ordered.frames.size() == log.frames.size());
  } catch (const rths::sim::CandumpLogError& e) {
    RTHS_FUZZ_CHECK(!in_order && std::string_view(e.what()).find("earlier than") != std::string_view::npos);
  }
  for (const rths::sim::CandumpLogEntry& e : log.frames) {
    const rths::hal::LoggedFrame& f = e.line.frame;
    RTHS_FUZZ_CHECK(rths::hal::is_valid(f));
    char line[rths::hal::kCandumpMaxLine + 1];
    const rths::hal::CandumpFormatResult w =
        rths::hal::format_candump_line(f, e.line.interface_name.data(), line, sizeof line);
    RTHS_FUZZ_CHECK(w.status == rths::hal::CandumpFormatStatus::ok);
    rths::hal::CandumpLine back;
    const rths::hal::CandumpParseResult r = rths::hal::parse_candump_line(line, w.length, back);
    RTHS_FUZZ_CHECK(r.ok());
    RTHS_FUZZ_CHECK(back.kind == rths::hal::CandumpLineKind::frame);
    RTHS_FUZZ_CHECK(back.frame.frame.id == f.frame.id && back.frame.frame.len == f.frame.len &&
                    back.frame.frame.fd == f.frame.fd);
    RTHS_FUZZ_CHECK(back.frame.flags == f.flags && back.frame.direction == f.direction);
    if ((f.flags & rths::hal::kLogRemote) == 0)  // a remote frame carries a length, no data
      RTHS_FUZZ_CHECK(std::memcmp(back.frame.frame.data.data(), f.frame.data.data(), f.frame.len) == 0);
    RTHS_FUZZ_CHECK(back.frame.timestamp_ns == f.timestamp_ns / 1000U * 1000U);  // rths writes microseconds
    RTHS_FUZZ_CHECK(std::strcmp(back.interface_name.data(), e.line.interface_name.data()) == 0);
  }
  return 0;
}
