cmake_minimum_required(VERSION 3.25)
project(rths VERSION 0.1.0 LANGUAGES CXX)

# rths: tool chain for real-time hybrid simulation (RTHS).
#   firmware/       allocation-free controller library (depends on Eigen and hal/ interfaces only)
#   hal/            hardware abstraction (interfaces + Linux SocketCAN)
#   host_sim/       actuator-node simulator and offline test emulation
#   analysis_tool/  rths-analyze: critical time delay, loci, sweeps, limit artifact
#   tests/          CppUTest unit tests (ctest), HIL tests

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RTHS_WERROR "Treat compiler warnings as errors" OFF)
option(RTHS_BUILD_TESTS "Build the unit tests" ON)
option(RTHS_BUILD_BENCHMARKS "Build the benchmark harnesses" ON)

# Bare metal (CMAKE_SYSTEM_NAME Generic, e.g. the cortex-m4 preset): the firmware core and the HAL
# interfaces only; the host programs and the tests need an OS.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(RTHS_BARE_METAL ON)
  set(RTHS_BUILD_TESTS OFF)
  set(RTHS_BUILD_BENCHMARKS OFF)
endif()

# Fuzz build (tests/fuzz/README.md): clang's libFuzzer targets fuzz_*, everything compiled with
# AddressSanitizer and UndefinedBehaviorSanitizer. Only the targets and their libraries are built
# (cmake --build DIR --target fuzz_targets).
option(RTHS_FUZZ "Build the libFuzzer targets fuzz_* (clang; ASan and UBSan)" OFF)
if(RTHS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RTHS_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(RTHS_BUILD_TESTS OFF)
  set(RTHS_BUILD_BENCHMARKS OFF)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fsanitize=fuzzer-no-link
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Sanitizer builds (tests/sanitize/run.sh; CI runs the unit tests under both): everything,
# programs included, compiled with -fsanitize=RTHS_SANITIZE, e.g. "address,undefined" or "thread".
set(RTHS_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (empty: none)")
if(RTHS_SANITIZE)
  add_compile_options(-fsanitize=${RTHS_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${RTHS_SANITIZE})
endif()

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(hal)
add_subdirectory(firmware)
if(NOT RTHS_BARE_METAL)
  add_subdirectory(analysis_tool)
  add_subdirectory(host_sim)
endif()

if(RTHS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(RTHS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
