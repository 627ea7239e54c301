#pragma once
// Runs one of the project's programs as a user would (through the shell) and captures its exit
// code and everything it printed, for the *Cli test groups.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace rths::test {

// The emulator that runs the target's programs when the tests were cross-built (e.g. qemu-aarch64
// for the aarch64-linux preset: the kernel here cannot run them directly); empty on a native build.
inline constexpr const char* kProgramEmulator = RTHS_TEST_EMULATOR;

// The shell words that run program `exe`: the emulator, if any, then the quoted path.
inline std::string program_command(const std::string& exe) {
  const std::string quoted = "'" + exe + "'";
  return kProgramEmulator[0] == '\0' ? quoted : std::string(kProgramEmulator) + " " + quoted;
}

struct CommandResult {
  int code = -1;        // the exit code; -1 when the program did not exit normally
  std::string output;   // standard output, then standard error
};

// `exe` and `args` go to the shell as they are (quote paths in args). `scratch_dir` receives the
// captured streams (out.txt, err.txt).
inline CommandResult run_command(const std::string& exe, const std::string& args, const std::string& scratch_dir) {
  const std::string cmd = program_command(exe) + " " + args + " >'" + scratch_dir + "/out.txt' 2>'" + scratch_dir + "/err.txt'";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  for (const char* name : {"/out.txt", "/err.txt"}) {  // one stream each: an empty file would fail the other
    std::ifstream in(scratch_dir + name);
    std::stringstream ss;
    ss << in.rdbuf();
    r.output += ss.str();
  }
  return r;
}

}  // namespace rths::test
