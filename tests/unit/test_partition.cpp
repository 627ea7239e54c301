// The one rule of which partitions a rig can run (rths/model/partition.hpp), and that every
// program applies it with the same message: the model reader, the analysis library (single- and
// multi-rate), the controller's configure(), rths-analyze critical-delay and limit, rths-sim and
// rths-actuator.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis_test_support.hpp"
#include "command_runner.hpp"
#include "frame_matrices.hpp"
#include "model_file.hpp"
#include "multi_rate.hpp"
#include "rths/control/controller.hpp"
#include "rths/model/partition.hpp"
#include "test_files.hpp"

// CppUTest last: its leak-detecting operator new macro must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using rths::model::PartitionError;
using rths::model::Story;
using rths::model::Substructure;

namespace {

// Issue 17's frame: 5 stories of 1 kg, 1500 N/m, 5 %; story 2 physical. With the default floor
// ownership floor 2 is physical and numerical story 3 rests on it; as a tested column
// (floor = "numerical" on story 2) it runs.
std::string five_storey(bool tested_column) {
  std::string s = "[model]\nname = \"five\"\n[integration]\nlambda = 4.0\ndt_s = 0.00048828125\n";
  for (int i = 1; i <= 5; ++i) {
    s += "[[story]]\nmass_kg = 1.0\nstiffness_N_per_m = 1500.0\ndamping_ratio = 0.05\nsubstructure = \"";
    s += i == 2 ? "physical\"\n" : "numerical\"\n";
    if (i == 2 && tested_column) s += "floor = \"numerical\"\n";
  }
  return s;
}

const char* const kStory3OnFloor2 =
    "numerical story 3 rests on physical floor 2: no rig can apply the numerical story's force to the specimen "
    "without an actuator (make story 3 physical too, or floor 2 numerical with floor = \"numerical\" on story 2: "
    "a tested column)";

std::string message_of(const rths::model::PartitionCheck& c) {
  char buf[320];
  return rths::model::describe(c, buf, sizeof buf);
}

}  // namespace

TEST_GROUP(PartitionRule){};

TEST(PartitionRule, FramesARigCanRunPass) {
  using rths::test::shear_frame;
  const std::vector<std::pair<std::vector<Story>, std::size_t>> runnable = {
      {rths::test::paper_2dof(), 1},        // top story physical
      {shear_frame({3, 4}, 5), 1},          // a physical top block of two stories
      {shear_frame({1}, 5, {1}), 1},        // a tested column between numerical floors
      {shear_frame({0}, 3, {0}), 1},        // a tested column on the ground
      {shear_frame({1, 3}, 4, {1}), 2},     // a column and a physical top story: two actuators
  };
  for (const auto& [stories, interfaces] : runnable) {
    const auto c = rths::model::check_partition(stories.data(), stories.size());
    CHECK_TRUE_TEXT(c.ok(), message_of(c).c_str());
    UNSIGNED_LONGS_EQUAL(interfaces, rths::model::interface_count(stories.data(), stories.size()));
  }
}

TEST(PartitionRule, EveryBrokenRuleNamesTheStoryAndTheFloor) {
  using rths::test::shear_frame;
  const auto on = shear_frame({1}, 5);  // story 3 on physical floor 2
  auto c = rths::model::check_partition(on.data(), on.size());
  CHECK_TRUE(c.error == PartitionError::numerical_story_on_physical_floor);
  UNSIGNED_LONGS_EQUAL(3, c.story);
  UNSIGNED_LONGS_EQUAL(2, c.floor);
  STRCMP_EQUAL(kStory3OnFloor2, message_of(c).c_str());

  auto under = shear_frame({}, 3);  // numerical story 2 carrying a physical floor under a physical story 3
  under[1].mass_from = Substructure::physical;
  under[2].force_from = under[2].mass_from = Substructure::physical;
  c = rths::model::check_partition(under.data(), under.size());
  CHECK_TRUE(c.error == PartitionError::numerical_story_under_physical_floor);
  UNSIGNED_LONGS_EQUAL(2, c.story);
  UNSIGNED_LONGS_EQUAL(2, c.floor);
  STRCMP_CONTAINS("numerical story 2 carries physical floor 2", message_of(c).c_str());

  const auto none = shear_frame({}, 2);
  CHECK_TRUE(rths::model::check_partition(none.data(), none.size()).error == PartitionError::no_interface);
  CHECK_TRUE(rths::model::check_partition(none.data(), 0).error == PartitionError::no_story);
  // A buffer too short is cut, never overrun, and still terminated.
  char tiny[8];
  rths::model::describe(rths::model::check_partition(on.data(), on.size()), tiny, sizeof tiny);
  STRCMP_EQUAL("numeric", tiny);
}

TEST(PartitionRule, TheLibrariesAndTheControllerRefuseWithTheSameMessage) {
  const auto on = rths::test::shear_frame({1}, 5);
  const std::string expected = std::string("stories: ") + kStory3OnFloor2;
  try {
    (void)rths::analysis::assemble_frame(on);
    FAIL("assemble_frame accepted a frame no rig can run");
  } catch (const std::invalid_argument& e) {
    STRCMP_EQUAL(expected.c_str(), e.what());
  }
  try {
    (void)rths::analysis::multi_rate_spectral_radius(on, rths::analysis::MultiRateLoop{}, 0.0);
    FAIL("the multi-rate analysis accepted a frame no rig can run");
  } catch (const std::invalid_argument& e) {
    STRCMP_EQUAL(expected.c_str(), e.what());
  }
  // The controller: 4 numerical floors, one actuator (the sizes the frame would have).
  auto ctl = std::make_unique<rths::control::Controller<4, 1, double>>();
  CHECK_TRUE(ctl->configure(on.data(), on.size(), 1.0 / 2048, 4.0, {}) == rths::control::ConfigureStatus::bad_model);
  CHECK_TRUE(ctl->build_result() == rths::control::BuildResult::not_runnable);
  STRCMP_EQUAL(kStory3OnFloor2, message_of(ctl->partition_check()).c_str());
}

TEST(PartitionRule, EveryProgramRefusesTheFrameByStoryAndFloorAndRunsItAsATestedColumn) {
  rths::test::TempDir dir;
  const std::string bad = dir.write("five.toml", five_storey(false));
  const std::string column = dir.write("column.toml", five_storey(true));
  const std::string where = bad + ":16:1: ";  // story 3's [[story]] header
  using rths::test::run_command;
  const std::vector<std::pair<const char*, std::string>> programs = {
      {rths::test::kAnalyzeExe, "critical-delay '" + bad + "'"},
      {rths::test::kAnalyzeExe, "limit '" + bad + "' --margin-s 0.001 --out '" + dir.file("l.json") + "'"},
      {rths::test::kSimExe, "emulate '" + bad + "' --mode rig --excitation sine-sweep --delay-s 0.001 --interlock off --out '" +
                                dir.file("run") + "'"},
      {rths::test::kActuatorExe, "'" + bad + "' --excitation sine-sweep --delay-s 0.001 --can vcan-none"},
      {rths::test::kControllerExe, "'" + bad + "' --excitation sine-sweep --interlock off --can vcan-none"},
  };
  for (const auto& [exe, args] : programs) {
    const auto r = run_command(exe, args);
    LONGS_EQUAL_TEXT(2, r.code, rths::test::describe(r).c_str());
    STRCMP_CONTAINS_TEXT((where + kStory3OnFloor2).c_str(), r.err.c_str(), args.c_str());
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("l.json")));
  const auto ok = run_command(rths::test::kAnalyzeExe, "critical-delay '" + column + "' --json");
  LONGS_EQUAL_TEXT(0, ok.code, rths::test::describe(ok).c_str());
  STRCMP_CONTAINS("\"tau_cr_s\": 0.00587", ok.out.c_str());  // discrete-exact 5.87 ms (issue 17)
  const auto run = run_command(rths::test::kSimExe, "emulate '" + column +
                                                        "' --mode rig --excitation sine-sweep --delay-s 0.002 --interlock off --out '" +
                                                        dir.file("col") + "' --json");
  LONGS_EQUAL_TEXT(0, run.code, rths::test::describe(run).c_str());
  STRCMP_CONTAINS("\"final_state\": \"COMPLETED\"", run.out.c_str());
}
