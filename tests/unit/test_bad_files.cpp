// Bad input files, through every program that reads them as a user runs it (issue 6, docs/safety.md
// "Bad input files"): each must end with a non-zero exit, a message that names the file and what is
// wrong, and no output file of the run left behind (not even an empty or partial one).

#include <sys/stat.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "paths.hpp"
#include "command_runner.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;
using Result = rths::test::CommandResult;

const std::string kModel = rths::test::source_path("examples/paper_2dof.toml");
const std::string kOtherModel = rths::test::source_path("examples/experiment_frame.toml");

using rths::test::read_file;

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

TEST_GROUP(BadFiles) {
  rths::test::TempDir tmp{"rths_bad_files"};
  const std::string& dir = tmp.path();
  std::string out;  // where the programs are told to write; must stay empty
  void setup() override {
    CHECK_TEXT(tmp.ok(), "mkdtemp failed");
    out = dir + "/out";
    fs::create_directory(out);
  }

  // Every output option of the three run programs, pointing into `out`.
  std::string sim_outputs() const { return "--out '" + out + "/run'"; }
  std::string controller_outputs() const {
    return "--log '" + out + "/c.log' --json '" + out + "/c.json' --history '" + out + "/c.csv'";
  }
  std::string actuator_outputs() const { return "--log '" + out + "/a.log' --json '" + out + "/a.json'"; }

  Result run_exe(const char* exe, const std::string& args) const { return rths::test::run_command(exe, args); }

  // The run failed with `code`, said `what` about `file`, and left nothing in `out`.
  void check_refused(const Result& r, int code, const std::string& file, const std::string& what, const char* at, int line) {
    LONGS_EQUAL_LOCATION(code, r.code, r.output.c_str(), at, line);
    CHECK_TRUE_LOCATION(r.output.find(file) != std::string::npos, "CHECK", "file named", r.output.c_str(), at, line);
    CHECK_TRUE_LOCATION(r.output.find(what) != std::string::npos, "CHECK", what.c_str(), r.output.c_str(), at, line);
    CHECK_TRUE_LOCATION(fs::is_empty(out), "CHECK", "no output", "an output file was left behind", at, line);
  }

  std::string limit_for(const std::string& model, const std::string& name) const {
    const std::string path = dir + "/" + name;
    const std::string cmd = rths::test::program_command(rths::test::kAnalyzeExe) + " limit '" + model + "' --margin-s 0.001 --out '" + path + "' >/dev/null 2>&1";
    LONGS_EQUAL(0, std::system(cmd.c_str()));
    return path;
  }
};
#define CHECK_REFUSED(r, code, file, what) check_refused(r, code, file, what, __FILE__, __LINE__)

TEST(BadFiles, LimitArtifactTruncatedCorruptedOrForAnotherModel) {
  const std::string good = limit_for(kModel, "good.json");
  const std::string text = read_file(good);
  const std::string truncated = dir + "/truncated.json", corrupted = dir + "/corrupted.json", tau = dir + "/tau.json";
  write(truncated, text.substr(0, text.size() / 2));
  // One digit of a sealed value changed: still valid JSON, no longer what rths-analyze sealed.
  const auto edit_digit = [&text](const std::string& key) {
    std::size_t at = text.find("\n  \"" + key + "\": ") + key.size() + 9;  // the top-level key (indented by 2)
    while (text[at] < '0' || text[at] > '9') ++at;  // a digit after the first two characters
    std::string edited = text;
    edited[at] = edited[at] == '9' ? '1' : static_cast<char>(edited[at] + 1);
    return edited;
  };
  write(corrupted, edit_digit("omega_cr_rad_s"));
  // tau_cr_s: it now disagrees with trip_threshold_s, which the reader refuses first (issue 16).
  write(tau, edit_digit("tau_cr_s"));
  const std::string other = limit_for(kOtherModel, "other_model.json");

  const std::string sim = "emulate '" + kModel + "' --excitation sine-sweep --delay-s 0.002 --mode rig --interlock on --limit ";
  const std::string ctl = "'" + kModel + "' --can rthsnone0 --excitation sine-sweep --limit ";
  // Refusing to arm is exit 3 for rths-controller; rths-sim has one code for every bad input, 2.
  for (const auto& [exe, args, outputs, refused] :
       {std::tuple{rths::test::kSimExe, sim, sim_outputs(), 2}, std::tuple{rths::test::kControllerExe, ctl, controller_outputs(), 3}}) {
    CHECK_REFUSED(run_exe(exe, args + "'" + truncated + "' " + outputs), 2, "truncated.json", "not valid JSON");
    CHECK_REFUSED(run_exe(exe, args + "'" + corrupted + "' " + outputs), refused, "corrupted.json", "integrity digest does not match");
    CHECK_REFUSED(run_exe(exe, args + "'" + tau + "' " + outputs), 2, "tau.json", "key 'trip_threshold_s' is ");
    CHECK_REFUSED(run_exe(exe, args + "'" + other + "' " + outputs), refused, "other_model.json", "different structural model");
  }
}

TEST(BadFiles, ModelWithNanNegativeOrMissingValues) {
  const std::string text = read_file(kModel);
  const std::string nan = dir + "/nan.toml", negative = dir + "/negative.toml", missing = dir + "/missing.toml";
  write(nan, replace_once(text, "mass_kg = 1.0", "mass_kg = nan"));
  write(negative, replace_once(text, "mass_kg = 1.0", "mass_kg = -1.0"));
  write(missing, replace_once(text, "mass_kg = 1.0", ""));
  CHECK_TRUE(read_file(nan) != text);  // the edits hit

  const std::string sim_args = " --excitation sine-sweep --delay-s 0.002 --interlock off " + sim_outputs();
  const std::string ctl_args = " --can rthsnone0 --excitation sine-sweep --interlock off " + controller_outputs();
  const std::string act_args = " --can rthsnone0 --excitation sine-sweep --delay-s 0.002 " + actuator_outputs();
  const std::string ana_args = " --margin-s 0.001 --out '" + out + "/limit.json'";
  for (const auto& [file, what] : {std::pair{nan, std::string("mass_kg")}, std::pair{negative, std::string("mass_kg")},
                                   std::pair{missing, std::string("mass_kg")}}) {
    const std::string name = fs::path(file).filename().string();
    CHECK_REFUSED(run_exe(rths::test::kAnalyzeExe, "limit '" + file + "'" + ana_args), 2, name, what);
    CHECK_REFUSED(run_exe(rths::test::kSimExe, "emulate '" + file + "'" + sim_args), 2, name, what);
    CHECK_REFUSED(run_exe(rths::test::kControllerExe, "'" + file + "'" + ctl_args), 2, name, what);
    CHECK_REFUSED(run_exe(rths::test::kActuatorExe, "'" + file + "'" + act_args), 2, name, what);
  }
}

TEST(BadFiles, GroundMotionBadHeaderNonMonotonicOrTooFine) {
  const std::string header = dir + "/header.csv", backwards = dir + "/backwards.csv", fine = dir + "/fine.csv";
  write(header, "time,accel\n0,0\n0.02,0.1\n");
  write(backwards, "time_s,accel_g\n0,0\n0.02,0.1\n0.01,0.2\n");
  // Sampled at 0.1 ms, finer than the 1/2048 s tick: the run would skip samples.
  std::string rows = "time_s,accel_g\n";
  for (int i = 0; i < 100; ++i) rows += std::to_string(i * 1e-4) + ",0.01\n";
  write(fine, rows);

  const std::string tick = " --dt 0.00048828125";
  for (const auto& [file, what] : {std::pair{header, std::string("header.csv:1: bad header")},
                                   std::pair{backwards, std::string("backwards.csv:4: time 0.01 s is not after")},
                                   std::pair{fine, std::string("more finely than the run's tick")}}) {
    const std::string name = fs::path(file).filename().string();
    CHECK_REFUSED(run_exe(rths::test::kSimExe, "emulate '" + kModel + "' --excitation '" + file + "' --delay-s 0.002 --interlock off" + tick + " " + sim_outputs()), 2, name, what);
    CHECK_REFUSED(run_exe(rths::test::kControllerExe, "'" + kModel + "' --can rthsnone0 --interlock off --excitation '" + file + "'" + tick + " " + controller_outputs()), 2, name, what);
    CHECK_REFUSED(run_exe(rths::test::kActuatorExe, "'" + kModel + "' --can rthsnone0 --delay-s 0.002 --excitation '" + file + "'" + tick + " " + actuator_outputs()), 2, name, what);
  }
}

// Issue 16: a duplicate key (a fake "margin_s": 0.0 before the real one), an unknown key, and
// model or limit files that are no regular file (/dev/zero ran 30 s into bad_alloc, a FIFO hung)
// or larger than 16 MiB, through every program that reads them.
TEST(BadFiles, LimitWithADuplicateOrUnknownKeyAndFilesThatAreNotSmallRegularFiles) {
  const std::string good = limit_for(kModel, "good.json");
  const std::string text = read_file(good);
  const std::string duplicate = dir + "/duplicate.json", unknown = dir + "/unknown.json", fifo = dir + "/fifo",
                    big = dir + "/big";
  write(duplicate, "{\n  \"margin_s\": 0.0," + text.substr(1));
  write(unknown, "{\n  \"trip_threshold_ms\": 0.0," + text.substr(1));
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  write(big, "");
  fs::resize_file(big, (std::uintmax_t{16} << 20) + 1);  // sparse: costs no disk

  const std::string sim = "emulate '" + kModel + "' --excitation sine-sweep --delay-s 0.002 --mode rig --limit ";
  const std::string ctl = "'" + kModel + "' --can rthsnone0 --excitation sine-sweep --limit ";
  for (const auto& [exe, args, outputs] : {std::tuple{rths::test::kSimExe, sim, sim_outputs()},
                                           std::tuple{rths::test::kControllerExe, ctl, controller_outputs()}}) {
    CHECK_REFUSED(run_exe(exe, args + "'" + duplicate + "' " + outputs), 2, "duplicate.json", "key 'margin_s' appears twice");
    CHECK_REFUSED(run_exe(exe, args + "'" + unknown + "' " + outputs), 2, "unknown.json", "unknown key 'trip_threshold_ms'");
    CHECK_REFUSED(run_exe(exe, args + "/dev/zero " + outputs), 2, "/dev/zero", "cannot read the file: it is a character device");
    CHECK_REFUSED(run_exe(exe, args + "'" + fifo + "' " + outputs), 2, "fifo", "it is a FIFO (named pipe), not a regular file");
    CHECK_REFUSED(run_exe(exe, args + "'" + big + "' " + outputs), 2, "big", "it is 16777217 bytes, over the limit of 16777216 bytes");
  }

  const std::string sim_args = " --excitation sine-sweep --delay-s 0.002 " + sim_outputs();
  const std::string ctl_args = " --can rthsnone0 --excitation sine-sweep --interlock off " + controller_outputs();
  const std::string act_args = " --can rthsnone0 --excitation sine-sweep --delay-s 0.002 " + actuator_outputs();
  const std::string ana_args = " --margin-s 0.001 --out '" + out + "/limit.json'";
  for (const auto& [file, what] : {std::pair{std::string("/dev/zero"), std::string("cannot read model file: it is a character device")},
                                   std::pair{fifo, std::string("cannot read model file: it is a FIFO")},
                                   std::pair{big, std::string("cannot read model file: it is 16777217 bytes")}}) {
    CHECK_REFUSED(run_exe(rths::test::kAnalyzeExe, "limit '" + file + "'" + ana_args), 2, file, what);
    CHECK_REFUSED(run_exe(rths::test::kSimExe, "emulate '" + file + "'" + sim_args), 2, file, what);
    CHECK_REFUSED(run_exe(rths::test::kControllerExe, "'" + file + "'" + ctl_args), 2, file, what);
    CHECK_REFUSED(run_exe(rths::test::kActuatorExe, "'" + file + "'" + act_args), 2, file, what);
  }
}
