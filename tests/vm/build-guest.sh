#!/usr/bin/env bash
# Builds (or finds in the cache) what the VM tests boot: Debian's own kernel
# image, its module tree plus the virtual drivers Debian's config lacks (vkms,
# vimc, gpio-sim with irq_sim, v4l2loopback), and a busybox initramfs.
#
# Usage: build-guest.sh            prints the ready cache directory on stdout
#        build-guest.sh --arch arm64
#                                  the arm64 image test's part only: Debian's
#                                  arm64 kernel of the same version, its module
#                                  tree with vkms and gpio-sim (irq_sim)
#                                  cross-built (aarch64-linux-gnu-gcc-12
#                                  against Debian's arm64 headers, whose kbuild
#                                  helpers run through qemu-user), no initramfs
# Env:   LIPPMANN_VM_CACHE         cache root (default /var/cache/lippmann-vm)
#
# The cache entry is keyed by the kernel version, the kernel package version
# and a hash of this script and the guest init, so a change to either rebuilds.
# Exit 77 (with a message naming what is missing) when a tool or package is
# absent; exit 1 when something present fails to build.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cache_root="${LIPPMANN_VM_CACHE:-/var/cache/lippmann-vm}"
jobs="${LIPPMANN_VM_JOBS:-2}"

say() { echo "build-guest: $*" >&2; }
missing() { say "MISSING: $*"; exit 77; }
arch=amd64
if [ "${1:-}" = --arch ]; then arch=${2:?build-guest.sh: --arch needs amd64 or arm64}; fi
case "$arch" in amd64 | arm64) ;; *) say "--arch $arch: amd64 or arm64"; exit 2 ;; esac

if [ "$arch" = amd64 ]; then
  for tool in qemu-system-x86_64 cpio depmod modinfo dpkg-deb apt-get make gcc xz; do
    command -v "$tool" >/dev/null || missing "tool '$tool' (run scripts/install-deps.sh)"
  done
  [ -x /bin/busybox ] || missing "/bin/busybox (package busybox-static)"
  file_is_static=$(ldd /bin/busybox 2>&1 || true)
  case "$file_is_static" in *"not a dynamic"*) ;; *) missing "a static /bin/busybox (package busybox-static)";; esac
  cross=()
else
  for tool in depmod dpkg-deb apt-get make aarch64-linux-gnu-gcc-12 xz; do
    command -v "$tool" >/dev/null || missing "tool '$tool' (run scripts/install-deps.sh --arch arm64)"
  done
  grep -qx enabled /proc/sys/fs/binfmt_misc/qemu-aarch64 2>/dev/null ||
    missing "the qemu-aarch64 binfmt_misc entry (the arm64 headers' kbuild helpers are arm64 programs; packaging/build-image.sh --arch arm64 registers it)"
  cross=(CROSS_COMPILE=aarch64-linux-gnu-)
fi

# The kernel version is the one whose headers are installed (linux-headers-amd64
# depends on exactly one); the image must be the same version.
headers_pkg=$(dpkg-query -W -f='${Depends}' linux-headers-amd64 2>/dev/null | grep -o 'linux-headers-[0-9][^ ,]*-amd64' | head -1) \
  || true
[ -n "$headers_pkg" ] || missing "package linux-headers-amd64"
kver="${headers_pkg#linux-headers-}"
headers_dir="/usr/src/linux-headers-$kver"
[ -f "$headers_dir/Module.symvers" ] || missing "$headers_dir (package $headers_pkg)"
# arm64: the same ABI. Its headers' Makefile includes the -common headers
# (Architecture: all) from /usr/src, which linux-headers-amd64 installed.
if [ "$arch" = arm64 ]; then
  abi=${kver%-amd64}
  kver=$abi-arm64
fi
src_tar=/usr/src/linux-source-6.1.tar.xz
[ -f "$src_tar" ] || missing "$src_tar (package linux-source-6.1)"
pkg_ver=$(dpkg-query -W -f='${Version}' "$headers_pkg")
src_ver=$(dpkg-query -W -f='${Version}' linux-source-6.1 2>/dev/null || echo unknown)
[ "$src_ver" = "$pkg_ver" ] || say "warning: linux-source-6.1 $src_ver differs from $headers_pkg $pkg_ver"

script_hash=$(sha256sum <"$0" | cut -c1-12)
key="$kver-$pkg_ver-$script_hash"
[ "$arch" = amd64 ] || key="$arch-$key"
dest="$cache_root/$key"

# The initramfs (busybox, the 9p/virtio modules needed to reach the host root,
# the init script) is cheap and keyed by the init script's hash on its own.
build_initramfs() {  # cache-entry
  local entry="$1" init_hash ird
  init_hash=$(sha256sum <"$here/guest-init.sh" | cut -c1-12)
  [ -f "$entry/initramfs-$init_hash.cpio.gz" ] && { ln -sf "initramfs-$init_hash.cpio.gz" "$entry/initramfs.cpio.gz"; return; }
  ird=$(mktemp -d "$entry/.initramfs-XXXXXX")
  mkdir -p "$ird"/{bin,dev,proc,sys,host,modules,tmp}
  cp /bin/busybox "$ird/bin/busybox"
  for a in sh mount umount mkdir insmod poweroff cat echo sleep chroot ln mknod grep seq tee; do
    ln -s busybox "$ird/bin/$a"
  done
  : >"$ird/modules/order"
  for m in virtio_pci 9pnet_virtio 9p; do
    modprobe -S "$kver" -d "$entry/root" --show-depends "$m" | while read -r kw path _; do
      [ "$kw" = insmod ] || continue
      base=$(basename "$path")
      grep -qx "$base" "$ird/modules/order" && continue
      cp "$path" "$ird/modules/$base" 2>/dev/null || cp "$entry/root$path" "$ird/modules/$base"
      echo "$base" >>"$ird/modules/order"
    done
  done
  cp "$here/guest-init.sh" "$ird/init"
  chmod +x "$ird/init"
  rm -f "$entry"/initramfs-*.cpio.gz
  (cd "$ird" && find . | cpio -o -H newc --quiet | gzip -1 >"$entry/initramfs-$init_hash.cpio.gz")
  rm -rf "$ird"
  ln -sf "initramfs-$init_hash.cpio.gz" "$entry/initramfs.cpio.gz"
}

if [ -f "$dest/ready" ]; then
  [ "$arch" = amd64 ] && build_initramfs "$dest"
  say "cached: $dest"
  echo "$dest"
  exit 0
fi

mkdir -p "$cache_root"
work=$(mktemp -d "$cache_root/.build-XXXXXX")
trap 'rm -rf "$work"' EXIT
log="$work/build.log"
say "building $key in $work (log: $log)"
start=$(date +%s)

# 1. Debian's kernel image and v4l2loopback's source, straight from the archive
#    (arm64: the kernel, its headers and kbuild instead).
pkgs=("linux-image-$kver=$pkg_ver" v4l2loopback-dkms)
[ "$arch" = amd64 ] ||
  pkgs=("linux-image-$kver:arm64=$pkg_ver" "linux-headers-$kver:arm64=$pkg_ver" "linux-kbuild-6.1:arm64=$pkg_ver")
download() { (cd "$work" && apt-get download -q "${pkgs[@]}" >>"$log" 2>&1); }
# A machine whose package lists are missing or stale: refresh them once (as root).
download || { [ "$(id -u)" -eq 0 ] && apt-get update -qq >>"$log" 2>&1 && download; } \
  || { tail -5 "$log" >&2; missing "the archive's ${pkgs[*]} (apt-get download failed)"; }
mkdir -p "$work/root" "$work/v4l2loopback"
dpkg-deb -x "$work"/linux-image-"$kver"_*.deb "$work/root"
if [ "$arch" = amd64 ]; then
  dpkg-deb -x "$work"/v4l2loopback-dkms_*.deb "$work/v4l2loopback"
else
  # The arm64 headers beside the module tree (their scripts/ links are relative).
  mkdir -p "$work/hdr"
  dpkg-deb -x "$work"/linux-headers-"$kver"_*.deb "$work/hdr"
  dpkg-deb -x "$work"/linux-kbuild-6.1_*.deb "$work/hdr"
  headers_dir="$work/hdr/usr/src/linux-headers-$kver"
  [ -f "$headers_dir/Module.symvers" ] || { say "no Module.symvers in linux-headers-$kver:arm64"; exit 1; }
fi
rm -f "$work"/*.deb
moddir="$work/root/lib/modules/$kver"
[ -d "$moddir" ] || moddir="$work/root/usr/lib/modules/$kver"
[ -d "$moddir" ] || { say "no module tree in linux-image-$kver"; exit 1; }

# 2. The drivers' sources from Debian's kernel source tarball.
tar -xJf "$src_tar" -C "$work" --wildcards \
  'linux-source-6.1/drivers/gpu/drm/vkms/*' \
  'linux-source-6.1/drivers/media/test-drivers/vimc/*' \
  'linux-source-6.1/drivers/gpio/gpio-sim.c' 'linux-source-6.1/drivers/gpio/gpiolib.h' \
  'linux-source-6.1/kernel/irq/irq_sim.c'
src="$work/linux-source-6.1"

build_module() {  # name dir make-args...
  local name="$1" dir="$2"
  shift 2
  say "module $name"
  if ! make -C "$headers_dir" M="$dir" -j"$jobs" "${cross[@]}" "$@" modules >>"$log" 2>&1; then
    tail -30 "$log" >&2
    say "FAILED to build module $name against $headers_dir (log above)"
    exit 1
  fi
}

# irq_sim is bool in Kconfig (built in or absent); Debian has it absent, and
# gpio-sim needs it. Build it as a module: irq_to_desc() is not exported, so
# hand the interrupt to the generic entry point instead.
mkdir -p "$work/m/irq_sim" "$work/m/gpio_sim"
sed -e 's/handle_simple_irq(irq_to_desc(irqnum))/generic_handle_irq(irqnum)/' \
  "$src/kernel/irq/irq_sim.c" >"$work/m/irq_sim/irq_sim.c"
grep -q 'generic_handle_irq(irqnum)' "$work/m/irq_sim/irq_sim.c" || { say "irq_sim.c patch did not apply"; exit 1; }
printf '\nMODULE_LICENSE("GPL");\nMODULE_DESCRIPTION("interrupt simulator, built out of tree for the Lippmann VM tests");\n' \
  >>"$work/m/irq_sim/irq_sim.c"
echo 'obj-m := irq_sim.o' >"$work/m/irq_sim/Kbuild"
build_module irq_sim "$work/m/irq_sim"

cp "$src/drivers/gpio/gpio-sim.c" "$src/drivers/gpio/gpiolib.h" "$work/m/gpio_sim/"
echo 'obj-m := gpio-sim.o' >"$work/m/gpio_sim/Kbuild"
build_module gpio-sim "$work/m/gpio_sim" KBUILD_EXTRA_SYMBOLS="$work/m/irq_sim/Module.symvers"

build_module vkms "$src/drivers/gpu/drm/vkms" CONFIG_DRM_VKMS=m
mkdir -p "$moddir/extra"
cp "$work/m/irq_sim/irq_sim.ko" "$work/m/gpio_sim/gpio-sim.ko" "$src/drivers/gpu/drm/vkms/vkms.ko" "$moddir/extra/"
# The cameras' drivers: the VM suite's (amd64); the image test needs none.
if [ "$arch" = amd64 ]; then
  build_module vimc "$src/drivers/media/test-drivers/vimc" CONFIG_VIDEO_VIMC=m
  v4l2l_src=$(echo "$work"/v4l2loopback/usr/src/v4l2loopback-*)
  build_module v4l2loopback "$v4l2l_src" KERNELRELEASE="$kver"
  cp "$src/drivers/media/test-drivers/vimc/vimc.ko" "$v4l2l_src/v4l2loopback.ko" "$moddir/extra/"
fi
depmod -b "$work/root" "$kver"

# 3. Publish atomically: the kernel and the module tree (root/).
cp "$work"/root/boot/vmlinuz-"$kver" "$work/vmlinuz"
echo "$kver" >"$work/kernel-version"
rm -rf "$work/linux-source-6.1" "$work/v4l2loopback" "$work/m" "$work/hdr"
say "built in $(( $(date +%s) - start )) s"
touch "$work/ready"
rm -rf "$dest"
mv "$work" "$dest"
trap - EXIT
# Older entries for this kernel (an earlier version of this script) are dead weight.
for old in "${dest%-"$pkg_ver-$script_hash"}"-*; do
  [ "$old" = "$dest" ] || rm -rf "$old"
done
[ "$arch" = amd64 ] && build_initramfs "$dest"
echo "$dest"
