# Cross build for an embedded Linux rig computer (aarch64) with Debian's g++-aarch64-linux-gnu:
# everything the host build has — rths-controller with the SocketCAN HAL, rths-actuator, rths-log,
# rths-analyze, rths-sim and the unit tests (CMakePresets.json: preset "aarch64-linux").
#
# Target libraries come from Debian's multiarch arm64 packages (scripts/setup.sh installs
# libtomlplusplus-dev:arm64 and libcpputest-dev:arm64); header-only packages (Eigen, nlohmann-json,
# CLI11) are architecture-independent and come from the host. ctest runs the target's programs
# through qemu-aarch64 (Debian's qemu-user), which finds the arm64 loader and libraries where
# multiarch put them (/lib/ld-linux-aarch64.so.1, /usr/lib/aarch64-linux-gnu).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)

# pkg-config must see the arm64 .pc files only (never the host's x86_64 ones).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# Multiarch libraries live under /usr/lib/aarch64-linux-gnu, outside the toolchain's sysroot.
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
