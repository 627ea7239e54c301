# The controller firmware library: Eigen and hal/ interfaces only; nothing that allocates.
set(RTHS_FIRMWARE_SOURCES
  src/sha256.cpp
  src/model_hash.cpp
  src/limit_artifact.cpp
  src/protocol/crc.cpp
  src/protocol/scaling.cpp
  src/protocol/layout.cpp
  src/protocol/messages.cpp
  src/protocol/sequence_tracker.cpp
)
# Build checks: objects that instantiate the whole controller and the Q-format arithmetic as static
# objects, so that a target build proves they compile and link without a heap (the unit tests run
# them too).
list(APPEND RTHS_FIRMWARE_SOURCES src/q_format_check.cpp src/controller_check.cpp)
add_library(rths_firmware STATIC ${RTHS_FIRMWARE_SOURCES})
configure_file(include/rths/version.hpp.in ${CMAKE_BINARY_DIR}/generated/rths/version.hpp @ONLY)
target_include_directories(rths_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rths_firmware PUBLIC Eigen3::Eigen rths_hal PRIVATE rths_warnings)

if(RTHS_BARE_METAL)
  # On the target the library itself is the firmware: Eigen may not allocate (the toolchain file
  # adds -fno-exceptions -fno-rtti -fno-threadsafe-statics).
  target_compile_definitions(rths_firmware PUBLIC EIGEN_NO_MALLOC)
  add_subdirectory(bare_metal)
  return()
endif()
if(RTHS_BUILD_CHECKS)
  add_subdirectory(bare_metal)
  # The same sources compiled as the firmware targets compile them: no exceptions, no RTTI, Eigen
  # forbidden to allocate. Part of every host build but the gate's secondary trees, so host work
  # cannot slip in something that would break the microcontroller build.
  add_library(rths_firmware_freestanding_check OBJECT ${RTHS_FIRMWARE_SOURCES})
  target_include_directories(rths_firmware_freestanding_check PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(rths_firmware_freestanding_check PRIVATE Eigen3::Eigen rths_hal rths_warnings)
  target_compile_options(rths_firmware_freestanding_check PRIVATE -fno-exceptions -fno-rtti)
  target_compile_definitions(rths_firmware_freestanding_check PRIVATE EIGEN_NO_MALLOC)
endif()

if(RTHS_BUILD_BENCHMARKS)
  add_executable(rths-bench-tick bench/bench_tick.cpp)
  target_link_libraries(rths-bench-tick PRIVATE rths_firmware rths_warnings)
  add_executable(rths-bench-multi-rate bench/bench_multi_rate.cpp)
  target_link_libraries(rths-bench-multi-rate PRIVATE rths_firmware rths_warnings)
endif()
