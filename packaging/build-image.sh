#!/usr/bin/env bash
# Builds the Lippmann board image: a disk with a read-only root and a small
# writable state partition, from Debian's packages (debootstrap, minbase,
# bookworm) and the project's .debs installed with apt inside the chroot.
#   amd64: GPT: the EFI system partition (GRUB and its boot selection), two
#          root slots A and B for RAUC (B empty until the first update), the
#          state partition (--slots ab, the default; docs/image.md, "Updates");
#          or with --slots none one root and the state partition, a PC or a
#          VM loading the kernel (OUT.vmlinuz, OUT.initrd below).
#   arm64: MBR, a FAT boot partition first (Debian's raspi-firmware: the Pi's
#          firmware, config.txt, cmdline.txt, the kernel, initramfs and device
#          trees), then the root and the state partition. Built on an amd64
#          machine through qemu-user (binfmt_misc); docs/image.md.
#
# Usage: build-image.sh OUT.img --deb FILE [--deb FILE...] [--arch amd64|arm64]
#                       [--slots ab|none] [--keyring CERT.pem]
#                       [--kernel linux-image-KVER=PKGVER] [--mirror URL]
#        build-image.sh --base-key --deb FILE...   prints the base's cache key
# Writes OUT.img, and beside it what a bootloader loads from the image's /boot:
#   OUT.vmlinuz, OUT.initrd, OUT.cmdline (the kernel command line), and
#   OUT.manifest (kernel, package versions, partition UUIDs); OUT.bmap when
#   bmaptool is installed (writing to an SD card: docs/image.md).
# --keyring: the certificate RAUC checks bundles against (--slots ab). Without
#   it, a development key made once in $LIPPMANN_IMAGE_CACHE/dev-signing/ is
#   used (packaging/build-bundle.sh signs with the same): not for a fleet.
# Env: LIPPMANN_IMAGE_CACHE (default /var/cache/lippmann-image)
#
# The debootstrap result with the kernel, Mesa and the .debs' dependencies
# installed is cached, keyed by the package list (the fixed one below, the
# kernel, the .debs' Depends) and this script's hash; a warm build only copies
# it, installs the .debs (offline) and makes the filesystems. Layout, kernel
# and figures: docs/image.md.
# Exit 77 (with a message naming it) when a tool is missing or the archive is
# unreachable; 1 when something present fails.
set -euo pipefail
say() { echo "build-image: $*" >&2; }
missing() { say "MISSING: $*"; exit 77; }
usage() { sed -n '15,20p' "$0" >&2; exit 2; }

[ $# -ge 1 ] || usage
key_only=0
if [ "$1" = --base-key ]; then key_only=1; out=/nonexistent.img; else out=$(realpath -m "$1"); fi
shift
debs=()
arch=$(dpkg --print-architecture)
kernel=""
slots=""
keyring=""
mirror=http://deb.debian.org/debian
suite=bookworm
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) debs+=("$(realpath "$2")"); shift 2 ;;
    --arch) arch=$2; shift 2 ;;
    --kernel) kernel=$2; shift 2 ;;
    --slots) slots=$2; shift 2 ;;
    --keyring) keyring=$(realpath "$2"); shift 2 ;;
    --mirror) mirror=$2; shift 2 ;;
    *) usage ;;
  esac
done
[ ${#debs[@]} -gt 0 ] || { say "give at least one --deb FILE"; usage; }
native=$(dpkg --print-architecture)
case "$arch" in
  "$native" | arm64) ;;
  *) say "the image is built for $native (this machine) or arm64, not $arch"; exit 2 ;;
esac
# The Pi boots from its firmware, which has no A/B selection of ours yet
# (U-Boot or the firmware's tryboot: docs/image.md): arm64 images have one root.
[ -n "$slots" ] || slots=$([ "$arch" = arm64 ] && echo none || echo ab)
case "$slots:$arch" in
  none:* | ab:amd64) ;;
  ab:*) say "--slots ab: the A/B boot selection is GRUB's on amd64 only; $arch images use --slots none (docs/image.md)"; exit 2 ;;
  *) say "--slots $slots: ab or none"; exit 2 ;;
esac
[ -z "$keyring" ] || [ -f "$keyring" ] || { say "--keyring $keyring: no such file"; exit 2; }
[ "$(id -u)" -eq 0 ] || missing "root (debootstrap and chroot)"
tools=(debootstrap mkfs.ext4 tune2fs sfdisk dd chroot sha256sum dpkg-deb)
[ "$arch" = arm64 ] || [ "$slots" = ab ] && tools+=(mkfs.vfat mcopy)
[ "$slots" = ab ] && tools+=(openssl)
for tool in "${tools[@]}"; do
  command -v "$tool" >/dev/null || missing "tool '$tool' (run scripts/install-deps.sh; for arm64 with --arch arm64)"
done
# A foreign root runs its maintainer scripts through qemu-user: binfmt_misc
# with qemu-user-static's qemu-aarch64 entry (flag F: the interpreter is
# opened when registered, so a chroot needs no copy of it).
if [ "$arch" != "$native" ]; then
  bm=/proc/sys/fs/binfmt_misc
  [ -e "$bm/register" ] || mount -t binfmt_misc binfmt_misc "$bm" 2>/dev/null ||
    missing "binfmt_misc (mount -t binfmt_misc binfmt_misc $bm failed)"
  if ! grep -qx enabled "$bm/qemu-aarch64" 2>/dev/null; then
    conf=/usr/lib/binfmt.d/qemu-aarch64.conf
    [ -f "$conf" ] || missing "$conf (package qemu-user-static)"
    cat "$conf" >"$bm/register" 2>/dev/null || true
    grep -qx enabled "$bm/qemu-aarch64" 2>/dev/null || missing "the qemu-aarch64 binfmt_misc entry (registering $conf failed)"
  fi
  grep -q '^flags:.*F' "$bm/qemu-aarch64" ||
    missing "a qemu-aarch64 binfmt entry with flag F (qemu-user-static's; this one: $(grep '^interpreter' "$bm/qemu-aarch64"))"
fi

# The kernel: by default exactly the one the VM suite boots (tests/vm/
# build-guest.sh: the version linux-headers-amd64 installed), so the test's
# out-of-tree modules fit it; for arm64 the same ABI and version built for
# arm64; without those headers Debian's current one.
if [ -z "$kernel" ]; then
  headers_pkg=$(dpkg-query -W -f='${Depends}' "linux-headers-$native" 2>/dev/null |
                grep -o "linux-headers-[0-9][^ ,]*-$native" | head -1) || true
  if [ -n "$headers_pkg" ]; then
    abi=${headers_pkg#linux-headers-}
    kernel="linux-image-${abi%-"$native"}-$arch=$(dpkg-query -W -f='${Version}' "$headers_pkg")"
  else
    kernel="linux-image-$arch"
  fi
fi

# What the appliance runs besides the .debs: systemd as PID 1 with udev (the
# GPIO rule, device links) and dbus (systemctl, logind-free), kmod (module
# autoloading), the kernel with an initramfs (initramfs-tools: the root is
# found by UUID), and Mesa (the daemon draws with the GPU into the panel
# through GBM; the .deb only recommends it, and images install without
# recommends).
# arm64 adds the Pi's boot files (raspi-firmware, in non-free-firmware: the
# firmware blobs are not free software).
base_pkgs=(systemd-sysv udev dbus kmod)
extra_pkgs=(initramfs-tools zstd "$kernel" libegl-mesa0 libgl1-mesa-dri libgbm1)
components=main
# amd64 adds RAUC (the updates between the slots) with grub-editenv, its grub
# backend's tool, and GRUB's EFI modules (the image's GRUB is made from its
# own packages); in every amd64 base, so both layouts share it.
[ "$arch" = amd64 ] && extra_pkgs+=(rauc grub-common grub-efi-amd64-bin)
if [ "$arch" = arm64 ]; then
  extra_pkgs+=(raspi-firmware)
  components="main non-free-firmware"
fi

# The .debs' dependencies go into the cached base (apt-get satisfy), except
# those on each other: a warm build then installs the .debs offline.
names=()
for d in "${debs[@]}"; do names+=("$(dpkg-deb -f "$d" Package)"); done
deps=()
for d in "${debs[@]}"; do
  for field in Pre-Depends Depends; do
    v=$(dpkg-deb -f "$d" "$field")
    [ -n "$v" ] || continue
    IFS=, read -ra clauses <<<"$v"
    for c in "${clauses[@]}"; do
      c=$(echo "$c" | sed 's/^ *//; s/ *$//')
      own=0
      for n in "${names[@]}"; do [[ "$c" =~ (^|[|[:space:]])$n([[:space:]]|\(|$) ]] && own=1; done
      [ "$own" -eq 1 ] || deps+=("$c")
    done
  done
done
dep_list=$(printf '%s\n' "${deps[@]}" | sort -u | paste -sd, -)

cache="${LIPPMANN_IMAGE_CACHE:-/var/cache/lippmann-image}"
# The key: the package lists and the text of step 1 below, from its "# --- 1."
# line to the "# --- 2." line included (what makes the
# base), so a change elsewhere in this script does not cost a cold build.
key=$( { echo "$suite $arch $mirror"; echo "${base_pkgs[*]}"; echo "${extra_pkgs[*]}"; echo "$dep_list";
         sed -n '/^# --- 1\./,/^# --- 2\./p' "$0"; } | sha256sum | cut -c1-16)
[ "$key_only" -eq 0 ] || { echo "$key"; exit 0; }
base="$cache/base-$arch-$key"
mkdir -p "$cache"
start=$(date +%s)

mounted=()
cleanup() {
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
  [ -n "${work:-}" ] && rm -rf "$work"
}
trap cleanup EXIT
mount_in() {  # root: what apt and the maintainer scripts need in a chroot
  mount -t proc proc "$1/proc" && mounted+=("$1/proc")
  mount -t sysfs sysfs "$1/sys" && mounted+=("$1/sys")
  mount --bind /dev "$1/dev" && mounted+=("$1/dev")
  mount --bind /dev/pts "$1/dev/pts" && mounted+=("$1/dev/pts")
}
unmount_all() {
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount "${mounted[i]}"; done
  mounted=()
}
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive LC_ALL=C "$@"; }

# --- 1. the base: debootstrap + kernel + Mesa + the .debs' dependencies (cached)
if [ ! -f "$base/ready" ]; then
  work=$(mktemp -d "$cache/.base-XXXXXX")
  root=$work/root
  log=$work/base.log
  say "cold build of the base $key (log: $log)"
  if ! debootstrap --variant=minbase --arch="$arch" --include="$(IFS=,; echo "${base_pkgs[*]}")" \
       "$suite" "$root" "$mirror" >"$log" 2>&1; then
    tail -15 "$log" >&2
    grep -qiE 'Failed getting release|Could not resolve|Temporary failure|unable to fetch' "$log" &&
      missing "the Debian archive $mirror (debootstrap could not download; no network?)"
    say "debootstrap failed (log above)"
    exit 1
  fi
  cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror $suite $components
deb $mirror $suite-updates $components
deb http://deb.debian.org/debian-security $suite-security $components
EOF
  # Nothing starts in the chroot (invoke-rc.d asks this).
  printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
  chmod 0755 "$root/usr/sbin/policy-rc.d"
  # The initramfs is made once, after every package is in (below), not at the
  # kernel's install and again at each trigger: under qemu-user one run costs
  # minutes. update-initramfs is diverted meanwhile, as live-build does.
  in_root dpkg-divert --local --rename --add /usr/sbin/update-initramfs >>"$log" 2>&1
  printf '#!/bin/sh\necho "update-initramfs: deferred by build-image.sh"\n' >"$root/usr/sbin/update-initramfs"
  chmod 0755 "$root/usr/sbin/update-initramfs"
  mount_in "$root"
  in_root apt-get update -q >>"$log" 2>&1 || { tail -5 "$log" >&2; missing "the Debian archive (apt-get update failed in the chroot)"; }
  in_root apt-get install -y -q --no-install-recommends "${extra_pkgs[@]}" >>"$log" 2>&1 ||
    { tail -15 "$log" >&2; say "installing ${extra_pkgs[*]} failed"; exit 1; }
  if [ -n "$dep_list" ]; then
    in_root apt-get satisfy -y -q --no-install-recommends "$dep_list" >>"$log" 2>&1 ||
      { tail -15 "$log" >&2; say "installing the .debs' dependencies failed: $dep_list"; exit 1; }
  fi
  rm -f "$root/usr/sbin/update-initramfs"
  in_root dpkg-divert --local --rename --remove /usr/sbin/update-initramfs >>"$log" 2>&1
  # arm64: the initramfs holds only the drivers that reach the root (the Pi's
  # SD card and USB, virtio for the VM test), not MODULES=most: under
  # qemu-user 42 s instead of 10.8 min, 6.5 MB instead of 30 MB. Everything
  # else loads from the root (docs/image.md).
  if [ "$arch" = arm64 ]; then
    sed -i 's/^MODULES=.*/MODULES=list/' "$root/etc/initramfs-tools/initramfs.conf"
    printf '%s\n' "# Lippmann board image (packaging/build-image.sh): the drivers that reach the root" \
      ext4 crc32c_generic sdhci-iproc bcm2835 reset-raspberrypi xhci-pci usb-storage uas \
      virtio_pci virtio_mmio virtio_blk >>"$root/etc/initramfs-tools/modules"
  fi
  for v in "$root"/lib/modules/*; do
    v=$(basename "$v")
    in_root update-initramfs -c -k "$v" >>"$log" 2>&1 ||
      { tail -15 "$log" >&2; say "update-initramfs -c -k $v failed"; exit 1; }
  done
  in_root apt-get clean
  unmount_all
  rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/*.bin
  say "base built in $(( $(date +%s) - start )) s"
  touch "$work/ready"
  # Older bases of this architecture are dead weight (about a GB each).
  for old in "$cache/base-$arch-"*; do [ "$old" = "$base" ] || rm -rf "$old"; done
  mv "$work" "$base"
  work=""
else
  say "base cached: $base"
fi

# --- 2. the image's root: a copy of the base, the .debs installed with apt ----
work=$(mktemp -d "$cache/.image-XXXXXX")
root=$work/root
# An overlay over the cached base (nothing copied); a copy where overlayfs
# cannot be mounted.
mkdir -p "$root" "$work/upper" "$work/ovl-work"
if mount -t overlay overlay -o "lowerdir=$base/root,upperdir=$work/upper,workdir=$work/ovl-work" "$root" 2>/dev/null; then
  mounted+=("$root")
else
  rmdir "$root"
  cp -a "$base/root" "$root"
fi
mkdir -p "$root/tmp/debs"
cp "${debs[@]}" "$root/tmp/debs/"
mount_in "$root"
ilog=$work/install.log
in_root sh -c 'apt-get install -y -q --no-install-recommends /tmp/debs/*.deb' >"$ilog" 2>&1 ||
  { cat "$ilog" >&2; say "installing the .debs failed"; exit 1; }
rm -rf "$root/tmp/debs"

# The appliance must be enabled by its package (debhelper's deb-systemd-helper
# enables in a chroot).
enabled_by=package
for unit in lippmann.service lippmannd.service; do
  [ -f "$root/lib/systemd/system/$unit" ] || continue
  if ! in_root systemctl is-enabled -q "$unit" 2>/dev/null; then
    # Not papered over here: an image whose package does not enable its
    # unit boots to a blank panel, and the VM test says so.
    say "WARNING: the package left $unit disabled in the chroot: the image will not start it"
    enabled_by="nobody (the package left it disabled)"
  fi
done
# The chroot's mounts go (the overlay, if any, stays until the end).
keep=()
for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
  if [ "${mounted[i]}" = "$root" ]; then keep=("$root"); else umount "${mounted[i]}"; fi
done
mounted=("${keep[@]}")

# --- 3. read-only root configuration ------------------------------------------
root_uuid=$(cat /proc/sys/kernel/random/uuid)
state_uuid=$(cat /proc/sys/kernel/random/uuid)
disk_uuid=$(cat /proc/sys/kernel/random/uuid)
kver=$(find "$root/boot" -maxdepth 1 -name 'vmlinuz-*' -printf '%f\n' | sed 's/^vmlinuz-//' | sort -V | tail -1)
if [ -z "$kver" ] || [ ! -f "$root/boot/initrd.img-$kver" ]; then say "no kernel/initramfs in the image's /boot"; exit 1; fi
# data=journal on the state partition: the daemon's saves are temp + fsync +
# rename + fsync of the directory, which is atomic on ext4 in any mode; with
# data=journal a file's data goes through the journal too, so after a power
# cut a file is whole (old or new) even for a writer that did not fsync, at
# the cost of writing the few KB of calibration twice. nodelalloc is implied.
# With slots the root is not in fstab: each slot holds the same filesystem
# (the bundle's), so the kernel command line names the slot's partition
# (root=PARTUUID=..., ro) and nothing else may.
# The state partition is then named by its partition label: a bundle's root,
# built elsewhere, must mount the board's own state partition.
root_line="UUID=$root_uuid  /                  ext4   ro,noatime,errors=remount-ro              0 1"
state_dev="UUID=$state_uuid"
if [ "$slots" = ab ]; then
  root_line="# / is the booted slot's partition (GRUB's root=PARTUUID=..., read-only): not listed here"
  state_dev=PARTLABEL=lippmann-state
fi
cat >"$root/etc/fstab" <<EOF
# Lippmann board image (packaging/build-image.sh, docs/image.md)
$root_line
$state_dev /var/lib/lippmann  ext4   rw,noatime,nodev,nosuid,noexec,data=journal,errors=remount-ro 0 2
tmpfs            /tmp               tmpfs  nodev,nosuid,mode=1777,size=64m           0 0
tmpfs            /var/tmp           tmpfs  nodev,nosuid,mode=1777,size=16m           0 0
EOF
# arm64: the Pi's boot partition, the files raspi-firmware put in /boot/firmware
# (a mount point on the root). Mounted read-only: nothing writes it but a
# kernel or firmware upgrade, done with the root remounted rw (docs/image.md);
# nofail, so a board whose card lost it still boots what it loaded.
boot_id=""
if [ "$arch" = arm64 ]; then
  boot_id=$(od -An -N4 -tx4 /dev/urandom | tr -d ' ' | tr 'a-f' 'A-F')
  for f in config.txt "vmlinuz-$kver" "initrd.img-$kver" bcm2711-rpi-4-b.dtb start4.elf; do
    [ -f "$root/boot/firmware/$f" ] || { say "raspi-firmware left no $f in /boot/firmware"; exit 1; }
  done
  echo "UUID=${boot_id:0:4}-${boot_id:4:4} /boot/firmware vfat ro,noatime,nofail,umask=0022,x-systemd.device-timeout=10s 0 2" \
    >>"$root/etc/fstab"
  # The Pi's kernel command line, the root by UUID (an SD card or a USB disk
  # alike), read-only as the fstab says; raspi-firmware rewrites cmdline.txt
  # from these files at every kernel upgrade.
  cat >"$root/etc/default/raspi-firmware" <<EOF
# Lippmann board image (packaging/build-image.sh): see raspi-firmware's own
# /usr/share/doc/raspi-firmware for the keys.
ROOTPART="UUID=$root_uuid"
CONSOLES="ttyS1,115200 tty0"
EOF
  echo "rootfstype=ext4 ro panic=-1" >"$root/etc/default/raspi-extra-cmdline"
  mkdir -p "$work/boot"
  cp -a "$root/boot/firmware/." "$work/boot/"
  find "$root/boot/firmware" -mindepth 1 -delete
  # What raspi-firmware makes of those files (its z50 hook); the later "ro"
  # wins over its fixed "rw".
  echo "console=ttyS1,115200 console=tty0 root=UUID=$root_uuid rw fsck.repair=yes net.ifnames=0 cma=64M rootwait rootfstype=ext4 ro panic=-1" \
    >"$work/boot/cmdline.txt"
fi
# amd64 with slots: GRUB on the EFI system partition chooses slot A or B
# (packaging/grub-ab.cfg, its state in grubenv beside it); RAUC installs
# bundles into the other slot and keeps grubenv (docs/image.md, "Updates").
# The EFI partition is mounted on demand (an automount, unmounted after 30 s
# idle): it is written only by RAUC's grub-editenv and GRUB's own tries.
efi_id="" slot_a="" slot_b=""
if [ "$slots" = ab ]; then
  efi_id=$(od -An -N4 -tx4 /dev/urandom | tr -d ' ' | tr 'a-f' 'A-F')
  slot_a=$(cat /proc/sys/kernel/random/uuid)
  slot_b=$(cat /proc/sys/kernel/random/uuid)
  echo "PARTLABEL=lippmann-efi /boot/efi vfat rw,noatime,nofail,umask=0077,x-systemd.automount,x-systemd.idle-timeout=30 0 2" \
    >>"$root/etc/fstab"
  mkdir -p "$root/boot/efi" "$work/efi/EFI/BOOT" "$root/etc/rauc"
  # GRUB from the image's own packages: the modules the script uses.
  in_root grub-mkimage -O x86_64-efi -o /tmp/BOOTX64.EFI -p /EFI/BOOT \
    part_gpt fat ext2 normal linux echo test loadenv configfile regexp serial terminal gzio efi_gop all_video ||
    { say "grub-mkimage in the image failed"; exit 1; }
  mv "$root/tmp/BOOTX64.EFI" "$work/efi/EFI/BOOT/BOOTX64.EFI"
  sed -e "s/@ROOT_A@/$slot_a/; s/@ROOT_B@/$slot_b/" "$(dirname "$0")/grub-ab.cfg" >"$work/efi/EFI/BOOT/grub.cfg"
  # Slot A good and preferred, B empty (not bootable) until the first install.
  in_root grub-editenv /tmp/grubenv create
  in_root grub-editenv /tmp/grubenv set ORDER="A B" A_OK=1 A_TRY=0 B_OK=0 B_TRY=0
  mv "$root/tmp/grubenv" "$work/efi/EFI/BOOT/grubenv"
  # The keyring RAUC checks every bundle against: the given certificate, or
  # the development key's (made once, kept in the cache, used by
  # build-bundle.sh too). A fleet's key stays off the build tree: docs/image.md.
  if [ -z "$keyring" ]; then
    dev="$cache/dev-signing"
    if [ ! -f "$dev/cert.pem" ]; then
      mkdir -p "$dev" && chmod 0700 "$dev"
      openssl req -x509 -newkey rsa:3072 -nodes -keyout "$dev/key.pem" -out "$dev/cert.pem" -days 36500 \
        -subj "/O=Lippmann development/CN=Lippmann development signing key (not for a fleet)" 2>/dev/null ||
        { say "openssl could not make the development signing key"; exit 1; }
    fi
    keyring="$dev/cert.pem"
    say "bundles are checked against the DEVELOPMENT key $keyring (give --keyring CERT.pem for a fleet)"
  fi
  cp "$keyring" "$root/etc/rauc/keyring.pem"
  cat >"$root/etc/rauc/system.conf" <<EOF
# Lippmann board image (packaging/build-image.sh --slots ab, docs/image.md).
[system]
compatible=lippmann-board-$arch
bootloader=grub
grubenv=/boot/efi/EFI/BOOT/grubenv
# The root is read-only: RAUC mounts bundles and slots under /run.
mountprefix=/run/rauc
bundle-formats=-plain

[keyring]
path=/etc/rauc/keyring.pem

# By partition label, the same on every board (this file comes with each
# bundle's root); GRUB's command line names the partitions' UUIDs.
[slot.rootfs.0]
device=/dev/disk/by-partlabel/lippmann-root-a
type=ext4
bootname=A

[slot.rootfs.1]
device=/dev/disk/by-partlabel/lippmann-root-b
type=ext4
bootname=B
EOF
  # RAUC's service, activation and bus policy (Debian's rauc 1.8 ships the
  # program alone), the boot's proof (lippmann-mark-good.service after READY)
  # and what counts a failed try (lippmann-slot: a daemon whose restarts run
  # out before READY, or a boot not proven in time): packaging/slots/.
  sl="$(dirname "$0")/slots"
  sd="$root/etc/systemd/system"
  mkdir -p "$root/usr/share/dbus-1/system-services" "$root/etc/dbus-1/system.d" "$root/usr/libexec" \
    "$sd/lippmann.service.d" "$sd/multi-user.target.wants" "$sd/timers.target.wants"
  install -m 0644 "$sl/de.pengutronix.rauc.service" "$root/usr/share/dbus-1/system-services/"
  install -m 0644 "$sl/de.pengutronix.rauc.conf" "$root/etc/dbus-1/system.d/"
  install -m 0755 "$sl/lippmann-slot" "$root/usr/libexec/lippmann-slot"
  install -m 0644 "$sl/lippmann-slots.conf" "$sd/lippmann.service.d/lippmann-slots.conf"
  for u in rauc.service lippmann-mark-good.service lippmann-slot-report.service lippmann-slot-failed.service \
           lippmann-slot-deadline.service lippmann-slot-deadline.timer; do
    install -m 0644 "$sl/$u" "$sd/$u"
  done
  for u in lippmann-mark-good.service lippmann-slot-report.service; do
    ln -sf "/etc/systemd/system/$u" "$sd/multi-user.target.wants/$u"
  done
  ln -sf /etc/systemd/system/lippmann-slot-deadline.timer "$sd/timers.target.wants/lippmann-slot-deadline.timer"
  # Slot A's RAUC status (what `rauc status --detailed` and lippmannd's
  # status say of it): the image's lippmannd, as a bundle's would be.
  # shellcheck disable=SC2016
  a_ver=$(in_root dpkg-query -W -f='${Version}' lippmannd 2>/dev/null || echo unknown)
  cat >"$root/slot.raucs" <<EOF
[slot]
bundle.compatible=lippmann-board-$arch
bundle.version=$a_ver
bundle.description=Lippmann board image (packaging/build-image.sh)
bundle.build=$(date -u +%Y%m%dT%H%M%SZ)
status=ok
installed.timestamp=$(date -u +%Y-%m-%dT%H:%M:%SZ)
installed.count=1
EOF
fi
echo lippmann >"$root/etc/hostname"
printf '127.0.0.1\tlocalhost\n127.0.1.1\tlippmann\n' >"$root/etc/hosts"
# Empty machine-id on a read-only root: systemd makes a transient one each boot
# (mounted over the file from /run) and does not treat the boot as the first.
: >"$root/etc/machine-id"
rm -f "$root/var/lib/dbus/machine-id"
ln -s /etc/machine-id "$root/var/lib/dbus/machine-id"
mkdir -p "$root/etc/systemd/journald.conf.d"
printf '[Journal]\nStorage=volatile\nRuntimeMaxUse=16M\n' >"$root/etc/systemd/journald.conf.d/lippmann-image.conf"
# The random seed file cannot be saved on a read-only root; the kernel's RNG
# (6.1) does not block and seeds itself from the CPU and the board.
ln -sf /dev/null "$root/etc/systemd/system/systemd-random-seed.service"
# State directories systemd's own units expect (StateDirectory=) cannot be
# made on a read-only root at their first start: made here (logind fails
# without systemd/linger).
for d in linger backlight rfkill pstore coredump; do mkdir -p "$root/var/lib/systemd/$d"; done
rm -f "$root/usr/sbin/policy-rc.d" "$root"/var/cache/apt/archives/*.deb "$root"/var/cache/apt/*.bin
rm -rf "$root"/var/lib/apt/lists/* "$root"/var/log/apt/* "$root"/tmp/* "$root"/var/tmp/*
# The state partition's content: whatever the package put in /var/lib/lippmann.
mkdir -p "$work/state" "$root/var/lib/lippmann"
cp -a "$root/var/lib/lippmann/." "$work/state/"
find "$root/var/lib/lippmann" -mindepth 1 -delete

# shellcheck disable=SC2016
pkgs_installed=$(in_root dpkg-query -W -f='${Package} ${Version}\n')
{
  echo "built: $(date -u +%Y-%m-%dT%H:%M:%SZ) by packaging/build-image.sh ($(sha256sum <"$0" | cut -c1-12))"
  echo "base: $key"
  echo "kernel: $kver"
  echo "enabled_by: $enabled_by"
  echo "root_uuid: $root_uuid"
  echo "state_uuid: $state_uuid"
  echo "slots: $slots"
  if [ "$slots" = ab ]; then
    echo "slot_a_partuuid: $slot_a"
    echo "slot_b_partuuid: $slot_b"
    echo "efi_id: ${efi_id:0:4}-${efi_id:4:4}"
    echo "keyring: $(openssl x509 -in "$keyring" -noout -subject -fingerprint -sha256 | paste -sd' ')"
  fi
  [ -z "$boot_id" ] || echo "boot_id: ${boot_id:0:4}-${boot_id:4:4}"
  echo "arch: $arch"
  for d in "${debs[@]}"; do echo "deb: $(basename "$d") $(dpkg-deb -f "$d" Version)"; done
  echo "packages: $(echo "$pkgs_installed" | wc -l)"
  while read -r line; do echo "  $line"; done <<<"$pkgs_installed"
} >"$work/manifest"
mkdir -p "$root/usr/share/lippmann-image"
cp "$work/manifest" "$root/usr/share/lippmann-image/manifest"

# --- 4. filesystems from directories and the GPT disk (no loop devices) -------
mib() { echo $(( ($1 + 1048575) / 1048576 )); }
root_used=$(du -sxb "$root" | cut -f1)
# Room for an upgrade done with the root remounted rw (docs/image.md), and
# with slots for the next bundles' roots growing: a slot is that size.
root_mib=$(( $(mib "$root_used") * 5 / 4 + 160 ))
state_mib=64
# arm64: the FAT boot partition first (the Pi's firmware reads the first FAT
# partition of an MBR disk). 256 MiB: twice what one kernel, initramfs and the
# firmware take, so an upgrade writes the new files beside the old ones.
# amd64 with slots: the EFI system partition first (64 MiB: GRUB is 0.7 MiB;
# room for a kernel there should a later layout want it), then slot A and
# slot B of the same size.
boot_mib=0 fat_dir="" fat_id="" fat_label=""
if [ "$arch" = arm64 ]; then
  boot_used=$(mib "$(du -sb "$work/boot" | cut -f1)")
  boot_mib=$(( boot_used * 2 > 256 ? boot_used * 2 : 256 ))
  fat_dir=$work/boot fat_id=$boot_id fat_label=LIPPMANN
elif [ "$slots" = ab ]; then
  boot_used=$(mib "$(du -sb "$work/efi" | cut -f1)")
  boot_mib=64
  fat_dir=$work/efi fat_id=$efi_id fat_label=LIPPMANNEFI
fi
root_off=$(( 1 + boot_mib ))
slot_b_off=$(( root_off + root_mib ))
state_off=$(( root_off + root_mib ))
[ "$slots" = ab ] && state_off=$(( slot_b_off + root_mib ))
total_mib=$(( state_off + state_mib + 1 ))
mkdir -p "$(dirname "$out")"
rm -f "$out"
truncate -s "${total_mib}M" "$out"
if [ "$arch" = arm64 ]; then
  sfdisk -q "$out" <<EOF
label: dos
label-id: 0x${disk_uuid:0:8}
unit: sectors
start=2048, size=$(( boot_mib * 2048 )), type=c, bootable
start=$(( root_off * 2048 )), size=$(( root_mib * 2048 )), type=83
start=$(( state_off * 2048 )), size=$(( state_mib * 2048 )), type=83
EOF
elif [ "$slots" = ab ]; then
  sfdisk -q "$out" <<EOF
label: gpt
label-id: $disk_uuid
unit: sectors
start=2048, size=$(( boot_mib * 2048 )), type=c12a7328-f81f-11d2-ba4b-00a0c93ec93b, name=lippmann-efi
start=$(( root_off * 2048 )), size=$(( root_mib * 2048 )), type=4f68bce3-e8cd-4db1-96e7-fbcaf984b709, uuid=$slot_a, name=lippmann-root-a
start=$(( slot_b_off * 2048 )), size=$(( root_mib * 2048 )), type=4f68bce3-e8cd-4db1-96e7-fbcaf984b709, uuid=$slot_b, name=lippmann-root-b
start=$(( state_off * 2048 )), size=$(( state_mib * 2048 )), type=0fc63daf-8483-4772-8e79-3d69d8477de4, name=lippmann-state
EOF
else
  sfdisk -q "$out" <<EOF
label: gpt
label-id: $disk_uuid
unit: sectors
start=2048, size=$(( root_mib * 2048 )), type=4f68bce3-e8cd-4db1-96e7-fbcaf984b709, name=lippmann-root
start=$(( state_off * 2048 )), size=$(( state_mib * 2048 )), type=0fc63daf-8483-4772-8e79-3d69d8477de4, name=lippmann-state
EOF
fi
# The FAT made in a file of its own and copied in (mtools: no loop device).
if [ -n "$fat_dir" ]; then
  mkfs.vfat -F 32 -s 1 -n "$fat_label" -i "$fat_id" -C "$work/boot.fat" $(( boot_mib * 1024 )) >/dev/null
  (cd "$fat_dir" && mcopy -i "$work/boot.fat" -s -p -Q -m ./* ::/)
  dd if="$work/boot.fat" of="$out" bs=1M seek=1 conv=notrunc,sparse status=none
  rm -f "$work/boot.fat"
fi
# Each filesystem made in place, at its partition's offset (mke2fs -E offset);
# slot B stays empty (zeros, not allocated) until RAUC writes it.
mkfs.ext4 -q -F -L lippmann-root -U "$root_uuid" -m 0 -E offset=$(( root_off * 1048576 )) -d "$root" "$out" "${root_mib}M" >/dev/null
mkfs.ext4 -q -F -L lippmann-state -U "$state_uuid" -m 0 -E offset=$(( state_off * 1048576 )) -d "$work/state" \
  "$out" "${state_mib}M" >/dev/null
tune2fs -o journal_data "$out?offset=$(( state_off * 1048576 ))" >/dev/null
sfdisk -q --verify "$out" >/dev/null || { say "the partition table does not verify after mkfs"; exit 1; }

# What a bootloader loads from /boot.
stem=${out%.img}
cp "$root/boot/vmlinuz-$kver" "$stem.vmlinuz"
cp "$root/boot/initrd.img-$kver" "$stem.initrd"
if [ "$slots" = ab ]; then
  echo "root=PARTUUID=$slot_a ro rootfstype=ext4 rootflags=errors=remount-ro panic=-1 rauc.slot=A" >"$stem.cmdline"
else
  echo "root=UUID=$root_uuid ro rootfstype=ext4 panic=-1" >"$stem.cmdline"
fi
cp "$work/manifest" "$stem.manifest"
# A block map for writing the image to a card (bmaptool copy skips the holes).
rm -f "$stem.bmap"
if command -v bmaptool >/dev/null; then bmaptool -q create -o "$stem.bmap" "$out" || say "WARNING: bmaptool create failed"; fi
[ "$boot_mib" -eq 0 ] || say "boot partition: ${boot_mib} MiB FAT32 (UUID ${fat_id:0:4}-${fat_id:4:4}), ${boot_used} MiB used"
[ "$slots" = ab ] && say "slots: A and B of ${root_mib} MiB each (B empty), GRUB on the EFI partition"
say "image $out: $(du -h --apparent-size "$out" | cut -f1) (root ${root_mib} MiB, $(mib "$root_used") MiB used; state ${state_mib} MiB), kernel $kver, in $(( $(date +%s) - start )) s"
echo "$out"
