# Unit tests: one CppUTest executable per layer, so that a build tree builds only the layers its
# tests need (the TSan tree: firmware and hal). A test file goes into the binary of the highest
# layer it uses: firmware < hal < analysis < host. ctest runs each TEST_GROUP as its own test
# (unit.GROUP), so the counts show per group. New test files: tests/unit/test_*.cpp, listed below.
set(RTHS_UNIT_TESTS_firmware
  test_command_generator.cpp test_ground_motion_buffer.cpp test_limit_artifact.cpp test_protocol_crc.cpp
  test_protocol_layout.cpp test_protocol_messages.cpp test_protocol_scaling.cpp test_protocol_sequence.cpp
  test_monitors.cpp test_q_format.cpp test_sha256.cpp)
set(RTHS_UNIT_TESTS_hal
  test_candump_format.cpp test_candump_log_writer.cpp test_hal_time.cpp test_socketcan.cpp)
set(RTHS_UNIT_TESTS_analysis
  test_cli.cpp test_controller.cpp test_controller_node.cpp test_controller_states.cpp
  test_critical_delay.cpp test_critical_delay_property.cpp test_limit_file.cpp test_model_file.cpp test_partitions.cpp test_uncertainty.cpp test_delay_region.cpp)
set(RTHS_UNIT_TESTS_host
  test_actuator_node.cpp test_bad_files.cpp test_controller_cli.cpp test_conventions.cpp test_emulation.cpp test_excitation.cpp test_fault_matrix.cpp
  test_bus_mode.cpp test_log_cli.cpp test_log_replay.cpp test_multi_rate_analysis.cpp test_multi_rate_loop.cpp test_partition.cpp test_record_file.cpp test_rig_loop_analysis.cpp test_rig_protection.cpp test_run_evaluation.cpp test_servo_actuator.cpp test_sim_cli.cpp)
set(RTHS_UNIT_TEST_LAYERS firmware hal analysis host)
set(_rths_layer_libs_firmware rths_firmware)
set(_rths_layer_libs_hal rths_hal_linux)
set(_rths_layer_libs_analysis rths_analysis rths_hal_linux)
set(_rths_layer_libs_host rths_sim rths_hal_linux)
# The programs a layer's CLI groups start (built before its tests).
set(_rths_layer_programs_analysis rths-analyze)
# Precompiled headers (cmake/PrecompiledHeaders.cmake) of the layers whose tests include them.
set(_rths_layer_pch_firmware <Eigen/Dense>)
set(_rths_layer_pch_analysis <Eigen/Dense> <nlohmann/json.hpp>)
set(_rths_layer_pch_host <Eigen/Dense> <nlohmann/json.hpp>)
set(_rths_layer_programs_host rths-analyze rths-sim rths-log rths-controller rths-actuator)

# Every file is in exactly one layer.
file(GLOB _rths_unit_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
set(_rths_listed "")
foreach(layer IN LISTS RTHS_UNIT_TEST_LAYERS)
  list(APPEND _rths_listed ${RTHS_UNIT_TESTS_${layer}})
endforeach()
foreach(f IN LISTS _rths_unit_files)
  list(FIND _rths_listed ${f} _i)
  if(_i EQUAL -1)
    message(FATAL_ERROR "tests/unit/${f} is in no layer: add it to one RTHS_UNIT_TESTS_<layer> list in tests/CMakeLists.txt")
  endif()
endforeach()

# Cross-built tests start the target's programs through the same emulator ctest uses for them.
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _rths_test_emulator)

# main(), the allocation counter and the paths the tests use (paths.hpp), compiled once for
# the four binaries. The paths are definitions of paths.cpp alone.
add_library(rths_unit_test_main OBJECT unit/main.cpp unit/allocation_counter.cpp unit/paths.cpp)
target_link_libraries(rths_unit_test_main PUBLIC PkgConfig::CPPUTEST PRIVATE rths_warnings)
set_source_files_properties(unit/paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "RTHS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";RTHS_GENERATED_INCLUDE_DIR=\"${CMAKE_BINARY_DIR}/generated\";RTHS_TEST_EMULATOR=\"${_rths_test_emulator}\";RTHS_ANALYZE_EXE=\"$<TARGET_FILE:rths-analyze>\";RTHS_SIM_EXE=\"$<TARGET_FILE:rths-sim>\";RTHS_LOG_EXE=\"$<TARGET_FILE:rths-log>\";RTHS_CONTROLLER_EXE=\"$<TARGET_FILE:rths-controller>\";RTHS_ACTUATOR_EXE=\"$<TARGET_FILE:rths-actuator>\"")
# CppUTest's leak detector replaces operator new, which clang's ASan runtime defines too: there
# LeakSanitizer (ASAN_OPTIONS=detect_leaks=1) finds the leaks instead.
if(RTHS_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_definitions(rths_unit_test_main PUBLIC CPPUTEST_MEM_LEAK_DETECTION_DISABLED)
endif()

# Groups that need real hardware or a CAN interface (vcan0 in the VM): run only under the hil label.
set(RTHS_HIL_TEST_GROUPS SocketCan)
# Groups whose code runs threads (the log writer and its SPSC queue, the streamed ground motion, the
# absolute-time tick): label `threaded`, the groups the TSan build runs (tests/sanitize/run.sh).
set(RTHS_THREADED_TEST_GROUPS CandumpLogWriter GroundMotionBuffer HalTime)

foreach(layer IN LISTS RTHS_UNIT_TEST_LAYERS)
  set(exe rths_${layer}_tests)
  list(TRANSFORM RTHS_UNIT_TESTS_${layer} PREPEND unit/ OUTPUT_VARIABLE _srcs)
  add_executable(${exe} ${_srcs})
  # Every heap allocation of statically linked code goes through the counter (allocation_counter.hpp).
  target_link_options(${exe} PRIVATE
    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign)
  target_link_libraries(${exe} PRIVATE rths_unit_test_main ${_rths_layer_libs_${layer}} rths_warnings)
  if(_rths_layer_pch_${layer})
    rths_precompile_headers(${exe} ${_rths_layer_pch_${layer}})
  endif()
  foreach(p IN LISTS _rths_layer_programs_${layer})
    add_dependencies(${exe} ${p})
  endforeach()

  # One ctest test per TEST_GROUP found in the layer's sources.
  set(_groups "")
  foreach(src IN LISTS _srcs)
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${src} _lines REGEX "^TEST_GROUP(_BASE)?\\(")
    foreach(line IN LISTS _lines)
      string(REGEX REPLACE "^TEST_GROUP(_BASE)?\\(([A-Za-z0-9_]+).*" "\\2" g "${line}")
      list(APPEND _groups ${g})
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES _groups)
  list(REMOVE_ITEM _groups ${RTHS_HIL_TEST_GROUPS})
  foreach(g IN LISTS _groups)
    add_test(NAME unit.${g} COMMAND ${exe} -sg ${g})
    set(_labels unit)
    if(g IN_LIST RTHS_THREADED_TEST_GROUPS)
      list(APPEND _labels threaded)
    endif()
    set_tests_properties(unit.${g} PROPERTIES LABELS "${_labels}" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endforeach()
add_subdirectory(dbc)

if(CMAKE_CROSSCOMPILING)
  # A cross build (aarch64-linux preset) runs its unit tests under the emulator; the HIL VM and
  # the Cortex-M builds belong to the host build, which also builds and tests this one
  # (cross.aarch64_* below).
  return()
endif()

add_subdirectory(hil)
add_subdirectory(logs)
add_subdirectory(readme)
add_subdirectory(install)
add_subdirectory(delay_margin)
add_subdirectory(evaluation)
add_subdirectory(region)
add_subdirectory(report)
if(RTHS_PYTHON)
  add_subdirectory(python)
endif()

# The unit tests again in two sanitizer trees (tests/sanitize/run.sh). ASan with UBSan (clang): every
# layer and the programs, and in the same tree the fuzz targets, so its build is a fixture of both
# labels. TSan: the groups labelled `threaded`, in a tree of the firmware and hal layers only.
set(_asan_tree "${CMAKE_CURRENT_BINARY_DIR}/sanitize-address")
add_test(NAME sanitize.address_undefined_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh" build "${PROJECT_SOURCE_DIR}" "${_asan_tree}" address,undefined)
set_tests_properties(sanitize.address_undefined_build PROPERTIES
  LABELS "sanitize;fuzz" TIMEOUT 2400 FIXTURES_SETUP asan_tree COST 900)
add_test(NAME sanitize.address_undefined
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh" test "${PROJECT_SOURCE_DIR}" "${_asan_tree}" address,undefined)
set_tests_properties(sanitize.address_undefined PROPERTIES
  LABELS sanitize TIMEOUT 2400 FIXTURES_REQUIRED asan_tree COST 600)
add_test(NAME sanitize.thread
  COMMAND sh -c "bash '${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh' build '${PROJECT_SOURCE_DIR}' '${CMAKE_CURRENT_BINARY_DIR}/sanitize-thread' thread && bash '${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh' test '${PROJECT_SOURCE_DIR}' '${CMAKE_CURRENT_BINARY_DIR}/sanitize-thread' thread")
set_tests_properties(sanitize.thread PROPERTIES LABELS sanitize TIMEOUT 1800 COST 300)

# The fuzz targets (tests/fuzz/README.md), built in the ASan tree: each for a short time on its seed
# corpus, under ASan and UBSan (ctest -L fuzz). The runs of a million executions each are reported
# in docs/validation.md.
foreach(name model_toml limit_artifact can_frame candump_log ground_motion_csv)
  add_test(NAME fuzz.${name}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh" "${_asan_tree}" ${name} --seconds 20 "${CMAKE_CURRENT_BINARY_DIR}/fuzz/${name}")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300 FIXTURES_REQUIRED asan_tree COST 20)
endforeach()

# The firmware core cross-built for a Cortex-M4F (docs/cross-compiling.md).
add_test(NAME cross.cortex_m4_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/cortex_m4_build.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4")
set_tests_properties(cross.cortex_m4_build PROPERTIES LABELS cross TIMEOUT 900 FIXTURES_SETUP cortex_m4 COST 200)
# Its example image on qemu's mps2-an386, against the host double-precision build.
add_test(NAME cross.cortex_m4_example
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/m4_example.sh" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4" "${CMAKE_BINARY_DIR}")
set_tests_properties(cross.cortex_m4_example PROPERTIES LABELS cross TIMEOUT 600 FIXTURES_REQUIRED cortex_m4)
# The same for a Cortex-M4 without FPU, the example's controller in Q31.32 fixed point.
add_test(NAME cross.cortex_m4_nofpu_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/cortex_m4_build.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4-nofpu"
          arm-none-eabi-cortex-m4-nofpu.cmake -DRTHS_EXAMPLE_FIXED_POINT=ON)
set_tests_properties(cross.cortex_m4_nofpu_build PROPERTIES LABELS cross TIMEOUT 900 FIXTURES_SETUP cortex_m4_nofpu COST 200)
add_test(NAME cross.cortex_m4_nofpu_example
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/m4_example.sh" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4-nofpu" "${CMAKE_BINARY_DIR}" --no-fpu)
set_tests_properties(cross.cortex_m4_nofpu_example PROPERTIES LABELS cross TIMEOUT 600 FIXTURES_REQUIRED cortex_m4_nofpu)
# The example's limit artifact is committed (the cross build cannot run rths-analyze): it must be
# what rths-analyze makes from the example's model today.
add_test(NAME cross.example_limit_is_current
  COMMAND sh -c "'$<TARGET_FILE:rths-analyze>' limit firmware/bare_metal/example_model.toml --margin-s 0.001 --out '${CMAKE_CURRENT_BINARY_DIR}/example_limit.json' --header '${CMAKE_CURRENT_BINARY_DIR}/example_limit.hpp' >/dev/null && diff -u firmware/bare_metal/example_limit.hpp '${CMAKE_CURRENT_BINARY_DIR}/example_limit.hpp'"
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
set_tests_properties(cross.example_limit_is_current PROPERTIES LABELS cross TIMEOUT 120)
add_test(NAME cross.example_multi_rate_limit_is_current
  COMMAND sh -c "'$<TARGET_FILE:rths-analyze>' limit firmware/bare_metal/example_model.toml --substeps 10 --target-latency-ticks 4 --margin-s 0.001 --header-symbol kMultiRateLimitArtifact --out '${CMAKE_CURRENT_BINARY_DIR}/example_limit_multi_rate.json' --header '${CMAKE_CURRENT_BINARY_DIR}/example_limit_multi_rate.hpp' >/dev/null && diff -u firmware/bare_metal/example_limit_multi_rate.hpp '${CMAKE_CURRENT_BINARY_DIR}/example_limit_multi_rate.hpp'"
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
set_tests_properties(cross.example_multi_rate_limit_is_current PROPERTIES LABELS cross TIMEOUT 120)

# Everything cross-built for an aarch64 Linux rig computer, its unit tests run under qemu-aarch64
# (the SocketCan group cannot: qemu-user refuses the CAN socket options), and its programs' answers
# against this build's (docs/cross-compiling.md).
add_test(NAME cross.aarch64_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/aarch64_build.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/aarch64")
set_tests_properties(cross.aarch64_build PROPERTIES LABELS cross TIMEOUT 2400 FIXTURES_SETUP aarch64 COST 1000)
# The multi-rate groups' bisections over rig-mode runs (MultiRateAcceptance, MultiRateRig) are left
# out: under user-mode emulation they take about 5 minutes of CI's 90, and MultiRateLoop and
# MultiRateAnalysis run the same multi-rate controller and lifted model on aarch64. So is
# RigProtection (some 40 whole-record rig runs): the monitors' own groups run here, and RigLoopRig
# (rig-mode runs against the rig-loop method; RigLoopAnalysis runs the method here).
add_test(NAME cross.aarch64_unit
  COMMAND ctest --test-dir "${CMAKE_CURRENT_BINARY_DIR}/aarch64" -L unit -E "^unit[.](MultiRateAcceptance|MultiRateRig|RigProtection|RigLoopRig)$" -j2 --output-on-failure)
set_tests_properties(cross.aarch64_unit PROPERTIES LABELS cross TIMEOUT 1800 FIXTURES_REQUIRED aarch64 COST 400)
add_test(NAME cross.aarch64_agrees_with_host
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/aarch64_agrees_with_host.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_BINARY_DIR}"
          "${CMAKE_CURRENT_BINARY_DIR}/aarch64" "${CMAKE_CURRENT_BINARY_DIR}/aarch64_agrees")
set_tests_properties(cross.aarch64_agrees_with_host PROPERTIES LABELS cross TIMEOUT 600 FIXTURES_REQUIRED aarch64)
