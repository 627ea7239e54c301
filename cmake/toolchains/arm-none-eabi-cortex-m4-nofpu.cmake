# Cross build for a Cortex-M4 without an FPU (or with it left off): soft-float ABI, no VFP
# instructions. The controller then runs in Q31.32 fixed point (preset "cortex-m4-nofpu"); the
# double-precision monitors use the compiler's software floating point.
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-cortex-m4f.cmake)
set(RTHS_CORTEX_M4_NOFPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${RTHS_CORTEX_M4_NOFPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${RTHS_CORTEX_M4_NOFPU_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
