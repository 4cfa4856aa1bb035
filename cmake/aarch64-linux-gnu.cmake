# Cross build for arm64 with Debian's multiarch cross toolchain
# (crossbuild-essential-arm64) against the arm64 -dev packages installed
# beside the native ones (dpkg --add-architecture arm64;
# scripts/install-deps.sh --arch arm64; docs/arm64.md).
#
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake
#
# Libraries and headers are found where multiarch puts them
# (/usr/lib/aarch64-linux-gnu, /usr/include/aarch64-linux-gnu): the cross
# compiler searches those itself, and CMake derives CMAKE_LIBRARY_ARCHITECTURE
# (aarch64-linux-gnu) from it, so find_package and find_library look in
# /usr/lib/aarch64-linux-gnu/cmake and /usr/lib/aarch64-linux-gnu. No sysroot:
# the root is / for both architectures.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# pkg-config for the target: pkgconf's triplet wrapper (pkgconf:arm64) searches
# /usr/lib/aarch64-linux-gnu/pkgconfig and /usr/share/pkgconfig only.
find_program(LIPPMANN_TARGET_PKG_CONFIG aarch64-linux-gnu-pkg-config)
if(LIPPMANN_TARGET_PKG_CONFIG)
  set(PKG_CONFIG_EXECUTABLE ${LIPPMANN_TARGET_PKG_CONFIG} CACHE FILEPATH "pkg-config for arm64")
else()
  # Without the wrapper: the build machine's pkg-config, pointed at the
  # target's .pc files only.
  set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
endif()

# ctest (and gtest_discover_tests at build time) runs the test programs through
# qemu-user: this container and CI have no binfmt_misc, so an arm64 program
# started directly fails with "Exec format error". libc6:arm64 puts the loader
# at /lib/ld-linux-aarch64.so.1 and the libraries in /usr/lib/aarch64-linux-gnu,
# where qemu's guest finds them without -L. Programs that a test starts itself
# (lippmannd, lippmann, shell scripts) do not go through it: docs/arm64.md.
find_program(LIPPMANN_QEMU_AARCH64 qemu-aarch64)
if(LIPPMANN_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${LIPPMANN_QEMU_AARCH64})
endif()
