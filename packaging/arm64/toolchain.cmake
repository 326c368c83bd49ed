# Cross-compiling the engine (core + parallax-cli + their tests) for arm64 with Debian's cross compiler
# (g++-aarch64-linux-gnu) against an arm64 sysroot of Debian 12's -dev packages (made by cross-check.sh).
# Tests run through qemu-user as a Cortex-A72 (a Raspberry Pi 4 class drone computer: NEON, no SVE).
#   cmake -S . -B build/arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=packaging/arm64/toolchain.cmake \
#         -DPARALLAX_ARM64_SYSROOT=$HOME/.cache/parallax/arm64-sysroot -DPARALLAX_BUILD_GUI=OFF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

if(NOT PARALLAX_ARM64_SYSROOT)
  set(PARALLAX_ARM64_SYSROOT "$ENV{HOME}/.cache/parallax/arm64-sysroot")
endif()
set(PARALLAX_ARM64_SYSROOT "${PARALLAX_ARM64_SYSROOT}" CACHE PATH "arm64 root with Debian 12's -dev packages")
set(CMAKE_SYSROOT "${PARALLAX_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${PARALLAX_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)   # build tools (moc-free here) come from the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${PARALLAX_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${PARALLAX_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${PARALLAX_ARM64_SYSROOT}/usr/share/pkgconfig")

# ctest (and gtest_discover_tests) run the arm64 binaries through qemu with the sysroot's loader and libraries.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-cpu;cortex-a72;-L;${PARALLAX_ARM64_SYSROOT})
