# Unit tests: one CppUTest executable; ctest runs each TEST_GROUP as its own test so the
# counts show per group. New test files: tests/unit/test_*.cpp (picked up automatically).
file(GLOB RTHS_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)

# Cross-built tests start the target's programs through the same emulator ctest uses for them.
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _rths_test_emulator)
add_executable(rths_unit_tests unit/main.cpp unit/allocation_counter.cpp ${RTHS_UNIT_TEST_SOURCES})
# Every heap allocation of statically linked code goes through the counter (test_allocation_free.cpp).
target_link_options(rths_unit_tests PRIVATE
  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign)
target_link_libraries(rths_unit_tests PRIVATE rths_sim rths_analysis rths_firmware rths_hal_linux PkgConfig::CPPUTEST rths_warnings)
target_compile_definitions(rths_unit_tests PRIVATE
  RTHS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RTHS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  RTHS_GENERATED_INCLUDE_DIR="${CMAKE_BINARY_DIR}/generated"
  RTHS_ANALYZE_EXE="$<TARGET_FILE:rths-analyze>"
  RTHS_SIM_EXE="$<TARGET_FILE:rths-sim>"
  RTHS_LOG_EXE="$<TARGET_FILE:rths-log>"
  RTHS_CONTROLLER_EXE="$<TARGET_FILE:rths-controller>"
  RTHS_ACTUATOR_EXE="$<TARGET_FILE:rths-actuator>"
  RTHS_TEST_EMULATOR="${_rths_test_emulator}")
add_dependencies(rths_unit_tests rths-analyze rths-sim rths-log rths-controller rths-actuator)

# Register one ctest test per TEST_GROUP found in the sources.
set(_groups "")
foreach(src IN LISTS RTHS_UNIT_TEST_SOURCES)
  file(STRINGS ${src} _lines REGEX "^TEST_GROUP(_BASE)?\\(")
  foreach(line IN LISTS _lines)
    string(REGEX REPLACE "^TEST_GROUP(_BASE)?\\(([A-Za-z0-9_]+).*" "\\2" g "${line}")
    list(APPEND _groups ${g})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES _groups)
# Groups that need real hardware or a CAN interface (vcan0 in the VM): run only under the hil label.
set(RTHS_HIL_TEST_GROUPS SocketCan)
list(REMOVE_ITEM _groups ${RTHS_HIL_TEST_GROUPS})
foreach(g IN LISTS _groups)
  add_test(NAME unit.${g} COMMAND rths_unit_tests -sg ${g})
  set_tests_properties(unit.${g} PROPERTIES LABELS unit WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
add_subdirectory(dbc)

if(CMAKE_CROSSCOMPILING)
  # A cross build (aarch64-linux preset) runs its unit tests under the emulator; the HIL VM and
  # the Cortex-M builds belong to the host build, which also builds and tests this one
  # (cross.aarch64_* below).
  return()
endif()

add_subdirectory(hil)

# The unit tests again in two sanitizer builds of the whole tree (tests/sanitize/run.sh): ASan with
# UBSan, and TSan for the threaded host code (the log writer thread, the streamed ground motion).
add_test(NAME sanitize.address_undefined
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/sanitize-address" address,undefined)
set_tests_properties(sanitize.address_undefined PROPERTIES LABELS sanitize TIMEOUT 2400)
add_test(NAME sanitize.thread
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/sanitize-thread" thread)
set_tests_properties(sanitize.thread PROPERTIES LABELS sanitize TIMEOUT 2400)

# The fuzz targets (tests/fuzz/README.md): a clang RTHS_FUZZ=ON build of their own, then each
# target for a short time on its seed corpus, under ASan and UBSan (ctest -L fuzz). The runs of a
# million executions each are reported in docs/validation.md.
set(_fuzz_build "${CMAKE_CURRENT_BINARY_DIR}/fuzz-build")
add_test(NAME fuzz.build
  COMMAND sh -c "cmake -S '${PROJECT_SOURCE_DIR}' -B '${_fuzz_build}' -DCMAKE_CXX_COMPILER=clang++ -DRTHS_FUZZ=ON -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build '${_fuzz_build}' --target fuzz_targets -j2")
set_tests_properties(fuzz.build PROPERTIES LABELS fuzz TIMEOUT 1800 FIXTURES_SETUP fuzz_build)
foreach(name model_toml limit_artifact can_frame candump_log ground_motion_csv)
  add_test(NAME fuzz.${name}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh" "${_fuzz_build}" ${name} --seconds 20 "${CMAKE_CURRENT_BINARY_DIR}/fuzz/${name}")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300 FIXTURES_REQUIRED fuzz_build)
endforeach()

# The firmware core cross-built for a Cortex-M4F (docs/cross-compiling.md).
add_test(NAME cross.cortex_m4_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/cortex_m4_build.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4")
set_tests_properties(cross.cortex_m4_build PROPERTIES LABELS cross TIMEOUT 900 FIXTURES_SETUP cortex_m4)
# Its example image on qemu's mps2-an386, against the host double-precision build.
add_test(NAME cross.cortex_m4_example
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/m4_example.sh" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4" "${CMAKE_BINARY_DIR}")
set_tests_properties(cross.cortex_m4_example PROPERTIES LABELS cross TIMEOUT 600 FIXTURES_REQUIRED cortex_m4)
# The same for a Cortex-M4 without FPU, the example's controller in Q31.32 fixed point.
add_test(NAME cross.cortex_m4_nofpu_build
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/cortex_m4_build.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/cortex-m4-nofpu"
          arm-none-eabi-cortex-m4-nofpu.cmake -DRTHS_EXAMPLE_FIXED_POINT=ON)
set_tests_properties(cross.cortex_m4_nofpu_build PROPERTIES LABELS cross TIMEOUT 900 FIXTURES_SETUP cortex_m4_nofpu)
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
set_tests_properties(cross.aarch64_build PROPERTIES LABELS cross TIMEOUT 1800 FIXTURES_SETUP aarch64)
# The multi-rate groups' bisections over rig-mode runs (MultiRateAcceptance, MultiRateRig) are left
# out: under user-mode emulation they take about 5 minutes of CI's 90, and MultiRateLoop and
# MultiRateAnalysis run the same multi-rate controller and lifted model on aarch64.
add_test(NAME cross.aarch64_unit
  COMMAND ctest --test-dir "${CMAKE_CURRENT_BINARY_DIR}/aarch64" -L unit -E "^unit[.](MultiRateAcceptance|MultiRateRig)$" --output-on-failure)
set_tests_properties(cross.aarch64_unit PROPERTIES LABELS cross TIMEOUT 1800 FIXTURES_REQUIRED aarch64)
add_test(NAME cross.aarch64_agrees_with_host
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cross/aarch64_agrees_with_host.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_BINARY_DIR}"
          "${CMAKE_CURRENT_BINARY_DIR}/aarch64" "${CMAKE_CURRENT_BINARY_DIR}/aarch64_agrees")
set_tests_properties(cross.aarch64_agrees_with_host PROPERTIES LABELS cross TIMEOUT 600 FIXTURES_REQUIRED aarch64)
