// The protocol's frame layout (rths/protocol/layout.hpp): the multiplexed displacement schedule, the
// DBC file (firmware/protocol/rths.dbc) against the layout table, and the bus load.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "paths.hpp"
#include "protocol_samples.hpp"

using namespace rths::protocol;
using namespace rths::test;

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolLayout){};

TEST(ProtocolLayout, FieldsFitAndDoNotOverlap) {
  for (const MessageSpec& m : message_specs()) {
    CHECK_TEXT(is_valid_length(m.length, m.fd), m.name);
    CHECK_TEXT(m.fd || m.length <= kClassicMaxLen, m.name);
    std::set<int> mux_values = {-1};
    for (const SignalSpec& s : m.signals) {
      if (s.mux >= 0) mux_values.insert(s.mux);
    }
    for (int mux : mux_values) {
      std::vector<int> owner(8U * m.length, 0);
      for (const SignalSpec& s : m.signals) {
        if (s.mux >= 0 && s.mux != mux) continue;
        CHECK_TEXT(s.field.start + s.field.length <= 8U * m.length, s.name);
        for (unsigned b = s.field.start; b < s.field.start + s.field.length; ++b) {
          CHECK_TEXT(owner[b] == 0, s.name);
          owner[b] = 1;
        }
      }
    }
  }
}

TEST(ProtocolLayout, SpecIdentifiersMatchTheCodecs) {
  const auto specs = message_specs();
  auto find = [&](const char* name) -> const MessageSpec& {
    for (const MessageSpec& m : specs) {
      if (std::strcmp(m.name, name) == 0) return m;
    }
    FAIL(name);
    return specs[0];
  };
  for (std::uint8_t n = 1; n <= 3; ++n) {
    const Config cfg = config(Profile::classic, n);
    std::string c = "Command";
    c.append(std::to_string(n));
    std::string f = "Feedback";
    f.append(std::to_string(n));
    LONGS_EQUAL(command_id(cfg), find(c.c_str()).id);
    LONGS_EQUAL(command_length(cfg), find(c.c_str()).length);
    LONGS_EQUAL(feedback_id(cfg), find(f.c_str()).id);
    LONGS_EQUAL(feedback_length(cfg), find(f.c_str()).length);
  }
  LONGS_EQUAL(command_id(config(Profile::fd, 8)), find("CommandFd").id);
  LONGS_EQUAL(feedback_length(config(Profile::fd, 8)), find("FeedbackFd").length);
  // Every encoder's frame has the spec's identifier and length.
  for (const Case& c : all_cases()) {
    if (c.frame.id >= 0x120 && c.frame.id < 0x180) continue;  // offset rig
    bool found = false;
    for (const MessageSpec& m : specs) {
      if (m.id == c.frame.id) {
        found = true;
        LONGS_EQUAL(m.length, c.frame.len);
        CHECK_EQUAL(m.fd, c.frame.fd);
      }
    }
    CHECK_TEXT(found, c.name.c_str());
  }
}

TEST(ProtocolLayout, OffsetsKeepPriorityOrder) {
  // Highest per-tick ID of the last rig below the lowest status ID; statuses below heartbeats.
  CHECK(ids::kFeedbackFd + kMaxIdOffset < ids::kStatusBase + kControllerNodeId);
  CHECK(ids::kStatusBase + kMaxNodeId + kMaxIdOffset < ids::kHeartbeatBase + kControllerNodeId);
  CHECK(ids::kHeartbeatBase + kMaxNodeId + kMaxIdOffset <= kMaxStandardId);
  CHECK(ids::kFeedbackFd - ids::kCommand1 < kIdOffsetStep);
}

// ---------------------------------------------------------------------------------------------
namespace {

struct DbcSignal {
  std::string mux;  // "", "M" or "m<k>"
  unsigned start = 0;
  unsigned length = 0;
  bool little_endian = false;
  bool is_signed = false;
  double factor = 0;
  double offset = 0;
  double min = 0;
  double max = 0;
};

struct DbcMessage {
  std::string name;
  unsigned length = 0;
  bool fd = false;
  std::map<std::string, DbcSignal> signals;
};

std::map<std::uint32_t, DbcMessage> parse_dbc(const std::string& path) {
  std::ifstream in(path);
  CHECK_TEXT(in.good(), path.c_str());
  const std::regex bo(R"(^BO_ (\d+) (\w+) *: *(\d+) (\w+)\s*$)");
  const std::regex sg(
      R"(^ +SG_ (\w+) *(M|m\d+)? *: *(\d+)\|(\d+)@([01])([+-]) *\(([^,]+),([^)]+)\) *\[([^|]+)\|([^\]]+)\] *"[^"]*" +.*$)");
  const std::regex vff(R"(^BA_ "VFrameFormat" BO_ (\d+) (\d+);\s*$)");
  std::map<std::uint32_t, DbcMessage> out;
  std::uint32_t current = 0;
  bool in_message = false;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, bo)) {
      current = static_cast<std::uint32_t>(std::stoul(m[1]));
      CHECK_TEXT(out.count(current) == 0, line.c_str());
      out[current].name = m[2];
      out[current].length = static_cast<unsigned>(std::stoul(m[3]));
      in_message = true;
    } else if (line.rfind(" SG_", 0) == 0) {
      CHECK_TEXT(in_message, line.c_str());
      CHECK_TEXT(std::regex_match(line, m, sg), line.c_str());
      DbcSignal s;
      s.mux = m[2];
      s.start = static_cast<unsigned>(std::stoul(m[3]));
      s.length = static_cast<unsigned>(std::stoul(m[4]));
      s.little_endian = m[5] == "1";
      s.is_signed = m[6] == "-";
      s.factor = std::stod(m[7]);
      s.offset = std::stod(m[8]);
      s.min = std::stod(m[9]);
      s.max = std::stod(m[10]);
      CHECK_TEXT(out[current].signals.count(m[1]) == 0, line.c_str());
      out[current].signals[m[1]] = s;
    } else if (std::regex_match(line, m, vff)) {
      const auto id = static_cast<std::uint32_t>(std::stoul(m[1]));
      CHECK_TEXT(out.count(id) == 1, line.c_str());
      out[id].fd = std::stoul(m[2]) == 14;  // StandardCAN_FD
    } else if (line.empty()) {
      in_message = false;
    }
  }
  return out;
}

double expected_factor(const SignalSpec& s) {
  const Scaling defaults;
  double base = 1.0;
  if (s.quantity == Quantity::displacement) base = defaults.displacement_lsb_m;
  if (s.quantity == Quantity::force) base = defaults.force_lsb_n;
  return std::ldexp(base, s.lsb_shift);
}

}  // namespace

TEST_GROUP(ProtocolDbc){};

TEST(ProtocolDbc, MatchesTheLayoutTable) {
  const auto dbc = parse_dbc(rths::test::source_path("firmware/protocol/rths.dbc"));
  const auto specs = message_specs();
  LONGS_EQUAL(specs.size(), dbc.size());
  unsigned checked = 0;
  unsigned expected = 0;
  for (const MessageSpec& spec : specs) {
    expected += static_cast<unsigned>(spec.signals.size());
    const auto it = dbc.find(spec.id);
    CHECK_TEXT(it != dbc.end(), spec.name);
    if (it == dbc.end()) continue;
    const DbcMessage& msg = it->second;
    STRCMP_EQUAL(spec.name, msg.name.c_str());
    LONGS_EQUAL_TEXT(spec.length, msg.length, spec.name);
    CHECK_EQUAL_TEXT(spec.fd, msg.fd, spec.name);
    LONGS_EQUAL_TEXT(spec.signals.size(), msg.signals.size(), spec.name);
    for (const SignalSpec& s : spec.signals) {
      const std::string where = std::string(spec.name) + "." + s.name;
      const auto sit = msg.signals.find(s.name);
      CHECK_TEXT(sit != msg.signals.end(), where.c_str());
      if (sit == msg.signals.end()) continue;
      const DbcSignal& d = sit->second;
      LONGS_EQUAL_TEXT(s.field.start, d.start, where.c_str());
      LONGS_EQUAL_TEXT(s.field.length, d.length, where.c_str());
      CHECK_TEXT(d.little_endian, where.c_str());
      CHECK_EQUAL_TEXT(s.field.is_signed, d.is_signed, where.c_str());
      const double factor = expected_factor(s);
      DOUBLES_EQUAL_TEXT(factor, d.factor, factor * 1e-9, where.c_str());
      DOUBLES_EQUAL_TEXT(0.0, d.offset, 0.0, where.c_str());
      std::string mux;  // (built by append: GCC 12 -Wrestrict misfires on "m" + std::to_string)
      if (s.mux == -2) mux = "M";
      if (s.mux >= 0) mux.append("m").append(std::to_string(s.mux));
      STRCMP_EQUAL_TEXT(mux.c_str(), d.mux.c_str(), where.c_str());
      if (s.quantity != Quantity::raw) {
        DOUBLES_EQUAL_TEXT(field_min(s.field.length) * factor, d.min, factor * 1e-6, where.c_str());
        DOUBLES_EQUAL_TEXT(field_max(s.field.length) * factor, d.max, factor * 1e-6, where.c_str());
      }
      ++checked;
    }
  }
  LONGS_EQUAL(expected, checked);
  LONGS_EQUAL(97, checked);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolBusLoad){};

TEST(ProtocolBusLoad, WorstCaseArithmeticOfTheDoc) {
  using bus_load::classic_frame_bits;
  LONGS_EQUAL(72, classic_frame_bits(2));
  LONGS_EQUAL(92, classic_frame_bits(4));
  LONGS_EQUAL(112, classic_frame_bits(6));
  LONGS_EQUAL(132, classic_frame_bits(8));
  const unsigned ifs = bus_load::kInterframeSpaceBits;
  const double rate = timing::kTickRateHz;
  // Heartbeats: 2 nodes at 10 Hz. Status: controller (DLC 4) and node (DLC 6) at most every 50 ms.
  const double hb = 2 * (1000.0 / timing::kHeartbeatPeriodMs);
  const double st = 1000.0 / timing::kStatusMinSpacingMs;
  auto load = [&](unsigned n, unsigned extra) {
    const Config cfg = config(Profile::classic, static_cast<std::uint8_t>(n));
    const double tick_bits = classic_frame_bits(command_length(cfg)) + classic_frame_bits(feedback_length(cfg)) + 2.0 * extra;
    const double other = hb * (classic_frame_bits(2) + extra) +
                         st * (classic_frame_bits(4) + extra + classic_frame_bits(6) + extra);
    return (tick_bits * rate + other) / bus_load::kClassicBitRate;
  };
  DOUBLES_EQUAL(0.42331, load(1, 0), 1e-5);
  DOUBLES_EQUAL(0.50523, load(2, 0), 1e-5);
  DOUBLES_EQUAL(0.54619, load(3, 0), 1e-5);  // the requirement: <= 55 %, interframe space not counted
  CHECK(load(3, 0) <= 0.55);
  DOUBLES_EQUAL(0.43578, load(1, ifs), 1e-5);
  DOUBLES_EQUAL(0.51770, load(2, ifs), 1e-5);
  DOUBLES_EQUAL(0.55866, load(3, ifs), 1e-5);  // counting it: above 55 % (docs/protocol.md)
}
