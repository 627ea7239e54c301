// What every program keeps (issue 18, point 3): `--version` ("NAME VERSION", exit 0, whatever else
// is required), the exit codes in every `--help`, and the three provenance keys tool,
// tool_version and model_sha256 in every JSON document the programs write on the host (the rig
// programs' summaries are checked over vcan by hil.paper_cases). The model's hash is the one the
// limit artifact binds.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_runner.hpp"
#include "model_file.hpp"
#include "paths.hpp"
#include "rths/version.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using rths::test::CommandResult;

struct Program {
  const char* name;
  const char* exe;
};

std::vector<Program> programs() {
  return {{"rths-analyze", rths::test::kAnalyzeExe}, {"rths-sim", rths::test::kSimExe}, {"rths-log", rths::test::kLogExe},
          {"rths-controller", rths::test::kControllerExe}, {"rths-actuator", rths::test::kActuatorExe}};
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

void check_provenance(const nlohmann::json& j, const char* tool, const std::string& sha, const std::string& what) {
  CHECK_TEXT(j.is_object(), what.c_str());
  CHECK_TEXT(j.contains("tool") && j["tool"] == tool, (what + ": tool").c_str());
  CHECK_TEXT(j.contains("tool_version") && j["tool_version"] == rths::kVersion, (what + ": tool_version").c_str());
  CHECK_TEXT(j.contains("model_sha256") && j["model_sha256"] == sha, (what + ": model_sha256").c_str());
}

}  // namespace

TEST_GROUP(Conventions) {
  rths::test::TempDir tmp{"rths_conventions"};
  const std::string& dir = tmp.path();
  void setup() override { CHECK_TEXT(tmp.ok(), "mkdtemp failed"); }
};

TEST(Conventions, EveryProgramAnswersVersionAndListsItsExitCodes) {
  for (const Program& p : programs()) {
    const CommandResult v = rths::test::run_command(p.exe, "--version");
    LONGS_EQUAL_TEXT(0, v.code, (std::string(p.name) + "\n" + rths::test::describe(v)).c_str());
    STRCMP_EQUAL((std::string(p.name) + " " + rths::kVersion + "\n").c_str(), v.out.c_str());
    const CommandResult h = rths::test::run_command(p.exe, "--help");
    LONGS_EQUAL_TEXT(0, h.code, p.name);
    STRCMP_CONTAINS("Exit codes: 0 ", h.out.c_str());
    STRCMP_CONTAINS("2 bad input", h.out.c_str());
  }
}

TEST(Conventions, EveryJsonCarriesToolVersionAndModelHash) {
  const std::string model = rths::test::source_path("examples/paper_2dof.toml");
  const std::string sha = rths::analysis::model_sha256_hex(rths::analysis::load_model_file(model));
  const std::string m = "'" + model + "'";
  struct Doc {
    std::string args;
    const char* what;
  };
  const std::vector<Doc> analyze = {
      {"critical-delay " + m + " --json", "critical-delay"},
      {"critical-delay " + m + " --dt 0.00048828125 --substeps 10 --json", "critical-delay --substeps"},
      {"critical-delay " + m + " --dt 0.00048828125 --compensation poly:1 --compensated-delay-s 0.008 --json",
       "critical-delay --compensation"},
      {"design " + m + " --target-tau-s 0.005 --json", "design"},
      {"partition " + m + " --json", "partition"},
      {"uncertainty " + m + " --vary story2.stiffness=normal:1:0.1 --samples 20 --json", "uncertainty"},
  };
  for (const Doc& d : analyze) {
    const CommandResult r = rths::test::run_command(rths::test::kAnalyzeExe, d.args);
    LONGS_EQUAL_TEXT(0, r.code, rths::test::describe(r).c_str());
    check_provenance(nlohmann::json::parse(r.out), "rths-analyze", sha, d.what);
  }
  const CommandResult lim =
      rths::test::run_command(rths::test::kAnalyzeExe, "limit " + m + " --margin-s 0.0005 --out '" + dir + "/limit.json'");
  LONGS_EQUAL_TEXT(0, lim.code, rths::test::describe(lim).c_str());
  check_provenance(read_json(dir + "/limit.json"), "rths-analyze", sha, "limit");
  const CommandResult loc = rths::test::run_command(rths::test::kAnalyzeExe, "locus " + m + " --out '" + dir + "/locus'");
  LONGS_EQUAL_TEXT(0, loc.code, rths::test::describe(loc).c_str());
  check_provenance(read_json(dir + "/locus/critical_delay.json"), "rths-analyze", sha, "locus critical_delay.json");

  const CommandResult sim = rths::test::run_command(
      rths::test::kSimExe, "emulate " + m + " --excitation sine-sweep --delay-s 0.002 --mode bus --interlock off --dt 0.00048828125 "
                           "--force-lsb-n 0.002 --displacement-lsb-m 0.000002 --can-log '" + dir + "/bus.log' --out '" + dir +
                           "/run' --json");
  LONGS_EQUAL_TEXT(0, sim.code, rths::test::describe(sim).c_str());
  check_provenance(nlohmann::json::parse(sim.out), "rths-sim", sha, "rths-sim --json");
  check_provenance(read_json(dir + "/run/summary.json"), "rths-sim", sha, "summary.json");
  check_provenance(read_json(dir + "/bus.log.json"), "rths-sim", sha, "the log's sidecar");
  const CommandResult log = rths::test::run_command(rths::test::kLogExe, "summary --json '" + dir + "/bus.log'");
  LONGS_EQUAL_TEXT(0, log.code, rths::test::describe(log).c_str());
  check_provenance(nlohmann::json::parse(log.out), "rths-log", sha, "rths-log summary");
}

// Every program that reads a model takes --set PATH=VALUE and "-" for the model on standard input
// (issue 18, point 5): a bad setting is refused by each with exit 2 and the setting named, before
// anything else is opened (no CAN interface needed); a good one changes the model's hash as the
// edited file would.
TEST(Conventions, EveryProgramReadingAModelTakesSetAndStandardInput) {
  const std::string model = rths::test::source_path("examples/paper_2dof.toml");
  const std::string m = "'" + model + "'";
  const std::vector<std::pair<const char*, std::string>> readers = {
      {rths::test::kAnalyzeExe, "critical-delay " + m},
      {rths::test::kAnalyzeExe, "limit " + m + " --margin-s 0.0005 --out '" + dir + "/never.json'"},
      {rths::test::kAnalyzeExe, "locus " + m + " --out '" + dir + "/never'"},
      {rths::test::kAnalyzeExe, "chart " + m + " --out '" + dir + "/never'"},
      {rths::test::kAnalyzeExe, "design " + m + " --target-tau-s 0.005"},
      {rths::test::kAnalyzeExe, "partition " + m + " --out '" + dir + "/never'"},
      {rths::test::kAnalyzeExe, "uncertainty " + m + " --vary story1.mass=normal:1:0.1 --out '" + dir + "/never'"},
      {rths::test::kSimExe, "emulate " + m + " --excitation sine-sweep --delay-s 0.002 --out '" + dir + "/never'"},
      {rths::test::kControllerExe, m + " --can vcan-none --excitation sine-sweep"},
      {rths::test::kActuatorExe, m + " --can vcan-none --excitation sine-sweep --delay-s 0.002"},
  };
  for (const auto& [exe, args] : readers) {
    const CommandResult r = rths::test::run_command(exe, args + " --set 'story[3].mass_kg=2'");
    LONGS_EQUAL_TEXT(2, r.code, (args + "\n" + rths::test::describe(r)).c_str());
    STRCMP_CONTAINS("--set story[3].mass_kg=2: story[3]: the model has 2 [[story]] tables", r.err.c_str());
    CHECK_FALSE(std::filesystem::exists(dir + "/never.json") || std::filesystem::exists(dir + "/never"));
  }

  // "-": the same answer as the file, the source named <stdin>; --set on it as on the file.
  const CommandResult file = rths::test::run_command(rths::test::kAnalyzeExe, "critical-delay " + m + " --json --set 'story[2].mass_kg=2'");
  const CommandResult piped = rths::test::run_command(rths::test::kAnalyzeExe, "critical-delay - --json --set 'story[2].mass_kg=2' < " + m);
  LONGS_EQUAL_TEXT(0, file.code, rths::test::describe(file).c_str());
  LONGS_EQUAL_TEXT(0, piped.code, rths::test::describe(piped).c_str());
  nlohmann::json a = nlohmann::json::parse(file.out), b = nlohmann::json::parse(piped.out);
  CHECK_TRUE(a["results"] == b["results"]);
  CHECK_TRUE(a["model_sha256"] == b["model_sha256"]);
  STRCMP_EQUAL("<stdin>", b["model"]["source"].get<std::string>().c_str());
  const std::string plain = rths::analysis::model_sha256_hex(rths::analysis::load_model_file(model));
  CHECK_TRUE(a["model_sha256"] != plain);
  const CommandResult sim = rths::test::run_command(
      rths::test::kSimExe, "emulate - --excitation sine-sweep --delay-s 0.002 --out '" + dir + "/run' --json < " + m);
  LONGS_EQUAL_TEXT(0, sim.code, rths::test::describe(sim).c_str());
  CHECK_TRUE(nlohmann::json::parse(sim.out)["model_sha256"] == plain);
}
