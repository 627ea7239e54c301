# libFuzzer targets (RTHS_FUZZ=ON, clang): one executable fuzz_NAME per reader of outside input,
# each with a seed corpus in corpus/NAME/ (tests/fuzz/README.md).
set(RTHS_FUZZ_TARGETS model_toml limit_artifact can_frame candump_log ground_motion_csv)
add_custom_target(fuzz_targets)
foreach(name IN LISTS RTHS_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE rths_sim rths_analysis rths_firmware rths_hal_candump rths_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets fuzz_${name})
endforeach()
