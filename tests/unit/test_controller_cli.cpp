// rths-controller's run plan and input errors, up to the point where it needs a CAN bus (the runs
// themselves are the HIL tests: tests/hil/).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "paths.hpp"
#include "command_runner.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using Result = rths::test::CommandResult;

Result controller(const std::string& args) { return rths::test::run_command(rths::test::kControllerExe, args); }

const std::string kModel = rths::test::source_path("examples/paper_2dof.toml");

}  // namespace

TEST_GROUP(ControllerCli) {
  rths::test::TempDir tmp{"rths_controller_cli"};
  const std::string& dir = tmp.path();
  void setup() override { CHECK_TEXT(tmp.ok(), "mkdtemp failed"); }
  std::string plan(const std::string& body) {
    std::ofstream(dir + "/plan.toml") << body;
    return dir + "/plan.toml";
  }
};

TEST(ControllerCli, ARunPlanIsReadUpToTheBus) {
  // Every setting comes from the plan; the run stops where it needs the (absent) interface.
  const std::string p = plan("model = \"" + kModel + "\"\n"
                             "can = \"rthsnone0\"\nexcitation = \"sine-sweep\"\ninterlock = \"off\"\nduration-s = 2.0\n");
  const Result r = controller("--plan '" + p + "'");
  LONGS_EQUAL(4, r.code);
  CHECK_TEXT(r.output.find("rthsnone0") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, AnUnknownPlanSettingIsNamed) {
  const std::string p = plan("model = \"" + kModel + "\"\n"
                             "excitation = \"sine-sweep\"\ninterlok = \"off\"\n");
  const Result r = controller("--plan '" + p + "'");
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("interlok") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, InterlockOnWithoutALimitIsRefusedBeforeTheBus) {
  const Result r = controller("'" + kModel + "' --excitation sine-sweep");
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("--limit") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, AMissingLimitFileIsNamed) {
  const Result r = controller("'" + kModel + "' --excitation sine-sweep --limit '" +
                                  dir + "/missing.json'");
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("missing.json") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, ALimitForAnotherTimeStepIsRefusedToArmBeforeTheBus) {
  const std::string& model = kModel;
  const std::string make = rths::test::program_command(rths::test::kAnalyzeExe) + " limit '" + model + "' --dt 0.0048828125 --margin-s 0.001 --out '" +
                           dir + "/limit.json' >/dev/null 2>&1";
  LONGS_EQUAL(0, std::system(make.c_str()));
  const Result r = controller("'" + model + "' --dt 0.00048828125 --excitation sine-sweep --can rthsnone0 --limit '" + dir + "/limit.json'");
  LONGS_EQUAL(3, r.code);  // refused to arm, with the reason; the bus was never opened
  CHECK_TEXT(r.output.find("refused to arm") != std::string::npos, r.output.c_str());
  CHECK_TEXT(r.output.find("rthsnone0") == std::string::npos, r.output.c_str());
}

// Issue 16, point 4: --dt 0 ran at the model's dt_s and --force-lsb-n -1 at the default LSB.
// Refused by name before the bus is opened (the same ranges as rths-sim, docs/cli.md).
TEST(ControllerCli, OptionValuesOutsideTheirRangeAreRefusedBeforeTheBus) {
  const std::string base = "'" + kModel + "' --can rthsnone0 --excitation sine-sweep --interlock off ";
  const std::string limit = dir + "/limit.json";
  std::ofstream(limit) << "{}";
  const std::pair<std::string, std::string> cases[] = {
      {"--dt 0", "--dt must be in [1e-06, 1] s (got 0)"},
      {"--dt 0.5", "too coarse for the sine sweep"},
      {"--scale-g 0", "--scale-g must be in (0, 10] g (got 0)"},
      {"--force-lsb-n -1", "--force-lsb-n must be in [1e-06, 1000] N (got -1)"},
      {"--displacement-lsb-m 0", "--displacement-lsb-m must be in [1e-09, 0.001] m (got 0)"},
      {"--limit '" + limit + "'", "--limit is not read with --interlock off"},
      {"--duration-s -1", "--duration-s must be in [0, 1e+06] s (got -1)"},
      {"--wait-node-s -1", "--wait-node-s must be in [0, 1e+06] s (got -1)"},
      {"--rt-priority 500", "--rt-priority must be a SCHED_FIFO priority 1..99 (got 500)"},
      {"--compensation poly:1 --compensated-delay-s -1", "--compensated-delay-s must be in [0, 1] s (got -1)"},
      // The controller's own refusal, with its reason (it said "refused the model or the settings").
      {"--stroke-limit-m -1", "the stroke limit (envelope.stroke_m) must be finite and > 0"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = controller(base + args);
    LONGS_EQUAL_TEXT(2, r.code, (args + "\n" + r.output).c_str());
    CHECK_TEXT(r.output.find(message) != std::string::npos, (args + "\n" + r.output).c_str());
    CHECK_TEXT(r.output.find("rthsnone0") == std::string::npos, r.output.c_str());  // the bus was never opened
  }
  const Result actuator = rths::test::run_command(rths::test::kActuatorExe, "'" + kModel +
                                                  "' --can rthsnone0 --excitation sine-sweep --delay-s 0.002 --force-lsb-n -1");
  LONGS_EQUAL_TEXT(2, actuator.code, actuator.output.c_str());
  CHECK_TEXT(actuator.output.find("--force-lsb-n must be in") != std::string::npos, actuator.output.c_str());
  const Result actuator_dt = rths::test::run_command(rths::test::kActuatorExe, "'" + kModel +
                                                     "' --can rthsnone0 --excitation sine-sweep --delay-s 0.002 --dt 0");
  LONGS_EQUAL_TEXT(2, actuator_dt.code, actuator_dt.output.c_str());
  CHECK_TEXT(actuator_dt.output.find("--dt must be in") != std::string::npos, actuator_dt.output.c_str());
  // The node's test-rig options, each by name (they were accepted, or blamed on the model file).
  const std::pair<std::string, std::string> node_cases[] = {
      {"--delay-s 2", "--delay-s must be in [0, 1] s (got 2)"},
      {"--noise-m -1", "--noise-m must be in [0, 1] m (got -1)"},
      {"--drop-rate 2", "--drop-rate must be in [0, 1] (got 2)"},
      {"--stuck-at -5", "--stuck-at must be in [0, 1e+06] s (got -5)"},
      {"--max-run-s -1", "--max-run-s must be in [0, 1e+06] s (got -1)"},
      {"--silence -1", "--silence S must be in [0, 1e+06] s (got -1)"},
      {"--ramp 0.01,2,1", "--ramp: T1 must be after T0 (got T0 = 2 s, T1 = 1 s)"},
      {"--sample-lead-s -1", "--sample-lead-s must be in [0, dt)"},
      {"--dynamics first:0", "--dynamics T must be in (0, 1] s (got 0)"},
      {"--dynamics second:1", "--dynamics must be none, first:T or third:T,FN,ZETA (got 'second:1')"},
  };
  for (const auto& [args, message] : node_cases) {
    const Result r = rths::test::run_command(rths::test::kActuatorExe,
                                             "'" + kModel + "' --can rthsnone0 --excitation sine-sweep " + args +
                                                 (args.rfind("--delay-s", 0) == 0 ? "" : " --delay-s 0.002"));
    LONGS_EQUAL_TEXT(2, r.code, (args + "\n" + r.output).c_str());
    CHECK_TEXT(r.output.find(message) != std::string::npos, (args + "\n" + r.output).c_str());
    CHECK_TEXT(r.output.find("rthsnone0") == std::string::npos, r.output.c_str());
  }
}

// rths-actuator's servo comes from the model's [actuator]; --dynamics overrides it and says so,
// before the bus is opened (here it does not exist: exit 4).
TEST(ControllerCli, TheActuatorNodeSaysWhenDynamicsOverrideTheModelsActuator) {
  rths::test::TempDir models;
  const std::string model = models.write(
      "servo.toml", rths::test::read_file(kModel) + "\n[actuator]\ndynamics = \"first-order\"\ntime_constant_s = 0.005\n");
  const Result r = rths::test::run_command(rths::test::kActuatorExe, "'" + model +
                                                                         "' --can rthsnone0 --excitation sine-sweep --delay-s 0.002 --dynamics none");
  LONGS_EQUAL_TEXT(4, r.code, r.output.c_str());
  CHECK_TEXT(r.err.find("rths-actuator: --dynamics none overrides the model file's [actuator] table") != std::string::npos, r.output.c_str());
  const Result plain = rths::test::run_command(rths::test::kActuatorExe,
                                               "'" + model + "' --can rthsnone0 --excitation sine-sweep --delay-s 0.002");
  LONGS_EQUAL_TEXT(4, plain.code, plain.output.c_str());
  CHECK_TEXT(plain.err.find("overrides") == std::string::npos, plain.output.c_str());
}
