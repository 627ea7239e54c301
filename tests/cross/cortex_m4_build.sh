#!/usr/bin/env bash
# The firmware core cross-built for a Cortex-M4F (cmake/toolchains/arm-none-eabi-cortex-m4f.cmake,
# the "cortex-m4" preset) with warnings as errors, its section sizes reported, and its objects
# checked for heap, exception and atexit references.
#   cortex_m4_build.sh SOURCE_DIR BINARY_DIR
# The codec, CRC, hash and limit objects must reference none. controller_check.cpp.obj (the
# whole controller instantiated) still references malloc/free (Eigen's blocked solver at
# configure()), operator delete (deleting destructors of the HAL interfaces) and __aeabi_atexit
# (static objects with destructors): issue 5 removes them; until then they are listed, not failed.
set -euo pipefail
src="$1" bin="$2"
rm -rf "$bin"
cmake -S "$src" -B "$bin" --toolchain "$src/cmake/toolchains/arm-none-eabi-cortex-m4f.cmake" \
  -DCMAKE_BUILD_TYPE=MinSizeRel -DRTHS_WERROR=ON >/dev/null
cmake --build "$bin" -j2
lib="$bin/firmware/librths_firmware.a"
arm-none-eabi-size -t "$lib"
forbidden='^(malloc|free|calloc|realloc|_Znwj|_Znaj|_ZdlPv|_ZdlPvj|_ZdaPv|__cxa_allocate_exception|__cxa_throw|__gxx_personality_v0|__aeabi_atexit|__cxa_atexit|__cxa_guard_acquire)$'
fail=0
while read -r obj; do
  bad=$(arm-none-eabi-nm -u "$bin/$obj" 2>/dev/null | awk '{print $2}' | grep -E "$forbidden" | tr '\n' ' ' || true)
  case "$obj" in
    *controller_check.cpp.obj|*q_format_check.cpp.obj) echo "known, issue 5: $(basename "$obj"): ${bad:-none}" ;;
    *) if [ -n "$bad" ]; then echo "FAIL $(basename "$obj") references $bad"; fail=1; else echo "ok   $(basename "$obj")"; fi ;;
  esac
done < <(cd "$bin" && find firmware -name '*.obj' | sort)
exit $fail
