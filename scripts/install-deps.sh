#!/usr/bin/env bash
# Installs every build and test dependency of Lippmann from Debian bookworm's
# packages. Run as root on a fresh machine; safe to run again (apt-get is
# idempotent). LIPPMANN_SKIP_APT=1 skips it (for machines set up by hand).
#
# Usage: install-deps.sh                the native (amd64) build and every test
#        install-deps.sh --arch arm64   the arm64 cross build beside it
#                                       (scripts/test-arm64.sh, docs/arm64.md)
set -euo pipefail
[ "${LIPPMANN_SKIP_APT:-0}" = 1 ] && exit 0

arch=
case "${1:-}" in
  --arch) arch="${2:?install-deps.sh: --arch needs an architecture (arm64)}" ;;
  "") ;;
  *) echo "install-deps.sh: unknown argument '$1' (--arch arm64)" >&2; exit 2 ;;
esac
if [ -n "$arch" ] && [ "$arch" != arm64 ]; then
  echo "install-deps.sh: unknown architecture '$arch' (arm64)" >&2
  exit 2
fi

if [ "$arch" = arm64 ]; then
  # The cross set: Debian's cross toolchain, qemu-user to run the tests, and the
  # arm64 (multiarch, Multi-Arch: same) -dev packages of what the daemon and the
  # tests link, installed beside the native ones. Why each co-installs, and
  # what cannot (OpenCV imgcodecs, videoio, calib3d: GDAL and GDCM are not
  # Multi-Arch, so the command-line tool is not cross-built here): docs/arm64.md.
  packages=(
    crossbuild-essential-arm64 qemu-user pkgconf:arm64
    # OpenCV: the modules the daemon and the tracker link, one -dev package each
    # (libopencv-dev, with OpenCV's CMake config, is not Multi-Arch:
    # cmake/opencv-multiarch stands in for it)
    libopencv-core-dev:arm64 libopencv-imgproc-dev:arm64 libopencv-video-dev:arm64
    libtomlplusplus-dev:arm64
    # header-only, Architecture: all (Multi-Arch: foreign): the native package serves
    libcli11-dev nlohmann-json3-dev libglm-dev
    libegl-dev:arm64 libgles-dev:arm64 libgbm-dev:arm64 libdrm-dev:arm64
    libgpiod-dev:arm64 libcamera-dev:arm64 libsystemd-dev:arm64
    # the image codecs of formats/ (libpng, libjpeg-turbo, zlib)
    libpng-dev:arm64 libjpeg-dev:arm64 zlib1g-dev:arm64
    # the GPU tests' headless EGL under qemu-user: Mesa's llvmpipe for arm64
    libegl-mesa0:arm64 libgl1-mesa-dri:arm64
    # tests and benchmarks
    libgtest-dev:arm64 libgmock-dev:arm64 librapidcheck-dev:arm64 libbenchmark-dev:arm64
    # the arm64 board image (packaging/build-image.sh --arch arm64) and its VM
    # test: the chroot's maintainer scripts through binfmt_misc (the static
    # qemu, flag F), the Pi's FAT boot partition made without loop devices,
    # the image booted under qemu-system-aarch64 -M virt
    qemu-user-static qemu-system-arm dosfstools mtools
  )
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    if [ "$(id -u)" -ne 0 ]; then
      echo "install-deps: arm64 is not a dpkg architecture here; run this script as root" >&2
      exit 1
    fi
    dpkg --add-architecture arm64
    apt-get update -qq
  fi
else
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
  # a block map beside each image, for writing it to an SD card (bmaptool copy)
  bmap-tools
  # the image with slots: its EFI partition made without loop devices, the
  # UEFI firmware its test boots through, the RAUC bundles (build-bundle.sh)
  dosfstools mtools ovmf openssl rauc squashfs-tools
)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present${arch:+ ($arch)}"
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
