// rths-log: candump -L logs of an rths bus.
//   rths-log decode LOG [--format csv|jsonl] [--message NAME] [--out FILE] [scaling]
//       every frame decoded with the protocol (CRC and counter checked by the firmware's decoders).
//       CSV: one row per signal (time_s,interface,direction,id,message,result,signal,value), or with
//       --message one row per frame of that message and one column per signal.
//   rths-log summary LOG [--json]
//       frames per identifier and direction, rates, decode failures, sequence gaps per stream, the
//       log's own drop records, worst-case bus load.
//   rths-log replay LOG --can IFACE [--direction T|R|all] [--speed X]
//       sends the frames onto a bus with their original spacing (clock_nanosleep, absolute).
// Scaling: --force-lsb-n, --displacement-lsb-m, --id-offset (as the rig was configured).
// A malformed line stops decode and summary with "LOG:LINE:COLUMN: reason" and exit code 2; no
// partial output file is left. Exit codes: 0 ok, 2 bad input, 3 output not written, 4 bus failure.

#include <CLI/CLI.hpp>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "candump_log.hpp"
#include "frame_decoder.hpp"
#include "limit_file.hpp"
#include "rths/hal/candump_format.hpp"
#include "rths/hal/linux/socketcan_port.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/protocol/sequence_tracker.hpp"
#include "rths/version.hpp"

namespace {

using namespace rths;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Entry = sim::CandumpLogEntry;

const char* direction(const hal::CandumpLine& l) {
  if (!l.has_direction) return "";
  return l.frame.direction == hal::Direction::tx ? "T" : "R";
}

std::string hex_id(std::uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", id);
  return b;
}

const char* result_name(protocol::DecodeResult r) {
  switch (r) {
    case protocol::DecodeResult::ok: return "ok";
    case protocol::DecodeResult::wrong_id: return "not_rths";
    case protocol::DecodeResult::wrong_format: return "wrong_format";
    case protocol::DecodeResult::wrong_length: return "wrong_length";
    case protocol::DecodeResult::bad_crc: return "bad_crc";
    case protocol::DecodeResult::bad_mux: return "bad_mux";
    case protocol::DecodeResult::bad_value: return "bad_value";
    case protocol::DecodeResult::bad_config: return "bad_config";
  }
  return "?";
}

std::string number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string decode_log(const std::vector<Entry>& log, const std::string& format, const std::string& only,
                       const protocol::Scaling& sc, std::uint16_t offset) {
  std::ostringstream o;
  std::vector<std::string> columns;
  if (format == "csv")
    o << (only.empty() ? "time_s,interface,direction,id,message,result,signal,value\n" : "");
  for (const Entry& e : log) {
    const hal::LoggedFrame& f = e.line.frame;
    const sim::DecodedMessage d = sim::decode_message(f.frame, sc, offset);
    if (!only.empty() && d.name != only) continue;
    char tb[32];
    std::snprintf(tb, sizeof tb, "%llu.%06llu", static_cast<unsigned long long>(f.timestamp_ns / 1000000000ULL),
                  static_cast<unsigned long long>(f.timestamp_ns % 1000000000ULL / 1000ULL));
    const std::string t = tb;
    if (format == "jsonl") {
      nlohmann::json j = {{"time_s", static_cast<double>(f.timestamp_ns) * 1e-9}, {"interface", e.line.interface_name.data()},
                          {"direction", direction(e.line)}, {"id", f.frame.id}, {"message", d.name},
                          {"result", result_name(d.result)}};
      for (const auto& [name, v] : d.signals) j["signals"][name] = v;
      o << j.dump() << "\n";
    } else if (!only.empty()) {
      if (columns.empty() && d.result == protocol::DecodeResult::ok) {
        for (const auto& s : d.signals) columns.push_back(s.first);
        o << "time_s,direction,result";
        for (const auto& c : columns) o << "," << c;
        o << "\n";
      }
      if (columns.empty()) continue;
      o << t << "," << direction(e.line) << "," << result_name(d.result);
      std::map<std::string, double> v(d.signals.begin(), d.signals.end());
      for (const auto& c : columns) o << "," << (v.count(c) ? number(v[c]) : "");
      o << "\n";
    } else {
      const std::string head = t + "," + e.line.interface_name.data() + "," + direction(e.line) + "," + hex_id(f.frame.id) + "," +
                               d.name + "," + result_name(d.result);
      if (d.signals.empty()) o << head << ",,\n";
      for (const auto& [name, v] : d.signals) o << head << "," << name << "," << number(v) << "\n";
    }
  }
  return o.str();
}

nlohmann::json summarise(const std::vector<Entry>& log, std::uint64_t queue_drops, std::uint64_t socket_drops,
                         const protocol::Scaling& sc, std::uint16_t offset) {
  struct Stream {
    std::string message;
    std::uint64_t frames = 0, lengths = 0, bits = 0;
    std::map<std::string, std::uint64_t> results;
    protocol::SequenceTracker seq;
  };
  std::map<std::pair<std::string, std::uint32_t>, Stream> streams;
  std::uint64_t t0 = 0, t1 = 0, bits = 0;
  for (const Entry& e : log) {
    const hal::LoggedFrame& f = e.line.frame;
    if (t0 == 0 || f.timestamp_ns < t0) t0 = f.timestamp_ns;
    t1 = std::max(t1, f.timestamp_ns);
    Stream& s = streams[{direction(e.line), f.frame.id}];
    const sim::DecodedMessage d = sim::decode_message(f.frame, sc, offset);
    s.message = d.name;
    ++s.frames;
    ++s.results[result_name(d.result)];
    if (d.result == protocol::DecodeResult::ok && d.counter >= 0) s.seq.update(static_cast<std::uint8_t>(d.counter));
    // Worst case, stuff bits included, IFS not (docs/protocol.md); FD frames at the classic rate
    // for their arbitration part only would be less: counted as classic 8-byte chunks, an upper bound.
    const unsigned b = f.frame.fd ? protocol::bus_load::classic_frame_bits(8) * ((f.frame.len + 7) / 8)
                                  : protocol::bus_load::classic_frame_bits(f.frame.len);
    s.bits += b;
    bits += b;
  }
  const double span = t1 > t0 ? static_cast<double>(t1 - t0) * 1e-9 : 0.0;
  nlohmann::json j;
  j["frames"] = log.size();
  j["span_s"] = span;
  j["log_queue_drops"] = queue_drops;
  j["socket_drops"] = socket_drops;
  // Each frame is on the bus once; a log with both directions of one node counts each once too.
  j["worst_case_bus_load"] = span > 0.0 ? static_cast<double>(bits) / span / protocol::bus_load::kClassicBitRate : 0.0;
  for (auto& [key, s] : streams) {
    const auto& c = s.seq.counts();
    nlohmann::json js = {{"direction", key.first}, {"id", hex_id(key.second)}, {"message", s.message}, {"frames", s.frames},
                         {"rate_hz", span > 0.0 ? static_cast<double>(s.frames) / span : 0.0}, {"results", s.results},
                         {"sequence", {{"in_order", c.in_order}, {"repeated", c.repeated}, {"lost_events", c.lost_events},
                                       {"lost_frames", c.lost_frames}}}};
    j["streams"].push_back(js);
  }
  return j;
}

int replay(const std::vector<Entry>& log, const std::string& iface, const std::string& which, double speed) {
  hal::SocketCanPort port;
  hal::SocketCanOptions opt;
  for (const Entry& e : log) opt.fd = opt.fd || e.line.frame.frame.fd;
  opt.receive_frames = false;
  if (port.open(iface.c_str(), opt) != hal::SocketCanOpenStatus::ok) {
    std::fprintf(stderr, "rths-log: %s\n", port.last_error());
    return 4;
  }
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  const double s0 = static_cast<double>(start.tv_sec) + 1e-9 * static_cast<double>(start.tv_nsec);
  std::uint64_t first = 0, sent = 0, skipped = 0, failed = 0;
  for (const Entry& e : log) {
    const hal::LoggedFrame& f = e.line.frame;
    if (which != "all" && (!e.line.has_direction || std::string(direction(e.line)) != which)) {
      ++skipped;
      continue;
    }
    if ((f.flags & (hal::kLogExtended | hal::kLogRemote | hal::kLogError)) != 0) {  // the HAL carries 11-bit data frames only
      ++skipped;
      continue;
    }
    if (first == 0) first = f.timestamp_ns;
    const double due = s0 + static_cast<double>(f.timestamp_ns - first) * 1e-9 / speed;
    timespec ts{static_cast<time_t>(due), static_cast<long>((due - std::floor(due)) * 1e9)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    hal::CanStatus st;
    int tries = 0;
    while ((st = port.send(f.frame)) == hal::CanStatus::would_block && ++tries < 1000) {
      timespec pause{0, 20000};
      nanosleep(&pause, nullptr);
    }
    if (st == hal::CanStatus::ok) {
      ++sent;
    } else {
      ++failed;
    }
  }
  std::printf("rths-log replay: %llu frames sent, %llu skipped, %llu failed\n", static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(skipped), static_cast<unsigned long long>(failed));
  return failed == 0 ? 0 : 4;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-log " + std::string(kVersion) + ": decode, summarise and replay candump -L logs of an rths bus"};
  app.require_subcommand(1);
  std::string path, format = "csv", only, out, iface, which = "T";
  double force_lsb = 0.0, disp_lsb = 0.0, speed = 1.0;
  int offset = 0;
  bool json = false;
  auto scaling = [&](CLI::App* c) {
    c->add_option("--force-lsb-n", force_lsb, "Protocol force LSB [N] (default 0.5)");
    c->add_option("--displacement-lsb-m", disp_lsb, "Protocol displacement LSB [m] (default 5e-6)");
    c->add_option("--id-offset", offset, "Rig identifier offset (0, 0x20, 0x40, 0x60)");
  };
  auto* dec = app.add_subcommand("decode", "Decode every frame with the protocol");
  dec->add_option("log", path, "candump -L log")->required();
  dec->add_option("--format", format, "csv | jsonl")->capture_default_str();
  dec->add_option("--message", only, "Only this message (DBC name), one CSV column per signal");
  dec->add_option("--out", out, "Output file (default: standard output)");
  scaling(dec);
  auto* sum = app.add_subcommand("summary", "Frames, rates, decode failures, sequence gaps, drops");
  sum->add_option("log", path, "candump -L log")->required();
  sum->add_flag("--json", json, "JSON instead of text");
  scaling(sum);
  auto* rep = app.add_subcommand("replay", "Send the logged frames onto a bus with their original spacing");
  rep->add_option("log", path, "candump -L log")->required();
  rep->add_option("--can", iface, "CAN interface")->required();
  rep->add_option("--direction", which, "T (frames the logging node sent) | R | all")->capture_default_str();
  rep->add_option("--speed", speed, "Time scale: 2 replays twice as fast")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  protocol::Scaling sc;
  if (force_lsb > 0.0) sc.force_lsb_n = force_lsb;
  if (disp_lsb > 0.0) sc.displacement_lsb_m = disp_lsb;
  if (!protocol::is_valid(sc)) throw BadInput("the scaling must be finite and > 0");
  if (!protocol::is_valid_id_offset(static_cast<std::uint16_t>(offset)) || offset < 0) throw BadInput("--id-offset must be 0, 0x20, 0x40 or 0x60");
  const sim::CandumpLog read = sim::read_candump_log(path);  // CandumpLogError: exit 2, as every bad input
  const std::vector<Entry>& log = read.frames;
  const std::uint64_t qd = read.queue_drops, sd = read.socket_drops;
  if (dec->parsed()) {
    if (format != "csv" && format != "jsonl") throw BadInput("--format must be csv or jsonl");
    const std::string text = decode_log(log, format, only, sc, static_cast<std::uint16_t>(offset));
    if (out.empty()) {
      std::cout << text;
    } else {
      try {
        analysis::write_file_atomically(out, text);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rths-log: %s\n", e.what());
        return 3;
      }
    }
    return 0;
  }
  if (sum->parsed()) {
    const nlohmann::json j = summarise(log, qd, sd, sc, static_cast<std::uint16_t>(offset));
    if (json) {
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::printf("%s: %zu frames over %.3f s, worst-case bus load %.2f %%; log queue drops %llu, socket drops %llu\n",
                path.c_str(), log.size(), j["span_s"].get<double>(), 100 * j["worst_case_bus_load"].get<double>(),
                static_cast<unsigned long long>(qd), static_cast<unsigned long long>(sd));
    for (const auto& s : j["streams"]) {
      std::string res;
      for (const auto& [k, v] : s["results"].items()) res += " " + k + "=" + std::to_string(v.get<std::uint64_t>());
      std::printf("  %-1s %s %-22s %8llu frames %9.2f Hz  lost %llu  repeated %llu %s\n", s["direction"].get<std::string>().c_str(),
                  s["id"].get<std::string>().c_str(), s["message"].get<std::string>().c_str(),
                  static_cast<unsigned long long>(s["frames"].get<std::uint64_t>()), s["rate_hz"].get<double>(),
                  static_cast<unsigned long long>(s["sequence"]["lost_frames"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(s["sequence"]["repeated"].get<std::uint64_t>()), res.c_str());
    }
    return 0;
  }
  if (!(speed > 0.0) || !std::isfinite(speed)) throw BadInput("--speed must be > 0");
  if (which != "T" && which != "R" && which != "all") throw BadInput("--direction must be T, R or all");
  return replay(log, iface, which, speed);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-log: %s\n", e.what());
    return 2;
  }
}
