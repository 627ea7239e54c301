#pragma once
// Runs one of the project's programs as a user would and captures its exit code, its standard
// output and its standard error: the one process runner of the unit tests (the CLI groups).
//   run_program({exe, args...}, cwd)   fork/exec, no shell: every argument reaches the program as is
//   run_command(exe, "shell words")    the same through /bin/sh -c, for arguments written as a
//                                      user types them (quote paths)
// A cross-built test runs the program through the emulator that ctest uses (kProgramEmulator).

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "paths.hpp"

namespace rths::test {


struct CommandResult {
  int code = -1;       // the exit code; 128 + the signal if one killed it; -1 if it could not run
  std::string out;     // standard output
  std::string err;     // standard error
  std::string output;  // out, then err
};

// "exit N", then both streams: the text for a failed check.
inline std::string describe(const CommandResult& r) {
  return "exit " + std::to_string(r.code) + "\nstdout:\n" + r.out + "\nstderr:\n" + r.err;
}

namespace detail {
inline std::string read_back(std::FILE* f) {
  std::string s;
  std::rewind(f);
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}
}  // namespace detail

namespace detail {
// Runs argv[0] (looked up on PATH) with the rest as its arguments, in `cwd` (empty: this process's
// directory). The streams go to anonymous temporary files, so no pipe can fill up and block the
// child; they are read back once it has exited. Cost: one fork and exec.
inline CommandResult spawn(std::vector<std::string> args, const std::string& cwd) {
  CommandResult r;
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  if (out == nullptr || err == nullptr || args.empty()) {
    if (out) std::fclose(out);
    if (err) std::fclose(err);
    r.err = "run_program: no temporary file for the streams, or nothing to run";
    r.output = r.err;
    return r;
  }
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: async-signal-safe calls only.
    if (::dup2(::fileno(out), 1) < 0 || ::dup2(::fileno(err), 2) < 0 || (!cwd.empty() && ::chdir(cwd.c_str()) != 0))
      ::_exit(126);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid > 0) {
    int st = 0;
    pid_t w = -1;
    do {
      w = ::waitpid(pid, &st, 0);
    } while (w < 0 && errno == EINTR);
    if (w == pid) r.code = WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
    r.out = read_back(out);
    r.err = read_back(err);
  } else {
    r.err = "run_program: fork() failed";
  }
  std::fclose(out);
  std::fclose(err);
  r.output = r.out + r.err;
  return r;
}
}  // namespace detail

// The program args[0] with the rest as its arguments, in `cwd` (empty: this process's directory).
inline CommandResult run_program(std::vector<std::string> args, const std::string& cwd = "") {
  if (kProgramEmulator[0] != '\0') args.insert(args.begin(), kProgramEmulator);
  return detail::spawn(std::move(args), cwd);
}

// The shell words that run program `exe`: the emulator, if any, then the quoted path.
inline std::string program_command(const std::string& exe) {
  const std::string quoted = "'" + exe + "'";
  return kProgramEmulator[0] == '\0' ? quoted : std::string(kProgramEmulator) + " " + quoted;
}

// `exe`, then `args` as the shell reads them, in this process's directory.
inline CommandResult run_command(const std::string& exe, const std::string& args) {
  return detail::spawn({"/bin/sh", "-c", program_command(exe) + " " + args}, "");
}

}  // namespace rths::test
