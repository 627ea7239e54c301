// rths-controller: the controller firmware on Linux. ControllerNode (the firmware's tick over the
// rths protocol) on a SocketCAN port, paced by clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC,
// with SCHED_FIFO and mlockall when permitted.
//   rths-controller MODEL.toml --can IFACE --excitation sine-sweep|RECORD [--scale-g G] [--dt S]
//                   [--duration-s S] [--limit FILE] [--interlock on|off] [--compensation none|poly:N|adaptive]
//                   [--compensated-delay-s S] [--actuator A] [--stroke-limit-m X] [--force-limit-n X]
//                   [--force-lsb-n X] [--displacement-lsb-m X] [--log FILE] [--json FILE] [--history FILE]
//                   [--rt-priority P] [--wait-node-s S] [--deadline-s S] [--stream]
// Sequence: configure, arm (the limit artifact is checked: integrity, model hash, dt), wait for
// the actuator node to answer, start, run the record, ramp home, write the summary (with the
// run's evaluation: controller_record.hpp, run_evaluation.hpp).
// The record is preloaded (PreloadedGround: up to 262144 samples at the record's own step), or
// with --stream fed one sample per tick through the firmware's StreamedGroundMotion ring by a
// feeder thread (StreamedGround), as a lab PC streams a long record to the rig: any length.
// Exit codes: 0 COMPLETED, 1 internal error, 2 bad input, 3 refused to arm, 4 bus failure or no
// actuator node, 5 TRIPPED (the summary says why).

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <thread>

#include "candump_sidecar.hpp"
#include "controller_options.hpp"
#include "controller_record.hpp"
#include "log_replay.hpp"
#include "controller_refusal.hpp"
#include "model_options.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/control/ground_source.hpp"
#include "rths/hal/lateness_histogram.hpp"
#include "rths/hal/linux/absolute_time_tick.hpp"
#include "rths/hal/linux/candump_log_writer.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/linux/realtime_setup.hpp"
#include "rths/hal/linux/socketcan_port.hpp"
#include "rths/model/partition.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/version.hpp"
#include "value_range.hpp"

namespace {

using namespace rths;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum Exit { kCompleted = 0, kInternal = 1, kBadInput = 2, kArmRefused = 3, kBus = 4, kTripped = 5 };

struct Settings {
  sim::ControllerSettings run;
  double wait_node_s = 5.0;
  protocol::Config protocol;
  std::string iface, log_path, json_path, history_path;
  int rt_priority = 80;
  bool stream = false;
};

// 2 MiB of record at any step: a 31 s record at 2048 Hz needs 64 Ki samples.
control::GroundMotionBuffer<1 << 18> g_record;
// --stream: 16 Ki samples (8 s at 2048 Hz, 128 KiB) kept filled ahead of the control thread.
constexpr int kStreamCapacity = 1 << 14;
control::StreamedGroundMotion<kStreamCapacity> g_stream;

// Passes a source through and keeps the sample of the last tick (for the history).
class LastSampleGround final : public control::GroundSource {
 public:
  explicit LastSampleGround(control::GroundSource& inner) : inner_(inner) {}
  bool ended(double t) const override { return inner_.ended(t); }
  control::GroundSample next(double t) override {
    const control::GroundSample g = inner_.next(t);
    last_ = g.accel_mps2;
    return g;
  }
  double last() const { return last_; }

 private:
  control::GroundSource& inner_;
  double last_ = 0.0;
};

// The lab-PC side of --stream: the record, resampled to the tick by linear interpolation (the
// values PreloadedGround would read, GroundMotionBuffer::at(k * dt)), pushed into the ring from a
// thread of its own (SCHED_OTHER: it is started before the real-time setup). It fills the ring,
// then tops it up whenever a quarter of it has been used; close() once the last sample is in.
class GroundFeeder {
 public:
  GroundFeeder(const std::vector<double>& samples, double record_dt_s, long ticks, double dt_s,
               control::StreamedGroundMotion<kStreamCapacity>& ring, control::StreamedGround<kStreamCapacity>& source)
      : samples_(samples), record_dt_(record_dt_s), ticks_(ticks), dt_(dt_s), ring_(ring), source_(source) {}
  GroundFeeder(const GroundFeeder&) = delete;
  GroundFeeder& operator=(const GroundFeeder&) = delete;
  ~GroundFeeder() { stop(); }

  void start() {
    thread_ = std::thread([this] { run(); });
    // The run may start only with a full ring (or the whole record in it).
    while (!primed_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void stop() {
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }
  long pushed() const { return next_.load(std::memory_order_acquire); }
  // The lowest fill seen at a top-up once primed (the margin the control thread had), or the capacity.
  int min_fill() const { return min_fill_.load(std::memory_order_acquire); }

 private:
  double at(long k) const {  // GroundMotionBuffer::at(k * dt) on the record
    const double x = static_cast<double>(k) * dt_ / record_dt_;
    const auto i = static_cast<std::size_t>(x);
    if (i + 1 >= samples_.size()) return samples_.back();
    const double f = x - static_cast<double>(i);
    return samples_[i] + (samples_[i + 1] - samples_[i]) * f;
  }
  void run() {
    // Top up once a quarter of the ring has been used; look every 10 ms (cheap, and stop() is
    // answered within 10 ms).
    long k = 0;
    bool primed = false;
    while (!stop_.load(std::memory_order_acquire)) {
      if (primed) {
        const int fill = ring_.size();
        if (fill > kStreamCapacity - kStreamCapacity / 4) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          continue;
        }
        if (fill < min_fill_.load(std::memory_order_relaxed)) min_fill_.store(fill, std::memory_order_release);
      }
      while (k < ticks_ && !ring_.full()) {
        ring_.push(at(k));  // cannot fail: only this thread pushes, and the ring is not full
        next_.store(++k, std::memory_order_release);
      }
      if (k >= ticks_) source_.close();
      if (!primed) primed = true, primed_.store(true, std::memory_order_release);
      if (k >= ticks_) return;
    }
  }

  const std::vector<double>& samples_;
  const double record_dt_;
  const long ticks_;
  const double dt_;
  control::StreamedGroundMotion<kStreamCapacity>& ring_;
  control::StreamedGround<kStreamCapacity>& source_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, primed_{false};
  std::atomic<long> next_{0};
  std::atomic<int> min_fill_{kStreamCapacity};
};

nlohmann::json stats_us(const hal::LatenessHistogram& h) {
  return {{"count", h.count()}, {"p50_us", h.quantile(0.5) * 1e-3}, {"p99_us", h.quantile(0.99) * 1e-3},
          {"max_us", h.max() * 1e-3}, {"mean_us", h.mean() * 1e-3}};
}

// Closes the log and writes its sidecar's counts; false (and the reason on stderr) when either failed.
bool close_log(sim::CandumpLogFiles& logs) {
  const std::string e = logs.close();
  if (!e.empty()) std::fprintf(stderr, "rths-controller: %s\n", e.c_str());
  return e.empty();
}

template <int N, int R>
int run_node(const Settings& s) {
  hal::LinuxMonotonicClock clock;
  hal::SocketCanPort port(clock);  // opened once the controller is armed: a refusal needs no bus

  auto node = std::make_unique<control::ControllerNode<N, R, double>>(port, s.protocol, s.run.dt);
  auto& ctl = node->controller();
  const auto cs = ctl.configure(s.run.model.stories.data(), s.run.model.stories.size(), s.run.dt, s.run.model.integration.lambda, s.run.controller);
  if (cs != control::ConfigureStatus::ok) throw BadInput(sim::describe_configure_failure(ctl, cs));
  const control::ArmStatus as = ctl.arm(s.run.limit ? &*s.run.limit : nullptr);
  if (as != control::ArmStatus::ok) {
    const std::string which = s.run.limit_path.empty() ? std::string() : "limit file '" + s.run.limit_path + "': ";
    std::fprintf(stderr, "rths-controller: %s%s\n", which.c_str(),
                 sim::describe_arm_failure(ctl, as, s.run.limit ? &*s.run.limit : nullptr, s.run.dt).c_str());
    return kArmRefused;
  }
  if (port.open(s.iface.c_str()) != hal::SocketCanOpenStatus::ok) {
    std::fprintf(stderr, "rths-controller: %s\n", port.last_error());
    return kBus;
  }
  sim::CandumpLogFiles logs;
  hal::CandumpLogWriter& log = logs.writer();
  if (!s.log_path.empty()) {
    const std::string e = logs.open(s.log_path, sim::open_candump_sidecar(s.log_path, "rths-controller",
                                                                         analysis::model_sha256_hex(s.run.model), s.iface, s.protocol));
    if (!e.empty()) {
      std::fprintf(stderr, "rths-controller: %s\n", e.c_str());
      return kBus;
    }
    port.set_log_sink(&log);
  }
  const std::vector<double> samples = sim::run_samples(s.run);
  const double record_s = samples.size() > 1 ? static_cast<double>(samples.size() - 1) * s.run.ground.dt_s : 0.0;
  std::unique_ptr<control::GroundSource> ground;
  std::unique_ptr<control::StreamedGround<kStreamCapacity>> streamed;
  std::unique_ptr<GroundFeeder> feeder;
  long stream_ticks = 0;
  if (!s.stream) {
    if (samples.size() > static_cast<std::size_t>(g_record.capacity()))
      throw BadInput("the ground motion has more than 262144 samples (--stream takes any length)");
    if (!g_record.load(samples.data(), static_cast<int>(samples.size()), s.run.ground.dt_s)) throw BadInput("the ground motion has a bad sample or step");
    ground = std::make_unique<control::PreloadedGround<1 << 18>>(g_record);
  } else {
    // One sample per run tick k while k * dt is before the record's end: the ticks PreloadedGround
    // runs (its ended(): t >= duration - 1 ns).
    while (static_cast<double>(stream_ticks) * s.run.dt < record_s - 1e-9) ++stream_ticks;
    g_stream.clear();
    streamed = std::make_unique<control::StreamedGround<kStreamCapacity>>(g_stream);
    feeder = std::make_unique<GroundFeeder>(samples, s.run.ground.dt_s, stream_ticks, s.run.dt, g_stream, *streamed);
    feeder->start();  // before the real-time setup: the feeder thread stays SCHED_OTHER
  }
  LastSampleGround source(s.stream ? static_cast<control::GroundSource&>(*streamed) : *ground);

  hal::RealtimeRequest rq;
  rq.priority = s.rt_priority;
  const hal::RealtimeReport rt = hal::RealtimeSetup::apply(rq);
  if (!rt.all_applied()) std::fprintf(stderr, "rths-controller: warning: %s\n", rt.warning.data());

  const long expected_ticks = std::lround((record_s + s.run.controller.ramp_time_s + s.wait_node_s) / s.run.dt) + 4096;
  std::vector<std::array<double, 5>> history;
  history.reserve(static_cast<std::size_t>(expected_ticks));
  // The evaluation's samples (run_evaluation.hpp), reserved here: the loop does not allocate.
  sim::ControllerRecorder recorder(s.run.model.stories, R, static_cast<std::size_t>(expected_ticks), s.run.dt);

  hal::AbsoluteTimeTick tick(static_cast<std::uint64_t>(std::llround(s.run.dt * 1e9)));
  tick.start();
  hal::LatenessHistogram latency, lateness;  // both over the run only (not the wait for the node)
  std::uint64_t run_ticks = 0, late_ticks = 0, missed = 0;
  double last_duration = 0.0, peak_residual_s = 0.0;  // the interlock's residual-delay estimate, largest while RUNNING
  std::uint64_t last_send_ns = 0;
  long answered = 0, waited = 0, after = 0;
  bool started = false;
  const long wait_limit = std::lround(s.wait_node_s / s.run.dt);
  const long tail = std::lround((s.run.controller.ramp_time_s + 0.05) / s.run.dt);
  while (true) {
    hal::TickInfo info;
    tick.wait_next(info);
    const std::uint64_t t_begin = clock.now_ns();
    const control::TickOutput<R> out = node->tick(source, last_duration);
    const std::uint64_t t_end = clock.now_ns();
    if (node->last_tick_had_feedback() && last_send_ns != 0 && node->last_feedback_timestamp_ns() > last_send_ns)
      latency.record(node->last_feedback_timestamp_ns() - last_send_ns);
    last_send_ns = t_end;
    last_duration = static_cast<double>(t_end - t_begin) * 1e-9;
    if (!started) {
      // ARMED: the command holds the safe position until the node has answered 100 ticks.
      if (node->last_tick_had_feedback()) ++answered;
      if (answered >= 100) {
        started = ctl.start();
        latency.reset();
      } else if (++waited > wait_limit) {
        std::fprintf(stderr, "rths-controller: no actuator node answered on %s within %.1f s\n", s.iface.c_str(), s.wait_node_s);
        port.set_log_sink(nullptr);
        close_log(logs);
        if (feeder) feeder->stop();
        return kBus;
      }
      continue;
    }
    lateness.record(info.lateness_ns);
    ++run_ticks;
    if (info.missed_periods > 0) {
      ++late_ticks;
      missed += info.missed_periods;
    }
    if (out.state == control::State::running) peak_residual_s = std::max(peak_residual_s, ctl.residual_delay_s());
    if (recorder.samples() < static_cast<std::size_t>(expected_ticks)) recorder.record(*node, out.command_m);
    history.push_back({ctl.time_s(), control::as_double(ctl.substructure().displacement()(0)), out.command_m(0),
                       static_cast<double>(static_cast<int>(out.state)), source.last()});
    if (out.state == control::State::completed || out.state == control::State::tripped) {
      if (after == 0 && out.state == control::State::tripped && !s.log_path.empty()) log.flush(100);
      if (++after > tail) break;
    }
  }
  port.set_log_sink(nullptr);
  const bool log_ok = close_log(logs);
  if (feeder) feeder->stop();
  if (rt.fifo_applied || rt.memory_locked) hal::RealtimeSetup::revert(rt);

  const hal::TickStatistics ts = tick.statistics();  // the whole process, wait included
  const auto& fb = node->feedback_sequence();
  const auto& nc = node->counters();
  nlohmann::json j = analysis::provenance_json("rths-controller", &s.run.model);
  j["interface"] = s.iface;
  j["dt_s"] = s.run.dt;
  j["loop"] = {{"substeps", s.run.controller.substeps},
               {"integration_step_s", s.run.dt * s.run.controller.substeps},
               {"command_order", s.run.controller.substeps > 1 ? nlohmann::json(s.run.controller.command_order) : nlohmann::json()},
               {"target_latency_ticks", s.run.controller.target_latency_ticks},
               {"late_blocks", ctl.command_generator().late_blocks()}};
  j["state"] = control::to_string(ctl.state());
  j["tripped"] = ctl.state() == control::State::tripped;
  j["trip_reason"] = ctl.state() == control::State::tripped ? nlohmann::json(control::to_string(ctl.trip_reason())) : nlohmann::json();
  j["trip_time_s"] = ctl.state() == control::State::tripped ? nlohmann::json(ctl.trip_time_s()) : nlohmann::json();
  j["trip_threshold_s"] = ctl.trip_threshold_s();
  if (s.run.limit && s.run.limit->per_actuator()) {
    nlohmann::json per = nlohmann::json::array();
    for (int i = 0; i < R; ++i) per.push_back(ctl.trip_threshold_s(i));
    j["actuator_trip_thresholds_s"] = per;
  }
  nlohmann::json estimates = nlohmann::json::array();
  for (int i = 0; i < R; ++i) estimates.push_back(ctl.actuator_delay_s(i));
  j["final_actuator_delay_estimates_s"] = estimates;
  j["peak_residual_delay_s"] = peak_residual_s;
  j["ticks"] = run_ticks;
  j["realtime"] = {{"sched_fifo", rt.fifo_applied}, {"priority", rt.priority}, {"mlockall", rt.memory_locked},
                   {"huge_pages_disabled", rt.huge_pages_disabled},
                   {"warning", std::string(rt.warning.data())}};
  j["timing"] = {{"lateness", stats_us(lateness)}, {"deadline_s", s.run.controller.deadline_s}, {"deadline_misses", late_ticks}, {"missed_periods", missed},
                 {"process_overruns", ts.overruns}, {"sleep_errors", ts.sleep_errors},
                 {"command_to_feedback", stats_us(latency)}};
  j["feedback"] = {{"frames", fb.frames}, {"in_order", fb.in_order}, {"lost_frames", fb.lost_frames}, {"repeated", fb.repeated},
                   {"bad_crc", nc.feedback_decode[protocol::DecodeResult::bad_crc]}, {"superseded", nc.superseded_feedback},
                   {"foreign_frames", nc.foreign_frames}, {"send_failures", nc.send_failures},
                   {"repeated_ignored", nc.repeated_ignored}, {"node_fault_frames", nc.node_fault_frames},
                   {"range_edge_frames", nc.range_edge_frames}, {"bus_off_ticks", nc.bus_off_ticks},
                   {"last_counter", node->feedback_sequence_tracker().previous()}};
  // Bus load, worst case (stuff bits included, IFS not: docs/protocol.md): the per-tick frames at
  // their lengths, every other frame counted as a DLC 6 status frame.
  const double elapsed = static_cast<double>(ts.ticks) * s.run.dt;  // the port counts the whole process
  const double per_tick = protocol::bus_load::classic_frame_bits(protocol::command_length(s.protocol)) * static_cast<double>(port.counters().sent) +
                          protocol::bus_load::classic_frame_bits(protocol::feedback_length(s.protocol)) * static_cast<double>(fb.frames);
  const double others = protocol::bus_load::classic_frame_bits(6) * static_cast<double>(nc.foreign_frames);
  j["bus"] = {{"sent", port.counters().sent}, {"received", port.counters().received},
              {"receive_dropped", port.counters().receive_dropped}, {"send_would_block", port.counters().send_would_block},
              {"send_no_buffer", port.counters().send_no_buffer}, {"bus_off_events", port.counters().bus_off_events},
              {"worst_case_load_ratio", elapsed > 0.0 ? (per_tick + others) / elapsed / protocol::bus_load::kClassicBitRate : 0.0}};
  double peak = 0.0;
  for (const auto& h : history) peak = std::max(peak, std::abs(h[1]));
  j["peak_abs_numerical_disp_m"] = peak;
  j["ground"] = {{"source", s.stream ? "streamed" : "preloaded"}, {"record_samples", samples.size()},
                 {"record_dt_s", s.run.ground.dt_s}, {"record_s", record_s}};
  if (s.stream)
    j["ground"].update({{"stream_capacity", kStreamCapacity}, {"stream_samples", stream_ticks}, {"pushed", feeder->pushed()},
                        {"underruns", g_stream.underruns()}, {"overflows", g_stream.overflows()},
                        {"min_fill", feeder->min_fill()}});
  // The benchmark's criteria against the same record without delay (docs/cli.md "rths-log evaluate").
  sim::RunRecord& run = recorder.run();
  if (ctl.state() == control::State::tripped) run.trip_time_s = ctl.trip_time_s(), run.trip_reason = control::to_string(ctl.trip_reason());
  sim::set_controller_reference(run, s.run);
  j["evaluation"] = sim::evaluation_summary(run, s.run.limit ? &*s.run.limit : nullptr);
  if (!s.log_path.empty())
    j["log"] = {{"path", s.log_path}, {"sidecar", sim::candump_sidecar_path(s.log_path)}, {"written", log.written()},
                {"dropped", log.dropped()}, {"failed", !log_ok}};
  if (!s.history_path.empty()) {
    std::ofstream h(s.history_path);
    h << "time_s,x1_m,command_m,state,ground_mps2\n";
    char line[160];
    for (const auto& r : history) {
      std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%d,%.17g\n", r[0], r[1], r[2], static_cast<int>(r[3]), r[4]);
      h << line;
    }
    if (!h) throw BadInput("could not write " + s.history_path);
  }
  if (!s.json_path.empty()) {
    std::ofstream o(s.json_path);
    o << j.dump(2) << "\n";
    if (!o) throw BadInput("could not write " + s.json_path);
  }
  std::printf("rths-controller: %s%s after %.3f s; lateness p99 %.1f us, max %.1f us; feedback lost %u\n",
              control::to_string(ctl.state()),
              ctl.state() == control::State::tripped ? (std::string("(") + control::to_string(ctl.trip_reason()) + ")").c_str() : "",
              ctl.time_s(), lateness.quantile(0.99) * 1e-3, lateness.max() * 1e-3, fb.lost_frames);
  return ctl.state() == control::State::completed ? kCompleted : kTripped;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-controller " + std::string(kVersion) + ": the controller firmware on Linux (SocketCAN)"};
  app.set_version_flag("--version", std::string("rths-controller ") + kVersion);
  app.footer("Exit codes: 0 COMPLETED, 1 internal error, 2 bad input, 3 refused to arm, 4 bus failure or no actuator node, "
             "5 TRIPPED (the summary says why). See docs/cli.md.");
  Settings s;
  analysis::ModelArgument model_arg;
  sim::ControllerOptions options;
  double force_lsb = 0.0, disp_lsb = 0.0;
  s.iface = "vcan0";
  // A run plan is a TOML file of the same settings, keyed by option name (docs/cli.md):
  //   model = "examples/paper_2dof.toml"   can = "vcan0"   excitation = "elcentro.csv"   scale-g = 0.5
  // The command line overrides the plan; an unknown key is an error.
  app.set_config("--plan", "", "Run plan (TOML): the settings below as key = value");
  app.allow_config_extras(CLI::config_extras_mode::error);
  analysis::add_model_argument(app, model_arg);
  app.add_option("--can", s.iface, "CAN interface")->capture_default_str();
  sim::add_controller_options(app, options);
  app.add_option("--force-lsb-n", force_lsb, "Protocol force LSB [N] (default 0.5; both nodes must agree)");
  app.add_option("--displacement-lsb-m", disp_lsb, "Protocol displacement LSB [m] (default 5e-6)");
  app.add_option("--log", s.log_path, "Log every frame sent and received (candump -L format)");
  app.add_option("--json", s.json_path, "Write the run summary (JSON)");
  app.add_option("--history", s.history_path, "Write the time history (CSV)");
  app.add_option("--rt-priority", s.rt_priority, "SCHED_FIFO priority")->capture_default_str();
  app.add_option("--wait-node-s", s.wait_node_s, "How long to wait for the actuator node")->capture_default_str();
  app.add_flag("--stream", s.stream,
               "Stream the record to the control thread through a ring (StreamedGroundMotion) from a feeder thread, "
               "resampled to the tick, instead of preloading it (262144 samples at most): a record of any length");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ConfigError& e) {
    std::fprintf(stderr, "rths-controller: run plan: %s (a setting this program does not have, or a malformed line)\n", e.what());
    return kBadInput;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }
  s.run = sim::resolve_controller_options(app, options, analysis::load_model_file(model_arg.path, model_arg.settings), "rths-controller");
  if (app.count("--wait-node-s") > 0) analysis::require_in_range("--wait-node-s", s.wait_node_s, analysis::kRunTimeRange);
  if (app.count("--rt-priority") > 0 && !(s.rt_priority >= 1 && s.rt_priority <= 99))
    throw BadInput("--rt-priority must be a SCHED_FIFO priority 1..99 (got " + std::to_string(s.rt_priority) + ")");
  if (app.count("--force-lsb-n") > 0)
    s.protocol.scaling.force_lsb_n = analysis::require_in_range("--force-lsb-n", force_lsb, analysis::kForceLsbRange);
  if (app.count("--displacement-lsb-m") > 0)
    s.protocol.scaling.displacement_lsb_m =
        analysis::require_in_range("--displacement-lsb-m", disp_lsb, analysis::kDisplacementLsbRange);
  int n = 0;
  for (const auto& st : s.run.model.stories) n += st.mass_from == model::Substructure::numerical;
  const int r = static_cast<int>(model::interface_count(s.run.model.stories.data(), s.run.model.stories.size()));
  s.protocol.actuator_count = static_cast<std::uint8_t>(r);  // the frames carry one value per actuator
  if (r == 1) {
    switch (n) {
      case 1: return run_node<1, 1>(s);
      case 2: return run_node<2, 1>(s);
      case 3: return run_node<3, 1>(s);
      default: break;
    }
  } else if (r == 2) {
    switch (n) {
      case 2: return run_node<2, 2>(s);
      case 3: return run_node<3, 2>(s);
      default: break;
    }
  }
  throw BadInput("rths-controller is built for 1-3 numerical floors with one actuator and 2-3 with two (this model: " +
                 std::to_string(n) + " numerical floors, " + std::to_string(r) + " actuators)");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "rths-controller: out of memory before the run started; check the option values against their "
                         "ranges (docs/cli.md)\n");
    return kInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-controller: %s\n", e.what());
    return kBadInput;
  }
}
