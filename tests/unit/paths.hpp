#pragma once
// Where the tests find the source tree, the project's data and the programs they start. The paths
// are compiled into paths.cpp alone (tests/CMakeLists.txt), so no other test file holds a path
// of this checkout: a fresh clone elsewhere compiles them to the same objects (ccache hits).
#include <string>

namespace rths::test {

extern const char* const kSourceDir;            // the checkout
extern const char* const kGeneratedIncludeDir;  // the build tree's generated headers
// The emulator that runs the target's programs when the tests were cross-built (e.g. qemu-aarch64
// for the aarch64-linux preset: the kernel here cannot run them directly); empty on a native build.
extern const char* const kProgramEmulator;
// The programs the CLI groups start (built before the layers that use them).
extern const char* const kAnalyzeExe;
extern const char* const kSimExe;
extern const char* const kLogExe;
extern const char* const kControllerExe;
extern const char* const kActuatorExe;

// A file of the checkout, e.g. source_path("examples/paper_2dof.toml").
inline std::string source_path(const std::string& relative) { return std::string(kSourceDir) + "/" + relative; }
// A file of the project's data (data/), e.g. data_path("ground_motions/elcentro_1940_ns_chopra.csv").
inline std::string data_path(const std::string& relative) { return source_path("data/" + relative); }

}  // namespace rths::test
