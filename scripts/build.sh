#!/usr/bin/env bash
# Installs the dependencies (as root, from Debian's packages) and builds the
# project. Used by demo.sh and test.sh.
#
# Usage: build.sh [PRESET [TARGET...]]
#        build.sh                 Release, in build/
#        build.sh debug-asan      the debug-asan preset (ASan + UBSan), in build-asan/
#        build.sh fuzz            the libFuzzer build (clang-14, ASan + UBSan +
#                                 fuzzer instrumentation, -g -O1), in build-fuzz/
#                                 (scripts/fuzz.sh, docs/fuzz.md)
#        build.sh minimal         Release without the optional libraries
#                                 (LIPPMANN_WITH_LIBCAMERA, _GPU, _GPIOD off;
#                                 no benchmarks), in build-minimal/ (docs/ci.md)
# TARGET...: only those targets (default: all of the preset's).
#
# Compiles go through ccache when it is installed, with a cache that outlives
# the clone (CI builds a fresh clone each run, on the same machine):
#   CCACHE_DIR       default /var/cache/lippmann/ccache (root) or ccache's own default
#   CCACHE_BASEDIR   default the repository root, so that a clone in another
#                    folder hits the entries another clone left
# LIPPMANN_JOBS sets the build's parallelism (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

preset="${1:-release}"
case "$preset" in
  release) dir=build args=(-G Ninja -DCMAKE_BUILD_TYPE=Release) ;;
  debug-asan) dir=build-asan args=(--preset debug-asan) ;;
  fuzz) dir=build-fuzz args=(-G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Debug
                             "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" -DLIPPMANN_FUZZ=ON -DLIPPMANN_TESTS=OFF
                             -DLIPPMANN_WERROR=OFF) ;;
  minimal) dir=build-minimal args=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DLIPPMANN_WITH_LIBCAMERA=OFF
                                   -DLIPPMANN_WITH_GPU=OFF -DLIPPMANN_WITH_GPIOD=OFF -DLIPPMANN_BENCH=OFF) ;;
  *) echo "build.sh: unknown preset '$preset' (release, debug-asan, fuzz or minimal)" >&2; exit 2 ;;
esac
shift $(($# > 0 ? 1 : 0))
targets=()
for t in "$@"; do targets+=(--target "$t"); done

# shellcheck source=scripts/ccache-env.sh
. scripts/ccache-env.sh
if lippmann_ccache "$PWD"; then
  # Debug builds (-g) put the build folder in the object: map the repository
  # root away so that the folder is no part of the cache key either.
  args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache "-DLIPPMANN_PREFIX_MAP=$PWD")
fi

if [ "$preset" != debug-asan ]; then
  cmake -S . -B "$dir" "${args[@]}" >/dev/null
else
  cmake "${args[@]}" >/dev/null
fi
cmake --build "$dir" "${targets[@]}" -j "${LIPPMANN_JOBS:-$(nproc)}"
