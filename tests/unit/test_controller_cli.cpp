// rths-controller's run plan and input errors, up to the point where it needs a CAN bus (the runs
// themselves are the HIL tests: tests/hil/).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "command_runner.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using Result = rths::test::CommandResult;

Result controller(const std::string& args, const std::string& dir) { return rths::test::run_command(RTHS_CONTROLLER_EXE, args, dir); }

}  // namespace

TEST_GROUP(ControllerCli) {
  std::string dir;
  void setup() override {
    char tmpl[] = "/tmp/rths_controller_cli_XXXXXX";
    dir = mkdtemp(tmpl);
  }
  void teardown() override { std::filesystem::remove_all(dir); }
  std::string plan(const std::string& body) {
    std::ofstream(dir + "/plan.toml") << body;
    return dir + "/plan.toml";
  }
};

TEST(ControllerCli, ARunPlanIsReadUpToTheBus) {
  // Every setting comes from the plan; the run stops where it needs the (absent) interface.
  const std::string p = plan(std::string("model = \"") + RTHS_SOURCE_DIR + "/examples/paper_2dof.toml\"\n"
                             "can = \"rthsnone0\"\nexcitation = \"sine-sweep\"\ninterlock = \"off\"\nduration-s = 2.0\n");
  const Result r = controller("--plan '" + p + "'", dir);
  LONGS_EQUAL(4, r.code);
  CHECK_TEXT(r.output.find("rthsnone0") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, AnUnknownPlanSettingIsNamed) {
  const std::string p = plan(std::string("model = \"") + RTHS_SOURCE_DIR + "/examples/paper_2dof.toml\"\n"
                             "excitation = \"sine-sweep\"\ninterlok = \"off\"\n");
  const Result r = controller("--plan '" + p + "'", dir);
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("interlok") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, InterlockOnWithoutALimitIsRefusedBeforeTheBus) {
  const Result r = controller(std::string("'") + RTHS_SOURCE_DIR + "/examples/paper_2dof.toml' --excitation sine-sweep", dir);
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("--limit") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, AMissingLimitFileIsNamed) {
  const Result r = controller(std::string("'") + RTHS_SOURCE_DIR + "/examples/paper_2dof.toml' --excitation sine-sweep --limit '" +
                                  dir + "/missing.json'",
                              dir);
  LONGS_EQUAL(2, r.code);
  CHECK_TEXT(r.output.find("missing.json") != std::string::npos, r.output.c_str());
}

TEST(ControllerCli, ALimitForAnotherTimeStepIsRefusedToArmBeforeTheBus) {
  const std::string model = std::string(RTHS_SOURCE_DIR) + "/examples/paper_2dof.toml";
  const std::string make = rths::test::program_command(RTHS_ANALYZE_EXE) + " limit '" + model + "' --dt 0.0048828125 --margin-s 0.001 --out '" +
                           dir + "/limit.json' >/dev/null 2>&1";
  LONGS_EQUAL(0, std::system(make.c_str()));
  const Result r = controller("'" + model + "' --dt 0.00048828125 --excitation sine-sweep --can rthsnone0 --limit '" + dir + "/limit.json'", dir);
  LONGS_EQUAL(3, r.code);  // refused to arm, with the reason; the bus was never opened
  CHECK_TEXT(r.output.find("refused to arm") != std::string::npos, r.output.c_str());
  CHECK_TEXT(r.output.find("rthsnone0") == std::string::npos, r.output.c_str());
}
