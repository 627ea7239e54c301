// rths-log as a user runs it: decode and summary of a log written by the project's own formatter,
// and the error for a malformed line (file, line and column; exit 2; no output file left).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "paths.hpp"
#include "rths/hal/candump_format.hpp"
#include "rths/protocol/messages.hpp"

#include "command_runner.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;

namespace {

using Result = rths::test::CommandResult;

Result rths_log(const std::string& args) { return rths::test::run_command(rths::test::kLogExe, args); }

// 40 ticks of command (T) and feedback (R) frames, every 5th feedback with a bad CRC, frame 20's
// feedback missing; written with the formatter the log writer uses.
std::string write_log(const std::string& path) {
  std::ofstream out(path);
  protocol::Config cfg;
  for (int k = 0; k < 40; ++k) {
    protocol::Command c;
    c.counter = static_cast<std::uint8_t>(k % 16);
    c.controller_state = protocol::ControllerState::running;
    c.displacement_m[0] = 0.001 * k;
    hal::LoggedFrame f;
    f.timestamp_ns = 1700000000000000000ULL + static_cast<std::uint64_t>(k) * 488281ULL;
    f.direction = hal::Direction::tx;
    CHECK_TRUE(protocol::encode_command(c, cfg, f.frame) == protocol::EncodeResult::ok);
    char line[hal::kCandumpMaxLine + 1];
    CHECK_TRUE(hal::format_candump_line(f, "vcan0", line, sizeof line).status == hal::CandumpFormatStatus::ok);
    out << line;
    if (k == 20) continue;
    protocol::Feedback fb;
    fb.counter = static_cast<std::uint8_t>(k % 16);
    fb.force_n[0] = 10.0 * k;
    fb.displacement_m[0] = 0.001 * k;
    f.direction = hal::Direction::rx;
    f.timestamp_ns += 100000;
    CHECK_TRUE(protocol::encode_feedback(fb, cfg, f.frame) == protocol::EncodeResult::ok);
    if (k % 5 == 4) f.frame.data[2] ^= 1;
    CHECK_TRUE(hal::format_candump_line(f, "vcan0", line, sizeof line).status == hal::CandumpFormatStatus::ok);
    out << line;
  }
  return path;
}

}  // namespace

TEST_GROUP(LogCli) {
  rths::test::TempDir tmp{"rths_log_cli"};
  const std::string& dir = tmp.path();
  void setup() override { CHECK_TEXT(tmp.ok(), "mkdtemp failed"); }
};

TEST(LogCli, SummaryCountsFramesBadCrcAndGaps) {
  const std::string log = write_log(dir + "/run.log");
  const Result r = rths_log("summary --json '" + log + "'");
  LONGS_EQUAL(0, r.code);
  const auto j = nlohmann::json::parse(r.output);
  LONGS_EQUAL(79, j["frames"].get<int>());
  bool seen_feedback = false;
  for (const auto& s : j["streams"]) {
    if (s["message"] != "Feedback1") continue;
    seen_feedback = true;
    LONGS_EQUAL(39, s["frames"].get<int>());
    LONGS_EQUAL(8, s["results"]["bad_crc"].get<int>());  // k = 4, 9, ..., 39
    LONGS_EQUAL(31, s["results"]["ok"].get<int>());
    // Gaps among the good frames: each bad CRC is one lost frame, and so is the missing k = 20;
    // the last bad one (k = 39) has no good frame after it to show the gap: 7 + 1.
    LONGS_EQUAL(8, s["sequence"]["lost_frames"].get<int>());
  }
  CHECK_TRUE(seen_feedback);
}

TEST(LogCli, DecodeGivesTheEncodedValues) {
  const std::string log = write_log(dir + "/run.log");
  const Result r = rths_log("decode '" + log + "' --message Feedback1 --out '" + dir + "/fb.csv'");
  LONGS_EQUAL(0, r.code);
  std::ifstream in(dir + "/fb.csv");
  std::string header, row;
  std::getline(in, header);
  STRCMP_EQUAL("time_s,direction,result,Counter,LimitActive,Fault,CommandStale,Force1,Displacement1", header.c_str());
  std::getline(in, row);  // k = 0
  std::getline(in, row);  // k = 1
  STRCMP_EQUAL("1700000000.000588,R,ok,1,0,0,0,10,0.001", row.c_str());
}

TEST(LogCli, AMalformedLineNamesFileLineAndColumnAndWritesNothing) {
  const std::string log = write_log(dir + "/run.log");
  {
    std::ofstream app(log, std::ios::app);
    app << "(1700000001.000000) vcan0 100#0G\n";
  }
  const Result r = rths_log("decode '" + log + "' --out '" + dir + "/out.csv'");
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("run.log:80:") != std::string::npos, ("output: " + r.output).c_str());
  CHECK_TEXT(r.output.find("hex") != std::string::npos, r.output.c_str());
  CHECK_FALSE(std::filesystem::exists(dir + "/out.csv"));
}
