// rths-controller's run plan and input errors, up to the point where it needs a CAN bus (the runs
// themselves are the HIL tests: tests/hil/).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
