#!/usr/bin/env bash
# The firmware core cross-built for a Cortex-M4F (cmake/toolchains/arm-none-eabi-cortex-m4f.cmake,
# the "cortex-m4" preset) with warnings as errors, its section sizes reported, and its objects
# checked for heap, exception and atexit references.
#   cortex_m4_build.sh SOURCE_DIR BINARY_DIR [TOOLCHAIN [CMAKE_ARGS...]]
# TOOLCHAIN: a file name in cmake/toolchains/ (default arm-none-eabi-cortex-m4f.cmake).
# The library's objects must reference none, except the two build-check objects, which instantiate
# the whole controller and its node as static objects: their references to operator delete (the
# deleting destructors of the virtual HAL interfaces) and __aeabi_atexit (static destructors) are
# listed. An application resolves them as firmware/bare_metal/startup.cpp does (delete traps,
# atexit is a no-op); malloc, exceptions and thread-safe statics are never allowed.
set -euo pipefail
src="$1" bin="$2" toolchain="${3:-arm-none-eabi-cortex-m4f.cmake}"
shift 2; [ $# -gt 0 ] && shift
rm -rf "$bin"
cmake -S "$src" -B "$bin" --toolchain "$src/cmake/toolchains/$toolchain" \
  -DCMAKE_BUILD_TYPE=MinSizeRel -DRTHS_WERROR=ON "$@" >/dev/null
cmake --build "$bin" -j2
lib="$bin/firmware/librths_firmware.a"
arm-none-eabi-size -t "$lib"
forbidden='^(malloc|free|calloc|realloc|_Znwj|_Znaj|_ZdlPv|_ZdlPvj|_ZdaPv|__cxa_allocate_exception|__cxa_throw|__gxx_personality_v0|__aeabi_atexit|__cxa_atexit|__cxa_guard_acquire)$'
fail=0
while read -r obj; do
  bad=$(arm-none-eabi-nm -u "$bin/$obj" 2>/dev/null | awk '{print $2}' | grep -E "$forbidden" | tr '\n' ' ' || true)
  case "$obj" in
    *controller_check.cpp.obj|*q_format_check.cpp.obj)
      echo "build check $(basename "$obj"): ${bad:-none}"
      if echo "$bad" | grep -qE 'malloc|free|calloc|realloc|_Znw|_Zna|__cxa_allocate|__cxa_throw|__gxx_personality|__cxa_guard'; then
        echo "FAIL $(basename "$obj") needs a heap, exceptions or guarded statics"; fail=1
      fi ;;
    *) if [ -n "$bad" ]; then echo "FAIL $(basename "$obj") references $bad"; fail=1; else echo "ok   $(basename "$obj")"; fi ;;
  esac
done < <(cd "$bin" && find firmware/CMakeFiles/rths_firmware.dir -name '*.obj' | sort)
exit $fail
