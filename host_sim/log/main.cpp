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
//   rths-log dbc [LOG] [--out FILE] [scaling]
//       the DBC of the protocol (firmware/protocol/rths.dbc) with the factors and identifiers of the
//       log's rig, for DBC tools (SavvyCAN, cantools, canmatrix, python-can's decoders).
//   rths-log evaluate RUN --model MODEL [--limit FILE] [loop options] [--out DIR] [--json]
//       how good a test was (run_evaluation.hpp), from rths-sim's history.csv or from the
//       controller's log, replayed through the controller (log_replay.hpp); --out: the report.
// Scaling: a log's sidecar LOG.json (candump_sidecar.hpp), written by rths-controller,
// rths-actuator and rths-sim with the log, names the rig's profile, identifier offset and LSBs, and
// every command decodes with them. --force-lsb-n, --displacement-lsb-m and --id-offset are for logs
// without one (candump's own, older rths logs); given with a sidecar, they must agree with it (exit
// 2 otherwise). Without either, the defaults are used and a warning says so.
// The log is streamed (sim::scan_candump_log), so memory does not grow with its length. A line
// that is not a frame, a blank line or a comment ('#' first, or candump's DROPCOUNT) stops every
// command with "LOG:LINE:COLUMN: reason" and exit code 2 before anything is written or sent;
// replay also refuses timestamps that go backwards. Exit codes: 0 ok, 2 bad input, 3 output not
// written, 4 bus failure.

#include <CLI/CLI.hpp>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <tuple>

#include "candump_log.hpp"
#include "history_file.hpp"
#include "model_options.hpp"
#include "run_evaluation.hpp"
#include "run_report.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "candump_sidecar.hpp"
#include "dbc_writer.hpp"
#include "frame_decoder.hpp"
#include "limit_file.hpp"
#include "log_replay.hpp"
#include "controller_options.hpp"
#include "model_file.hpp"
#include "rths/hal/candump_format.hpp"
#include "rths/hal/linux/socketcan_port.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/protocol/sequence_tracker.hpp"
#include "rths/version.hpp"
#include "value_range.hpp"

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

// As the log writes it: 8 digits for a 29-bit identifier or an error class, so that 0x100 and
// 0x00000100 stay two identifiers.
std::string hex_id(const hal::LoggedFrame& f) {
  char b[16];
  std::snprintf(b, sizeof b, (f.flags & (hal::kLogExtended | hal::kLogError)) ? "0x%08X" : "0x%03X", f.frame.id);
  return b;
}

std::string number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Where decode's text goes: standard output, or a temporary file renamed over --out at the end.
class Output {
 public:
  explicit Output(const std::string& path) {
    if (!path.empty()) file_.emplace(path);
  }
  void put(std::string_view text) {
    if (file_) {
      file_->append(text);
    } else if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size()) {
      throw std::runtime_error(std::string("cannot write to standard output: ") + std::strerror(errno));
    }
  }
  void finish() {
    if (file_) {
      file_->commit();
    } else if (std::fflush(stdout) != 0) {
      throw std::runtime_error(std::string("cannot write to standard output: ") + std::strerror(errno));
    }
  }

 private:
  std::optional<analysis::FileReplacement> file_;
};

// The union of the signals of every frame of one message, in the decoder's order: a Feedback
// carries its displacement in some frames only, so the first good frame alone would not do.
void merge_columns(std::vector<std::string>& columns, const sim::DecodedMessage& d) {
  std::size_t at = 0;
  for (const auto& s : d.signals) {
    auto it = std::find(columns.begin(), columns.end(), s.first);
    if (it == columns.end()) it = columns.insert(columns.begin() + static_cast<std::ptrdiff_t>(at), s.first);
    at = static_cast<std::size_t>(it - columns.begin()) + 1;
  }
}

// The rig's settings a log is decoded with, and where they came from.
struct Decoding {
  protocol::Config config{};
  std::optional<sim::CandumpSidecar> sidecar;
  const char* source = "defaults";  // "sidecar", "options" or "defaults"
};

struct ScalingOptions {
  std::optional<double> force_lsb, disp_lsb;  // given or not: a given value is never the default
  std::optional<long> offset;
  bool any() const { return force_lsb || disp_lsb || offset; }
};

bool same_value(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

// The options checked, then the log's sidecar if it has one: a given option that disagrees with it
// is refused by name, since it would decode every value with the wrong LSB behind a good CRC.
Decoding decoding_for(const std::string& path, const ScalingOptions& o, bool warn) {
  Decoding d;
  if (o.force_lsb) d.config.scaling.force_lsb_n = analysis::require_in_range("--force-lsb-n", *o.force_lsb, analysis::kForceLsbRange);
  if (o.disp_lsb)
    d.config.scaling.displacement_lsb_m = analysis::require_in_range("--displacement-lsb-m", *o.disp_lsb, analysis::kDisplacementLsbRange);
  // Checked before the cast: 65536 would wrap to a valid 0.
  if (o.offset && (*o.offset < 0 || *o.offset > 0x7FF || !protocol::is_valid_id_offset(static_cast<std::uint16_t>(*o.offset))))
    throw BadInput("--id-offset must be 0, 0x20, 0x40 or 0x60 (got " + std::to_string(*o.offset) + ")");
  if (o.offset) d.config.id_offset = static_cast<std::uint16_t>(*o.offset);
  if (path.empty()) {
    d.source = o.any() ? "options" : "defaults";
    return d;
  }
  d.sidecar = sim::read_candump_sidecar(path);  // CandumpLogError: exit 2
  const std::string side = sim::candump_sidecar_path(path);
  if (!d.sidecar) {
    d.source = o.any() ? "options" : "defaults";
    if (warn && !o.any())
      std::fprintf(stderr,
                   "rths-log: warning: %s has no sidecar %s: decoding with the defaults (%s); if the rig was configured "
                   "otherwise, give --force-lsb-n, --displacement-lsb-m and --id-offset as it was\n",
                   path.c_str(), side.c_str(), sim::describe_protocol(d.config).c_str());
    return d;
  }
  const protocol::Config& c = d.sidecar->protocol;
  auto disagree = [&](const char* option, const std::string& given, const std::string& logged) {
    throw BadInput(std::string(option) + " " + given + " disagrees with " + side + ", which says the rig used " + logged +
                   ": drop the option to decode with the log's own settings");
  };
  if (o.force_lsb && !same_value(*o.force_lsb, c.scaling.force_lsb_n))
    disagree("--force-lsb-n", number(*o.force_lsb), number(c.scaling.force_lsb_n) + " N");
  if (o.disp_lsb && !same_value(*o.disp_lsb, c.scaling.displacement_lsb_m))
    disagree("--displacement-lsb-m", number(*o.disp_lsb), number(c.scaling.displacement_lsb_m) + " m");
  if (o.offset && static_cast<std::uint16_t>(*o.offset) != c.id_offset)
    disagree("--id-offset", std::to_string(*o.offset), "identifier offset " + std::to_string(c.id_offset));
  d.config = c;
  d.source = "sidecar";
  if (warn && !d.sidecar->complete)
    std::fprintf(stderr,
                 "rths-log: warning: %s says the log was never closed (its program stopped before the end): the log "
                 "is good up to its last line, but its drop counts are not known\n",
                 side.c_str());
  return d;
}

// Two passes over the log: the first checks every line (and finds --message's columns), so that a
// bad log writes nothing, not even to standard output; the second writes a row per frame.
int decode_log(const std::string& path, const std::string& format, const std::string& only, const protocol::Scaling& sc,
               std::uint16_t offset, const std::string& out_path) {
  std::vector<std::string> columns;
  sim::scan_candump_log(path, sim::CandumpOrder::any, [&](const Entry& e) {
    if (only.empty()) return;
    const sim::DecodedMessage d = sim::decode_logged_frame(e.line.frame, sc, offset);
    if (d.name == only) merge_columns(columns, d);
  });
  std::optional<Output> out;
  try {
    out.emplace(out_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-log: %s\n", e.what());
    return 3;
  }
  try {
    if (format == "csv") {
      if (only.empty()) {
        out->put("time_s,interface,direction,id,message,result,signal,value\n");
      } else {
        std::string head = "time_s,direction,result";
        for (const auto& c : columns) head += "," + c;
        out->put(head + "\n");
      }
    }
    std::string row;
    std::vector<const double*> values(columns.size());
    sim::scan_candump_log(path, sim::CandumpOrder::any, [&](const Entry& e) {
      const hal::LoggedFrame& f = e.line.frame;
      const sim::DecodedMessage d = sim::decode_logged_frame(f, sc, offset);
      if (!only.empty() && d.name != only) return;
      char tb[32];
      std::snprintf(tb, sizeof tb, "%llu.%06llu", static_cast<unsigned long long>(f.timestamp_ns / 1000000000ULL),
                    static_cast<unsigned long long>(f.timestamp_ns % 1000000000ULL / 1000ULL));
      row.clear();
      if (format == "jsonl") {
        nlohmann::json j = {{"time_s", static_cast<double>(f.timestamp_ns) * 1e-9}, {"interface", e.line.interface_name.data()},
                            {"direction", direction(e.line)}, {"id", f.frame.id}, {"message", d.name},
                            {"result", sim::status_name(d)}};
        for (const auto& [name, v] : d.signals) j["signals"][name] = v;
        row = j.dump() + "\n";
      } else if (!only.empty()) {
        row = std::string(tb) + "," + direction(e.line) + "," + sim::status_name(d);
        for (std::size_t c = 0; c < columns.size(); ++c) {
          values[c] = nullptr;
          for (const auto& s : d.signals)
            if (s.first == columns[c]) values[c] = &s.second;
          row += values[c] ? "," + number(*values[c]) : ",";
        }
        row += "\n";
      } else {
        const std::string head = std::string(tb) + "," + e.line.interface_name.data() + "," + direction(e.line) + "," +
                                 hex_id(f) + "," + d.name + "," + sim::status_name(d);
        if (d.signals.empty()) row = head + ",,\n";
        for (const auto& [name, v] : d.signals) row += head + "," + name + "," + number(v) + "\n";
      }
      out->put(row);
    });
    out->finish();
  } catch (const sim::CandumpLogError&) {
    throw;  // the log changed under us: bad input, exit 2 (the temporary file is removed)
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-log: %s\n", e.what());
    return 3;
  }
  return 0;
}

struct Summary {
  nlohmann::json json;
  std::uint64_t frames = 0, queue_drops = 0, socket_drops = 0;
};

Summary summarise(const std::string& path, const protocol::Scaling& sc, std::uint16_t offset) {
  struct Stream {
    std::string message;
    std::uint64_t frames = 0, lengths = 0, bits = 0;
    std::map<std::string, std::uint64_t> results;
    protocol::SequenceTracker seq;
  };
  // One stream per direction and 11-bit identifier; 29-bit identifiers (never rths) and error
  // frames are one stream each per direction, so the table stays bounded whatever the log holds.
  std::map<std::tuple<std::string, sim::FrameKind, std::uint32_t>, Stream> streams;
  std::uint64_t t0 = 0, t1 = 0, bits = 0;
  const sim::CandumpLogTotals totals = sim::scan_candump_log(path, sim::CandumpOrder::any, [&](const Entry& e) {
    const hal::LoggedFrame& f = e.line.frame;
    const bool first = streams.empty();
    t0 = first ? f.timestamp_ns : std::min(t0, f.timestamp_ns);
    t1 = first ? f.timestamp_ns : std::max(t1, f.timestamp_ns);
    const sim::DecodedMessage d = sim::decode_logged_frame(f, sc, offset);
    const bool grouped = d.kind == sim::FrameKind::extended || d.kind == sim::FrameKind::error;
    Stream& s = streams[{direction(e.line), d.kind, grouped ? 0 : f.frame.id}];
    s.message = d.name;
    ++s.frames;
    ++s.results[sim::status_name(d)];
    if (d.result == protocol::DecodeResult::ok && d.counter >= 0) s.seq.update(static_cast<std::uint8_t>(d.counter));
    // Worst case, stuff bits included, IFS not (docs/protocol.md); FD frames at the classic rate
    // for their arbitration part only would be less: counted as classic 8-byte chunks, an upper bound.
    const unsigned b = f.frame.fd ? protocol::bus_load::classic_frame_bits(8) * ((f.frame.len + 7) / 8)
                                  : protocol::bus_load::classic_frame_bits(f.frame.len);
    s.bits += b;
    bits += b;
  });
  const double span = static_cast<double>(t1 - t0) * 1e-9;
  Summary out{nlohmann::json::object(), totals.frames, totals.queue_drops, totals.socket_drops};
  nlohmann::json& j = out.json;
  j["frames"] = totals.frames;
  j["span_s"] = span;
  j["log_queue_drops"] = totals.queue_drops;
  j["socket_drops"] = totals.socket_drops;
  // Each frame is on the bus once; a log with both directions of one node counts each once too.
  j["worst_case_bus_load_ratio"] = span > 0.0 ? static_cast<double>(bits) / span / protocol::bus_load::kClassicBitRate : 0.0;
  j["streams"] = nlohmann::json::array();
  for (auto& [key, s] : streams) {
    const auto& c = s.seq.counts();
    const auto& [dir, kind, id] = key;
    hal::LoggedFrame shown{};
    shown.frame.id = id;
    const std::string label = kind == sim::FrameKind::extended ? "29-bit" : kind == sim::FrameKind::error ? "error" : hex_id(shown);
    nlohmann::json js = {{"direction", dir}, {"id", label}, {"message", s.message}, {"frames", s.frames},
                         {"rate_hz", span > 0.0 ? static_cast<double>(s.frames) / span : 0.0}, {"results", s.results},
                         {"sequence", {{"in_order", c.in_order}, {"repeated", c.repeated}, {"lost_events", c.lost_events},
                                       {"lost_frames", c.lost_frames}}}};
    j["streams"].push_back(js);
  }
  return out;
}

int replay(const std::string& path, const std::string& iface, const std::string& which, double speed) {
  // Every line checked, timestamps in order, before anything is sent: a log that goes back in
  // time would make the spacing negative (an unsigned difference: a sleep of centuries).
  hal::SocketCanOptions opt;
  sim::scan_candump_log(path, sim::CandumpOrder::monotonic, [&](const Entry& e) { opt.fd = opt.fd || e.line.frame.frame.fd; });
  hal::SocketCanPort port;
  opt.receive_frames = false;
  if (port.open(iface.c_str(), opt) != hal::SocketCanOpenStatus::ok) {
    std::fprintf(stderr, "rths-log: %s\n", port.last_error());
    return 4;
  }
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  const double s0 = static_cast<double>(start.tv_sec) + 1e-9 * static_cast<double>(start.tv_nsec);
  std::uint64_t first = 0, sent = 0, skipped = 0, failed = 0;
  bool started = false;
  sim::scan_candump_log(path, sim::CandumpOrder::monotonic, [&](const Entry& e) {
    const hal::LoggedFrame& f = e.line.frame;
    if (which != "all" && (!e.line.has_direction || std::string(direction(e.line)) != which)) {
      ++skipped;
      return;
    }
    if ((f.flags & (hal::kLogExtended | hal::kLogRemote | hal::kLogError)) != 0) {  // the HAL carries 11-bit data frames only
      ++skipped;
      return;
    }
    if (!started) first = f.timestamp_ns;
    started = true;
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
  });
  std::printf("rths-log replay: %llu frames sent, %llu skipped, %llu failed\n", static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(skipped), static_cast<unsigned long long>(failed));
  return failed == 0 ? 0 : 4;
}

// The summary's account of where frames are missing: the sidecar's records and the log's own drop
// lines (older rths logs, candump's DROPCOUNT), and a log that does not hold what its sidecar says.
void add_sidecar(nlohmann::json& j, const Decoding& d, const std::string& path) {
  // The log's model is the one its sidecar names (null without one).
  j.update(analysis::provenance_json("rths-log", nullptr));
  if (d.sidecar && !d.sidecar->model_sha256.empty()) j["model_sha256"] = d.sidecar->model_sha256;
  j["protocol"] = {{"source", d.source},
                   {"profile", d.config.profile == protocol::Profile::fd ? "fd" : "classic"},
                   {"id_offset", d.config.id_offset},
                   {"force_lsb_n", d.config.scaling.force_lsb_n},
                   {"displacement_lsb_m", d.config.scaling.displacement_lsb_m}};
  if (!d.sidecar) {
    j["sidecar"] = nullptr;
    return;
  }
  const sim::CandumpSidecar& sc = *d.sidecar;
  j["sidecar"] = {{"path", sim::candump_sidecar_path(path)}, {"tool", sc.tool}, {"tool_version", sc.tool_version},
                  {"model_sha256", sc.model_sha256.empty() ? nlohmann::json(nullptr) : nlohmann::json(sc.model_sha256)},
                  {"complete", sc.complete}, {"frames_written", sc.frames_written},
                  {"drop_records_complete", sc.drop_records_complete}};
  j["log_queue_drops"] = j["log_queue_drops"].get<std::uint64_t>() + sc.log_queue_drops;
  j["socket_drops"] = j["socket_drops"].get<std::uint64_t>() + sc.socket_drops;
  nlohmann::json drops = nlohmann::json::array();
  for (const hal::CandumpDropRecord& r : sc.drops)
    drops.push_back({{"frame_index", r.frame_index}, {"log_queue", r.log_queue}, {"socket", r.socket}});
  j["drops"] = drops;
  if (sc.complete && sc.frames_written != j["frames"].get<std::uint64_t>())
    std::fprintf(stderr, "rths-log: warning: %s has %llu frames, but its sidecar says %llu were written: the log was cut or edited\n",
                 path.c_str(), static_cast<unsigned long long>(j["frames"].get<std::uint64_t>()),
                 static_cast<unsigned long long>(sc.frames_written));
}

// rths-log evaluate: the run's figures (run_evaluation.hpp) as text or JSON, from rths-sim's
// history.csv or from the replay of a controller's CAN log (log_replay.hpp).
int evaluate_run(const std::string& path, const CLI::App& ev, const analysis::ModelArgument& model_arg, const sim::ControllerOptions& co,
                 const std::string& out_dir, bool json) {
  analysis::FrameModel model = analysis::load_model_file(model_arg.path, model_arg.settings);
  std::optional<limit::LimitArtifact> lim;
  std::string limit_path = co.limit_path;
  sim::RunRecord record;
  nlohmann::json source;
  if (sim::looks_like_history_csv(path)) {
    for (const CLI::Option* o : co.loop_options)
      if (o->count() > 0)
        throw BadInput(o->get_name() + " is for a CAN log's replay: " + path + " is a history.csv, which has the run's samples");
    if (!limit_path.empty()) lim = analysis::read_limit_file(limit_path);
    record = sim::read_history_csv(path, model);
    source = {{"format", "history.csv"}};
  } else {
    if (ev.count("--excitation") == 0)
      throw BadInput(path + " is not an rths-sim history.csv, so it is read as a CAN log, whose evaluation replays the controller "
                     "on it: give the settings rths-controller ran with (--excitation and --scale-g, --limit or --interlock off, "
                     "and any other loop option it was given)");
    sim::ControllerSettings cs = sim::resolve_controller_options(ev, co, std::move(model), "rths-log");
    sim::LogReplay r = sim::replay_controller_log(path, cs);
    model = std::move(cs.model);
    lim = std::move(cs.limit);
    limit_path = cs.limit_path;
    record = std::move(r.run);
    source = {{"format", "candump"},
              {"replay",
               {{"commands", r.commands}, {"equal", r.exact}, {"within_one_lsb", r.within_lsb},
                {"max_command_difference_m", r.max_difference_m}, {"frames_read", r.feedback_frames},
                {"ended_by_logged_trip", r.ended_by_logged_trip}}},
              {"floors_not_on_the_bus", "physical floors: null"}};
  }
  sim::Evaluation e;
  if (const std::string why = sim::evaluate(record, sim::evaluation_options(lim ? &*lim : nullptr), e); !why.empty())
    throw BadInput(path + ": " + why);
  nlohmann::json j = analysis::provenance_json("rths-log", &model);
  j["run"] = path;
  j["limit"] = limit_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(limit_path);
  j["source"] = source;
  j.update(sim::evaluation_json(record, e));
  if (!out_dir.empty()) {
    // The report is made whole, then written as one set: a run that cannot be evaluated never
    // leaves a partial report.
    sim::ReportContext c{&model, path, lim ? &*lim : nullptr, limit_path, j};
    std::string problems;
    analysis::OutputFiles files = sim::run_report(record, e, c, problems);
    files.emplace_back("evaluation.json", j.dump(2) + "\n");
    if (!analysis::gnuplot_available())
      std::fprintf(stderr, "rths-log: warning: gnuplot not found (scripts/setup.sh installs gnuplot-nox): the report has no figures\n");
    std::istringstream lines(problems);
    for (std::string l; std::getline(lines, l);) std::fprintf(stderr, "rths-log: warning: %s\n", l.c_str());
    try {
      analysis::write_outputs(out_dir, files);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "rths-log: %s\n", ex.what());
      return 3;
    }
    if (!json) std::printf("wrote %s/report.html (%zu files)\n", out_dir.c_str(), files.size());
  }
  if (json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const auto text = [](const nlohmann::json& v, double scale, const char* unit) {
    if (v.is_null()) return std::string("-");
    std::string out;
    for (const auto& x : v.is_array() ? v : nlohmann::json::array({v})) {
      char b[48];
      if (x.is_null()) std::snprintf(b, sizeof b, "%s-", out.empty() ? "" : ", ");
      else std::snprintf(b, sizeof b, "%s%.4g%s", out.empty() ? "" : ", ", x.get<double>() * scale, unit);
      out += b;
    }
    return out;
  };
  const nlohmann::json& m = j["metrics"];
  std::printf("%s (model %s): %zu samples over %.4g s\n", path.c_str(), model.name.c_str(), record.time_s.size(),
              record.time_s.back() - record.time_s.front());
  std::printf("  J1 delay (corr. of command and measured)   %s\n", text(m["J1_s"], 1e3, " ms").c_str());
  std::printf("  J2 RMS tracking error / RMS target        %s\n", text(m["J2"], 100, " %").c_str());
  std::printf("  J3 peak tracking error / peak target      %s\n", text(m["J3"], 100, " %").c_str());
  std::printf("  J4 RMS interface error vs reference       %s\n", text(m["J4"], 100, " %").c_str());
  std::printf("  J5 peak interface error vs reference      %s\n", text(m["J5"], 100, " %").c_str());
  std::printf("  J6, J8 RMS, peak error of floor %s         %s, %s\n", text(j["j6_j9_floors"]["J6_J8"], 1, "").c_str(),
              text(m["J6"], 100, " %").c_str(), text(m["J8"], 100, " %").c_str());
  std::printf("  J7, J9 RMS, peak error of floor %s         %s, %s\n", text(j["j6_j9_floors"]["J7_J9"], 1, "").c_str(),
              text(m["J7"], 100, " %").c_str(), text(m["J9"], 100, " %").c_str());
  std::printf("  dominant frequency %s; growth frequency %s against omega_cr %s\n",
              text(j["dominant_frequency_rad_s"], 1, " rad/s").c_str(), text(j["growth_frequency_rad_s"], 1, " rad/s").c_str(),
              text(j["omega_cr_rad_s"], 1, " rad/s").c_str());
  if (j["trips"].is_null()) std::printf("  trips: unknown (no summary.json beside the run)\n");
  for (const auto& t : j["trips"].is_null() ? nlohmann::json::array() : j["trips"])
    std::printf("  TRIPPED (%s) at %.6g s\n", t["reason"].get<std::string>().c_str(), t["time_s"].get<double>());
  if (!j["divergence_time_s"].is_null()) std::printf("  DIVERGED at %.6g s\n", j["divergence_time_s"].get<double>());
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-log " + std::string(kVersion) + ": decode, summarise and replay candump -L logs of an rths bus"};
  app.set_version_flag("--version", std::string("rths-log ") + kVersion);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 done, 2 bad input (a bad log line, a sidecar or an option that disagrees with it, a run that "
             "cannot be evaluated), "
             "3 output not written, 4 bus failure (replay).");
  std::string path, format = "csv", only, out, iface, which = "T";
  ScalingOptions so;
  double speed = 1.0;
  bool json = false;
  auto scaling = [&](CLI::App* c) {
    c->add_option("--force-lsb-n", so.force_lsb, "Protocol force LSB [N] (default: the log's sidecar, else 0.5)");
    c->add_option("--displacement-lsb-m", so.disp_lsb, "Protocol displacement LSB [m] (default: the log's sidecar, else 5e-6)");
    c->add_option("--id-offset", so.offset, "Rig identifier offset 0, 0x20, 0x40, 0x60 (default: the log's sidecar, else 0)");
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
  auto* dbc = app.add_subcommand("dbc", "The protocol's DBC with the factors and identifiers of a log's rig");
  dbc->add_option("log", path, "candump -L log whose sidecar gives the rig's settings (or none: the options)");
  dbc->add_option("--out", out, "Output file (default: standard output)");
  scaling(dbc);
  auto* ev = app.add_subcommand("evaluate", "How good a test was: the vRTHS benchmark's J1-J9, spectra, the growth frequency "
                                           "against the limit's omega_cr, the trips");
  ev->add_option("run", path,
                 "rths-sim's history.csv (its summary.json beside it gives the trip and the divergence), or the controller's CAN "
                 "log (rths-controller --log), replayed through the controller with the settings it ran with")
      ->required();
  analysis::ModelArgument model_arg;
  ev->add_option("--model", model_arg.path, "The model the run was made with (TOML, or - for standard input)")->required();
  ev->add_option("--set", model_arg.settings, "PATH=VALUE: as for every program that reads a model (docs/cli.md)")->allow_extra_args(false);
  // A CAN log's replay takes rths-controller's loop options; --limit is read for a history.csv too
  // (its omega_cr, and J1's search to 2 x its largest delay).
  sim::ControllerOptions controller_options;
  sim::add_controller_options(*ev, controller_options, false);
  ev->add_flag("--json", json, "JSON instead of text");
  std::string report_dir;
  ev->add_option("--out", report_dir, "Write the test report here: report.html (self-contained), the figures as PNG and SVG, evaluation.json");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (ev->parsed()) return evaluate_run(path, *ev, model_arg, controller_options, report_dir, json);
  if (dec->parsed()) {
    if (format != "csv" && format != "jsonl") throw BadInput("--format must be csv or jsonl");
    const Decoding d = decoding_for(path, so, true);
    return decode_log(path, format, only, d.config.scaling, d.config.id_offset, out);
  }
  if (sum->parsed()) {
    const Decoding d = decoding_for(path, so, !json);
    Summary sm = summarise(path, d.config.scaling, d.config.id_offset);  // CandumpLogError: exit 2
    nlohmann::json& j = sm.json;
    add_sidecar(j, d, path);
    if (json) {
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::printf("%s: %llu frames over %.3f s, worst-case bus load %.2f %%; log queue drops %llu, socket drops %llu\n",
                path.c_str(), static_cast<unsigned long long>(sm.frames), j["span_s"].get<double>(),
                100 * j["worst_case_bus_load_ratio"].get<double>(),
                static_cast<unsigned long long>(j["log_queue_drops"].get<std::uint64_t>()),
                static_cast<unsigned long long>(j["socket_drops"].get<std::uint64_t>()));
    std::printf("  decoded with %s (%s)\n", sim::describe_protocol(d.config).c_str(),
                d.sidecar ? ("from " + sim::candump_sidecar_path(path) + ", written by " + d.sidecar->tool + " " +
                             d.sidecar->tool_version).c_str()
                          : d.source);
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
  if (dbc->parsed()) {
    const Decoding d = decoding_for(path, so, true);
    std::optional<Output> o;
    try {
      o.emplace(out);
      o->put(sim::protocol_dbc(d.config));
      o->finish();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rths-log: %s\n", e.what());
      return 3;
    }
    return 0;
  }
  if (!(speed > 0.0) || !std::isfinite(speed)) throw BadInput("--speed must be > 0");
  if (which != "T" && which != "R" && which != "all") throw BadInput("--direction must be T, R or all");
  return replay(path, iface, which, speed);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    // Memory does not grow with the log; this is a machine out of memory, not a bad file.
    std::fprintf(stderr, "rths-log: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-log: %s\n", e.what());
    return 2;
  }
}
