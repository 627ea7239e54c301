// The paths of paths.hpp, given by tests/CMakeLists.txt as definitions of this file alone.
#include "paths.hpp"

namespace rths::test {

const char* const kSourceDir = RTHS_SOURCE_DIR;
const char* const kGeneratedIncludeDir = RTHS_GENERATED_INCLUDE_DIR;
const char* const kProgramEmulator = RTHS_TEST_EMULATOR;
const char* const kAnalyzeExe = RTHS_ANALYZE_EXE;
const char* const kSimExe = RTHS_SIM_EXE;
const char* const kLogExe = RTHS_LOG_EXE;
const char* const kControllerExe = RTHS_CONTROLLER_EXE;
const char* const kActuatorExe = RTHS_ACTUATOR_EXE;

}  // namespace rths::test
