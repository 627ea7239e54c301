// The replay of a controller's CAN log (log_replay.hpp) on logs of bus-mode runs, which the
// firmware's ControllerNode wrote through the in-process bus: every command replayed byte for
// byte, the same criteria as the emulator's own evaluation, the same trip, and every refusal (other
// settings, another model, a cut log).

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "candump_sidecar.hpp"
#include "emulation.hpp"
#include "excitation.hpp"
#include "log_replay.hpp"
#include "model_file.hpp"
#include "paths.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;

namespace {

// The paper's 2-DOF model at its own tick, El Centro at `pga_g`, interlock off.
sim::ControllerSettings paper_settings(double pga_g) {
  sim::ControllerSettings s;
  s.model = analysis::load_model_file(test::source_path("examples/paper_2dof.toml"));
  s.dt = s.model.integration.dt_s;
  s.ground = sim::load_run_excitation(test::data_path("ground_motions/elcentro_1940_ns_chopra.csv"), s.dt, pga_g, {});
  s.controller.interlock = false;
  s.controller.deadline_s = s.dt;
  return s;
}

// A bus-mode run of `s` at `delay_s`, its controller's frames logged to `log`; its summary.
nlohmann::json bus_run(const sim::ControllerSettings& s, double delay_s, const std::string& log) {
  sim::EmulationRequest req;
  req.model = s.model;
  req.ground = s.ground;
  req.mode = sim::EmulationMode::bus;
  req.dt_s = s.dt;
  req.delay_s = delay_s;
  req.controller = s.controller;
  req.bus_scaling.force_lsb_n = 0.002;  // the paper's bench scale (docs/cli.md)
  req.bus_scaling.displacement_lsb_m = 2e-6;
  protocol::Config pc;
  pc.scaling = req.bus_scaling;
  sim::CandumpLogFiles logs;
  hal::CandumpLogWriterOptions lo;
  lo.wait_when_full = true;
  CHECK_EQUAL(std::string(), logs.open(log, sim::open_candump_sidecar(log, "rths-sim", analysis::model_sha256_hex(s.model), "sim0", pc), lo));
  req.can_log = &logs.writer();
  const sim::EmulationResult r = sim::emulate(req);
  CHECK_EQUAL(std::string(), logs.close());
  CHECK_EQUAL(std::string(), r.error);
  return r.summary;
}

std::string refusal(const std::string& log, const sim::ControllerSettings& s) {
  try {
    sim::replay_controller_log(log, s);
  } catch (const sim::LogReplayError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_GROUP(LogReplay) {
  test::TempDir dir{"rths_log_replay"};
};

// Every command of the log, byte for byte; the criteria the emulator computed from its own
// histories, from the log alone (plus the settings).
TEST(LogReplay, ReplaysEveryCommandAndGivesTheEmulatorsCriteria) {
  const sim::ControllerSettings s = paper_settings(0.1);
  const std::string log = dir.file("bus.log");
  const nlohmann::json summary = bus_run(s, 0.003, log);
  const sim::LogReplay r = sim::replay_controller_log(log, s);
  CHECK(r.commands > 6000);
  CHECK_EQUAL(r.commands, r.exact);
  CHECK_EQUAL(0.0, r.max_difference_m);
  CHECK_FALSE(r.ended_by_logged_trip);
  const nlohmann::json replayed = sim::evaluation_summary(r.run, nullptr);
  const nlohmann::json& emulated = summary["evaluation"];
  // The same samples but one: the log has the bus loop's last tick after the ramp as well.
  DOUBLES_EQUAL(emulated["metrics"]["J1_s"].get<double>(), replayed["metrics"]["J1_s"].get<double>(), 0.0);
  for (const char* k : {"J2", "J3", "J4", "J5"})
    DOUBLES_EQUAL(emulated["metrics"][k].get<double>(), replayed["metrics"][k].get<double>(), 1e-4 * emulated["metrics"][k].get<double>());
  // Floor 2 is the specimen's, which no frame carries: unknown, not zero.
  CHECK(replayed["metrics"]["J6"].is_null());
  CHECK(replayed["floors"][1]["peak_error_ratio"].is_null());
  CHECK(replayed["trips"].empty());
}

// Above tau_cr the run grows until a monitor trips it: the replay trips at the same tick, for the
// same reason.
TEST(LogReplay, ReproducesATrip) {
  const sim::ControllerSettings s = paper_settings(0.1);
  const std::string log = dir.file("trip.log");
  const nlohmann::json summary = bus_run(s, 0.009, log);
  CHECK(summary["tripped"].get<bool>());
  const sim::LogReplay r = sim::replay_controller_log(log, s);
  CHECK_EQUAL(r.commands, r.exact);
  CHECK_FALSE(r.ended_by_logged_trip);
  CHECK_EQUAL(summary["trip_reason"].get<std::string>(), r.run.trip_reason);
  DOUBLES_EQUAL(summary["trip_time_s"].get<double>(), *r.run.trip_time_s, 1e-12);
}

TEST(LogReplay, RefusesOtherSettingsAnotherModelAndACutLog) {
  const sim::ControllerSettings s = paper_settings(0.1);
  const std::string log = dir.file("run.log");
  bus_run(s, 0.003, log);
  // Another scale: the first command that moves differs, and the message says what to check.
  const std::string scale = refusal(log, paper_settings(0.2));
  CHECK_TEXT(scale.find("the replay disagrees with the log") != std::string::npos, scale.c_str());
  CHECK_TEXT(scale.find("--scale-g") != std::string::npos, scale.c_str());
  CHECK_TEXT(scale.rfind(log + ":", 0) == 0, scale.c_str());
  // Another model: its hash is not the sidecar's.
  sim::ControllerSettings other = s;
  other.model.stories[0].mass_kg *= 1.01;
  const std::string model = refusal(log, other);
  CHECK_TEXT(model.find("not of this one") != std::string::npos, model.c_str());
  // The log cut at a line: the sidecar says more frames were written.
  std::ifstream in(log);
  std::string text, line;
  for (int i = 0; i < 5000 && std::getline(in, line); ++i) text += line + "\n";
  const std::string cut = dir.write("cut.log", text);
  std::ifstream side(sim::candump_sidecar_path(log));
  dir.write("cut.log.json", std::string(std::istreambuf_iterator<char>(side), {}));
  const std::string short_log = refusal(cut, s);
  CHECK_TEXT(short_log.find("the log was cut") != std::string::npos, short_log.c_str());
  // The node's log: what it read is not what the controller read.
  nlohmann::json node_side = nlohmann::json::parse(std::ifstream(sim::candump_sidecar_path(log)));
  node_side["tool"] = "rths-actuator";
  const std::string node_log = dir.write("node.log", text);
  dir.write("node.log.json", node_side.dump());
  const std::string node = refusal(node_log, s);
  CHECK_TEXT(node.find("the actuator node's log") != std::string::npos, node.c_str());
  // No sidecar: nothing says which protocol settings or model the run had.
  const std::string bare = dir.write("bare.log", text);
  CHECK_TEXT(refusal(bare, s).find("no sidecar") != std::string::npos, refusal(bare, s).c_str());
}
