#!/usr/bin/env bash
# The arm64 cross build and its tests under qemu-user (docs/arm64.md), as CI
# runs it (scripts/test.sh's arm64 step):
#  1. the cross set of packages (scripts/install-deps.sh --arch arm64);
#  2. a Release cross build in build-arm64/ with cmake/aarch64-linux-gnu.cmake
#     (Debian's aarch64-linux-gnu-g++, the multiarch arm64 libraries), through
#     ccache as scripts/build.sh does it, tests on, benchmarks off;
#  3. ctest over the labels that run under qemu-aarch64 (each test program is
#     started through it: CMAKE_CROSSCOMPILING_EMULATOR; there is no
#     binfmt_misc here): unit and golden, less the tests that start built
#     programs or scripts themselves and a few slow ones (docs/arm64.md names
#     them and why);
#  4. the arm64 packages (packaging/build-deb.sh OUT --arch arm64) and a check
#     that their daemon is an aarch64 program that runs under qemu-aarch64;
#  5. the arm64 board image (packaging/build-image.sh --arch arm64 from that
#     package) booted under qemu-system-aarch64 -M virt with the amd64
#     image's twelve checks (tests/vm/run-image-test.sh, docs/image.md). It
#     renders the panel's reference with the Release tree's build/bin/lippmann
#     (scripts/test.sh's first step); without it the step is skipped, said.
# Prints the time of each step. Exit status: 1 when the build or a test failed.
#
# LIPPMANN_JOBS sets the build's and ctest's parallelism (default: nproc);
# CCACHE_DIR and CCACHE_BASEDIR as for scripts/build.sh. LIPPMANN_ARM64_GPU=1
# runs the gpu label too (Mesa's llvmpipe under qemu-user works: in one run the
# first 27 of its 31 tests all passed, in 20 CPU-min; the rest of the set takes 6).
# LIPPMANN_ARM64_ALL=1 runs the slow tests left out by name as well.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${LIPPMANN_JOBS:-$(nproc)}"
dir=build-arm64
t0=$(date +%s)
lap() { echo "test-arm64.sh: $1: $(($(date +%s) - t0)) s"; t0=$(date +%s); }

bash scripts/install-deps.sh --arch arm64
lap "cross packages"

args=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake
      -DLIPPMANN_TESTS=ON -DLIPPMANN_BENCH=OFF)
# shellcheck source=scripts/ccache-env.sh
. scripts/ccache-env.sh
if lippmann_ccache "$PWD"; then
  args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache "-DLIPPMANN_PREFIX_MAP=$PWD")
fi
cmake -S . -B "$dir" "${args[@]}" | grep -E '^-- (Not found|OpenCV)' || true
# `all`: what cmake/exclude-unbuildable.cmake left out (the command-line tool
# and what needs it, without OpenCV imgcodecs/videoio/calib3d for arm64) is not
# in it. Test discovery (gtest_discover_tests) runs each program under qemu.
cmake --build "$dir" -j "$jobs"
lap "cross build"

# What runs: the unit and golden labels (and gpu with LIPPMANN_ARM64_GPU=1).
# What does not, and why:
#  - integration: the tests start lippmannd/lippmann themselves (posix_spawn of
#    an arm64 binary: no binfmt_misc, so "Exec format error"), and most need the
#    command-line tool, not built here;
#  - systemd, package: shell scripts that run the built daemon or package the
#    native tree (check-unit.sh, check-package.sh); the arm64 package is
#    packaging/build-deb.sh --arch arm64;
#  - vm: the VM suite boots amd64's kernel; style: architecture-free;
#  - bench: not built (timings under emulation measure qemu);
#  - by name, for the time alone (1 to 4.5 min each under qemu-user; together
#    about 30 CPU-min, four times the rest; they run natively in the Release
#    and asan steps, and their code runs here in the shorter tests of the same
#    programs): the five depths of DepthOfASingleLayer (the optics proof,
#    reconstructing rendered frames), two long room runs of RoomHardCases,
#    the Hard and Arm sets of Accuracy (the tracker's figures over many frames),
#    the webcam room runs and the codec eval (30-75 s each: rendering through
#    the webcam model; beside them the simulated cameras' timing tests fell
#    behind their rates).
labels='^(unit|golden)$'
[ "${LIPPMANN_ARM64_GPU:-0}" = 1 ] && labels='^(unit|golden|gpu)$'
slow='^(RealAndVirtualField/DepthOfASingleLayer\.|RoomHardCases\.(APersonWalkingBehindTheHand|ATipNearTheImageBorder)|Accuracy\.(Hard|Arm)$|WebcamRoom\.|Codec\.)'
[ "${LIPPMANN_ARM64_ALL:-0}" = 1 ] && slow='^$'
status=0
(cd "$dir" && ctest --output-on-failure -j "$jobs" --timeout 1500 -L "$labels" \
  -LE '^(integration|systemd|package|vm|style|bench)$' -E "$slow") || status=1
lap "tests under qemu-aarch64"

# 4. The arm64 package, as a board image takes it (docs/packaging.md): built
#    the Debian way, lintian clean, the daemon an aarch64 executable that
#    runs under qemu-aarch64.
if debs=$(LIPPMANN_SKIP_APT=1 bash packaging/build-deb.sh "$dir/package" --arch arm64); then
  deb=$(grep '/lippmannd_[^/]*_arm64\.deb$' <<<"$debs" || true)
  tmp=$(mktemp -d)
  if [ -n "$deb" ] && dpkg-deb -x "$deb" "$tmp" && file -b "$tmp/usr/sbin/lippmannd" | grep -q 'ARM aarch64' &&
     qemu-aarch64 "$tmp/usr/sbin/lippmannd" --help >/dev/null; then
    echo "test-arm64.sh: package ok: $(basename "$deb") ($(du -k "$deb" | cut -f1) KiB), Depends: $(dpkg-deb -f "$deb" Depends)"
  else
    echo "test-arm64.sh: FAILED: the arm64 package's daemon (${deb:-no lippmannd .deb in: $debs})"
    status=1
  fi
  rm -rf "$tmp"
else
  echo "test-arm64.sh: FAILED: packaging/build-deb.sh --arch arm64"
  status=1
  deb=""
fi
lap "arm64 package"

# 5. The arm64 board image and its VM test (about 3.5 min with the image's
#    Debian base cached, 10 min cold: docs/ci.md). LIPPMANN_ARM64_IMAGE=0
#    leaves it out.
if [ "${LIPPMANN_ARM64_IMAGE:-1}" = 0 ]; then
  echo "test-arm64.sh: the arm64 image test left out (LIPPMANN_ARM64_IMAGE=0)"
elif [ ! -x build/bin/lippmann ]; then
  echo "test-arm64.sh: SKIP the arm64 image test: it needs the Release tree's build/bin/lippmann (scripts/build.sh)"
elif [ -z "${deb:-}" ]; then
  echo "test-arm64.sh: FAILED: the arm64 image test has no arm64 package (step 4)"
  status=1
else
  rc=0
  LIPPMANN_IMAGE_ARCH=arm64 LIPPMANN_IMAGE_DEBS="$deb" bash tests/vm/run-image-test.sh . build || rc=$?
  case "$rc" in
    0) echo "test-arm64.sh: arm64 image ok (build/tests/vm/image-results-arm64/figures.txt)" ;;
    77) echo "test-arm64.sh: SKIP the arm64 image test: this machine lacks what it needs (named above)" ;;
    *) echo "test-arm64.sh: FAILED: the arm64 image test (build/tests/vm/image-results-arm64/)"; status=1 ;;
  esac
fi
lap "arm64 image"
exit "$status"
