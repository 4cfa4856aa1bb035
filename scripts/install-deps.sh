#!/usr/bin/env bash
# Installs every build and test dependency of Lippmann from Debian bookworm's
# packages. Run as root on a fresh machine; safe to run again (apt-get is
# idempotent). LIPPMANN_SKIP_APT=1 skips it (for machines set up by hand).
set -euo pipefail
[ "${LIPPMANN_SKIP_APT:-0}" = 1 ] && exit 0

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # CI's compiler cache and style checks (scripts/check-format.sh, check-tidy.sh)
  ccache clang-format-14 clang-tidy-14
  # libraries the code links against
  libopencv-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libglm-dev
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libgbm-dev libdrm-dev
  libgpiod-dev libcamera-dev libsystemd-dev
  # drivers: MJPEG decoding; the VM tests (Debian's kernel under qemu, its
  # headers and sources for the virtual drivers it lacks; v4l2loopback's source
  # and the kernel image itself are fetched by tests/vm/build-guest.sh)
  libjpeg-dev qemu-system-x86 busybox-static cpio kmod xz-utils linux-headers-amd64 linux-source-6.1
  v4l-utils gpiod libcamera-ipa libcamera-tools libdrm-tests
  # tests and benchmarks (matplotlib draws the benchmark figures: scripts/benchplot.py)
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev python3-matplotlib
  # OpenCV's sample photographs: the walls of the rooms set (tests/vision/rooms.h, docs/vision.md)
  opencv-doc
  # systemd tools for the unit checks (systemd-analyze); the packages are built
  # the Debian way (packaging/build-deb.sh: dpkg-buildpackage, debhelper 13) and
  # checked with lintian
  systemd dpkg-dev debhelper lintian
  # the fuzz build (scripts/fuzz.sh, docs/fuzz.md): libFuzzer is clang's, in the
  # compiler-rt archive libclang-rt-14-dev holds
  clang-14 libclang-rt-14-dev
  # the board image (packaging/build-image.sh, docs/image.md): the root from
  # Debian's archive, ext4 filled from directories, the GPT disk; its VM test
  # edits the test copy with debugfs and compares the panel with numpy/PIL
  debootstrap e2fsprogs fdisk python3-numpy python3-pil
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]}; run this script as root" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
