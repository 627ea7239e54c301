# Cross build for a Cortex-M4F microcontroller (hardware single-precision FPU) with Debian's
# gcc-arm-none-eabi and newlib: the firmware core only (CMakePresets.json: preset "cortex-m4").
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# No OS to link test programs against: CMake's compiler checks build a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(RTHS_CORTEX_M4F_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${RTHS_CORTEX_M4F_FLAGS}")
# Firmware rules: no exceptions, no RTTI, and no thread-safe statics (they need __cxa_guard_*).
set(CMAKE_CXX_FLAGS_INIT "${RTHS_CORTEX_M4F_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics")

# Libraries and headers of the target from the toolchain's sysroot; packages (Eigen, header-only
# and architecture-independent) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE NEVER)
