#!/usr/bin/env bash
# The board image's VM test (ctest vm_image, docs/image.md): builds the image
# with packaging/build-image.sh (its base cached), makes a test copy with what
# only the test needs (the VM cache's vkms/gpio-sim modules, a gpio-sim setup
# unit, a drop-in pointing the buttons at the simulated chip, the guest test
# unit), boots it twice under qemu with systemd as PID 1 and reports each piece
# with its status and the figures.
# Usage: run-image-test.sh SOURCE_DIR BUILD_DIR
# Env:   LIPPMANN_IMAGE_DEBS  the project's .debs, space-separated (default:
#                             built here, see build_debs below)
#        LIPPMANN_IMAGE_TIMEOUT_S  per boot (default 420; arm64 900)
#        LIPPMANN_IMAGE_ARCH  amd64 (default: this machine's) or arm64: the
#                             arm64 image (build-image.sh --arch arm64) booted
#                             under qemu-system-aarch64 -M virt (TCG), its
#                             kernel and initramfs loaded by qemu, vkms and
#                             gpio-sim cross-built (build-guest.sh --arch
#                             arm64); results in image-results-arm64/.
# Exit 0 all passed, 1 a piece failed or did not run, 77 when this machine
# lacks what the test needs (named).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(realpath "$1")"
build="$(realpath "$2")"
native=$(dpkg --print-architecture)
arch="${LIPPMANN_IMAGE_ARCH:-$native}"
results="$build/tests/vm/image-results"
qemu_bin=qemu-system-x86_64
if [ "$arch" != "$native" ]; then
  [ "$arch" = arm64 ] || { echo "image-test: LIPPMANN_IMAGE_ARCH=$arch: amd64 or arm64"; exit 2; }
  results="$build/tests/vm/image-results-$arch"
  qemu_bin=qemu-system-aarch64
fi
timeout_s="${LIPPMANN_IMAGE_TIMEOUT_S:-$([ "$arch" = "$native" ] && echo 420 || echo 900)}"
t_start=$(date +%s)
say() { echo "image-test: $*"; }
missing() { say "SKIP: MISSING $*"; exit 77; }
step_time() { echo "$1 $(( $(date +%s) - $2 )) s" >>"$results/times.txt"; }

for tool in "$qemu_bin" debugfs dumpe2fs sfdisk dpkg-deb debootstrap mkfs.ext4; do
  command -v "$tool" >/dev/null || missing "tool '$tool' (run scripts/install-deps.sh)"
done
/usr/bin/python3 -c 'import numpy, PIL' 2>/dev/null || missing "python3-numpy and python3-pil (the panel comparison)"
[ "$(id -u)" -eq 0 ] || missing "root (debootstrap, chroot)"
[ -x "$build/bin/lippmann" ] || { say "$build/bin/lippmann is not built (the reference render)"; exit 1; }

rm -rf "$results"
mkdir -p "$results/debs" "$results/debs-new" "$results/image"

# --- the project's .debs ---------------------------------------------------------
# THE ONE PLACE that knows how the packages are built. The debhelper packaging
# (debian/, `build-deb.sh OUT`: lippmannd + lippmann-tools) is used when the
# tree has it; until then the old `build-deb.sh BUILD_DIR OUT` (one lippmann
# package from the built tree).
build_debs() {
  if [ -z "${LIPPMANN_IMAGE_DEBS:-}" ] && [ "$arch" != "$native" ]; then
    bash "$src/packaging/build-deb.sh" "$results/debs" --arch "$arch"
  elif [ -n "${LIPPMANN_IMAGE_DEBS:-}" ]; then
    # shellcheck disable=SC2086
    cp $LIPPMANN_IMAGE_DEBS "$results/debs/"
  elif [ -f "$src/debian/control" ]; then
    bash "$src/packaging/build-deb.sh" "$results/debs"
  else
    bash "$src/packaging/build-deb.sh" "$build" "$results/debs"
  fi >"$results/build-deb.log" 2>&1 || { tail -20 "$results/build-deb.log"; say "building the .debs failed"; exit 1; }
  rm -f "$results"/debs/*-dbgsym_* "$results"/debs/*.ddeb
}
t=$(date +%s)
build_debs
step_time debs "$t"
debs=("$results"/debs/*.deb)
[ -e "${debs[0]}" ] || { say "no .deb in $results/debs"; exit 1; }
say "packages: $(cd "$results/debs" && echo *.deb)"

# The upgrade: the same packages repacked with a bumped version.
for d in "${debs[@]}"; do
  x="$results/repack/$(basename "$d" .deb)"
  mkdir -p "$x"
  dpkg-deb -R "$d" "$x"
  v=$(sed -n 's/^Version: //p' "$x/DEBIAN/control")
  sed -i "s/^Version: .*/Version: $v+vmtest1/" "$x/DEBIAN/control"
  # An exact dependency between the packages (= VERSION) follows the bump.
  sed -i "s/(= $v)/(= $v+vmtest1)/g" "$x/DEBIAN/control"
  dpkg-deb --root-owner-group -Zgzip -b "$x" "$results/debs-new/" >/dev/null || { say "repacking $d failed"; exit 1; }
done
rm -rf "$results/repack"

# --- the VM suite's kernel modules (vkms, gpio-sim: not in Debian's config) --
t=$(date +%s)
guest="$(bash "$here/build-guest.sh" --arch "$arch")"
rc=$?
[ "$rc" -eq 77 ] && exit 77
[ "$rc" -eq 0 ] || { say "build-guest.sh failed"; exit 1; }
kver=$(cat "$guest/kernel-version")
step_time guest-cache "$t"

# --- the image (as shipped) ---------------------------------------------------
t=$(date +%s)
img="$results/image/lippmann.img"
deb_args=()
for d in "${debs[@]}"; do deb_args+=(--deb "$d"); done
bash "$src/packaging/build-image.sh" "$img" --arch "$arch" "${deb_args[@]}" 2>&1 | tee "$results/build-image.log"
rc=${PIPESTATUS[0]}
[ "$rc" -eq 77 ] && { say "SKIP: the image could not be built (above)"; exit 77; }
[ "$rc" -eq 0 ] || { say "build-image.sh failed (above)"; exit 1; }
step_time image "$t"
img_kver=$(sed -n 's/^kernel: //p' "$results/image/lippmann.manifest")
[ "$img_kver" = "$kver" ] || { say "the image's kernel $img_kver is not the VM cache's $kver: the modules would not load"; exit 1; }
img_pkgver=$(sed -n "s/^  linux-image-$kver //p" "$results/image/lippmann.manifest")
case "$guest" in *"-$img_pkgver-"*) ;; *) say "the image's linux-image-$kver $img_pkgver is not the VM cache's ($guest)"; exit 1 ;; esac
{
  echo "image_size $(( $(stat -c %s "$img") / 1048576 )) MiB (disk, sparse: $(( $(du -k "$img" | cut -f1) / 1024 )) MiB allocated)"
  echo "image_packages $(sed -n 's/^packages: //p' "$results/image/lippmann.manifest") installed"
  sed -n 's/^build-image: image .*: \(.*\)$/image_build \1/p' "$results/build-image.log"
} >>"$results/figures.txt"

# --- the test copy: what only the test adds, written into the root with debugfs
t=$(date +%s)
test_img="$results/image/test.img"
cp --sparse=always "$img" "$test_img"
# The root is the ext4 labelled lippmann-root (GPT on amd64, MBR on arm64).
root_start=""
for st in $(sfdisk -d "$test_img" | sed -n 's/.*start= *\([0-9]*\).*/\1/p'); do
  dumpe2fs -h "$test_img?offset=$(( st * 512 ))" 2>/dev/null | grep -q '^Filesystem volume name: *lippmann-root$' &&
    { root_start=$st; break; }
done
[ -n "$root_start" ] || { say "no lippmann-root partition in $test_img"; exit 1; }
fs="$test_img?offset=$(( root_start * 512 ))"
add="$results/add"
mkdir -p "$add"
cp "$here/image-guest.sh" "$add/lippmann-vmtest"
cp "$here/image-gpio-setup.sh" "$add/lippmann-vmtest-gpio"
cp "$here/gpio-sim-chip.sh" "$add/lippmann-vmtest-gpio-chip"
chmod 0755 "$add/lippmann-vmtest" "$add/lippmann-vmtest-gpio" "$add/lippmann-vmtest-gpio-chip"
printf 'configfs\nvkms\ngpio-sim\n' >"$add/modules.conf"
cat >"$add/50-vmtest.toml" <<'EOF'
# The VM test's copy of the image only: the buttons on the gpio-sim chip.
[buttons]
chip = "lippmann-buttons"
next_scene_line = "BTN_NEXT"
recalibrate_line = "BTN_RECAL"
# render.backend stays "auto", the shipped default: the GPU (llvmpipe on
# vkms here), or after a driver crash the CPU (the gpu piece, docs/image.md).
EOF
cat >"$add/lippmann-vmtest-gpio.service" <<'EOF'
[Unit]
Description=VM test: the buttons' gpio-sim chip
DefaultDependencies=no
After=systemd-modules-load.service sys-kernel-config.mount systemd-udevd.service
Before=lippmann.service lippmannd.service
[Service]
Type=oneshot
RemainAfterExit=yes
ExecStart=/usr/local/sbin/lippmann-vmtest-gpio
[Install]
WantedBy=multi-user.target
EOF
cat >"$add/lippmann-vmtest.service" <<'EOF'
[Unit]
Description=VM test: the board image's checks (tests/vm/image-guest.sh)
After=multi-user.target
[Service]
Type=exec
ExecStart=/usr/local/sbin/lippmann-vmtest
StandardOutput=journal+console
[Install]
WantedBy=multi-user.target
EOF
m="/lib/modules/$kver"
{
  echo "mkdir /usr/local/sbin"
  echo "mkdir $m/extra"
  for k in "$guest/root/lib/modules/$kver/extra/"*.ko; do echo "write $k $m/extra/$(basename "$k")"; done
  for f in "$guest/root/lib/modules/$kver/"modules.*; do
    echo "rm $m/$(basename "$f")"
    echo "write $f $m/$(basename "$f")"
  done
  echo "write $add/modules.conf /etc/modules-load.d/lippmann-vmtest.conf"
  echo "write $add/50-vmtest.toml /etc/lippmann/lippmann.toml.d/50-vmtest.toml"
  echo "write $add/lippmann-vmtest /usr/local/sbin/lippmann-vmtest"
  echo "write $add/lippmann-vmtest-gpio /usr/local/sbin/lippmann-vmtest-gpio"
  echo "write $add/lippmann-vmtest-gpio-chip /usr/local/sbin/lippmann-vmtest-gpio-chip"
  echo "write $add/lippmann-vmtest.service /etc/systemd/system/lippmann-vmtest.service"
  echo "write $add/lippmann-vmtest-gpio.service /etc/systemd/system/lippmann-vmtest-gpio.service"
  echo "symlink /etc/systemd/system/multi-user.target.wants/lippmann-vmtest.service /etc/systemd/system/lippmann-vmtest.service"
  echo "symlink /etc/systemd/system/multi-user.target.wants/lippmann-vmtest-gpio.service /etc/systemd/system/lippmann-vmtest-gpio.service"
} >"$add/debugfs.cmds"
# add_test_files FS: the test's additions into the ext4 FS (a path, or
# FILE?offset=N), checked; also the update bundle's root (below).
add_test_files() {
  local fs=$1 p
  debugfs -w -f "$add/debugfs.cmds" "$fs" >>"$results/debugfs.log" 2>&1
  for p in "$m/extra/vkms.ko" "$m/extra/gpio-sim.ko" /usr/local/sbin/lippmann-vmtest /usr/local/sbin/lippmann-vmtest-gpio-chip \
           /etc/lippmann/lippmann.toml.d/50-vmtest.toml /etc/systemd/system/multi-user.target.wants/lippmann-vmtest.service; do
    debugfs -R "stat $p" "$fs" 2>&1 | grep -q '^Inode:' || { cat "$results/debugfs.log"; say "debugfs did not write $p into $fs"; exit 1; }
  done
  e2fsck -fn "$fs" >>"$results/e2fsck.log" 2>&1 || { cat "$results/e2fsck.log"; say "$fs does not check clean after the test's additions"; exit 1; }
}
add_test_files "$fs"
step_time test-copy "$t"

# --- two boots: systemd as PID 1, the console timestamped as it arrives -----
vm_prog=image-test
# shellcheck source=tests/vm/accel.sh
source "$here/accel.sh"
# Not quiet (loglevel 6): the kernel's first line, timestamped by the host as
# it arrives, ties the guest's CLOCK_MONOTONIC to the host clock.
if [ "$arch" = "$native" ]; then
  vm_accel_choose "$results/image/lippmann.vmlinuz" 2>&1
  machine=(-vga none)
  cmdline="$(cat "$results/image/lippmann.cmdline") console=ttyS0 loglevel=6"
else
  # Another architecture: TCG, nothing to probe. The Pi 4's cores are
  # Cortex-A72; -M virt is not a Pi (no VideoCore, no SD card: the disk is
  # virtio), so what runs here is Debian's arm64 userspace and kernel.
  vm_qemu_bin=$qemu_bin vm_accel=tcg,thread=multi vm_cpu=cortex-a72
  vm_accel_verdict="arm64 on $native: TCG"
  say "accelerator tcg (-M virt -cpu $vm_cpu): $vm_accel_verdict"
  machine=(-M virt)
  cmdline="$(cat "$results/image/lippmann.cmdline") console=ttyAMA0 loglevel=6"
fi
# An image with slots boots as a PC does: UEFI firmware (OVMF), the image's
# GRUB on its EFI partition choosing the slot (the phase is then read from
# the results share: nothing can be appended to GRUB's command line). One
# without slots gets its kernel from qemu.
slots=$(sed -n 's/^slots: //p' "$results/image/lippmann.manifest")
ovmf=/usr/share/OVMF/OVMF_CODE_4M.fd
if [ "$slots" = ab ]; then
  [ -f "$ovmf" ] || missing "$ovmf (package ovmf: the UEFI firmware the image with slots boots through)"
  cp /usr/share/OVMF/OVMF_VARS_4M.fd "$results/image/ovmf-vars.fd"
fi
# The update (an image with slots): a bundle of the bumped packages,
# installed from the share (rauc install into slot B). Its root is the bumped
# image's slot A with the test's own additions (as the test copy's), signed
# by build-bundle.sh with the development key this image trusts.
# LIPPMANN_IMAGE_UPDATE=0 leaves the update out.
# The faults (LIPPMANN_IMAGE_FAULTS=0 leaves them out): a bundle whose daemon
# cannot start (the same root, /usr/sbin/lippmannd cut to its first 4 KiB: a
# broken build), installed first; one signed with another key and one for
# arm64, both refused. Then the boots: 1, 2 (ends with the broken bundle's
# install), 3 as often as the board reboots itself (B's tries, then A: the
# rollback; ends with qemu killed during the good bundle's install), 4 (A as
# before; the good bundle's install), 5 (B's first boot). Without the faults:
# 1, 2 (the good bundle's install), 5.
update=0 faults=0
if [ "$slots" = ab ] && [ "${LIPPMANN_IMAGE_UPDATE:-1}" != 0 ]; then
  t=$(date +%s)
  new_args=()
  for d in "$results"/debs-new/*.deb; do new_args+=(--deb "$d"); done
  new_img="$results/image/new.img"
  new_root="$results/image/new-root.ext4"
  bundle_ok=0
  if bash "$src/packaging/build-image.sh" "$new_img" --slots ab "${new_args[@]}" >"$results/build-new-image.log" 2>&1; then
    line=$(sfdisk -d "$new_img" | grep 'name="lippmann-root-a"')
    a_start=$(sed -n 's/.*start= *\([0-9]*\).*/\1/p' <<<"$line")
    a_size=$(sed -n 's/.*size= *\([0-9]*\).*/\1/p' <<<"$line")
    dd if="$new_img" of="$new_root" bs=512 skip="$a_start" count="$a_size" conv=sparse status=none
    rm -f "$new_img"
    add_test_files "$new_root"
    new_ver=$(dpkg-deb -f "$(ls "$results"/debs-new/lippmannd_*.deb)" Version)
    bash "$src/packaging/build-bundle.sh" "$results/update.raucb" --root-ext4 "$new_root" --version "$new_ver" \
      >"$results/build-bundle.log" 2>&1 && bundle_ok=1
    if [ "$bundle_ok" = 1 ] && [ "${LIPPMANN_IMAGE_FAULTS:-1}" != 0 ]; then
      faults=1
      bad_root="$results/image/bad-root.ext4"
      mv "$new_root" "$bad_root"
      debugfs -R "dump /usr/sbin/lippmannd $results/image/lippmannd" "$bad_root" >>"$results/debugfs.log" 2>&1
      head -c 4096 "$results/image/lippmannd" >"$results/image/lippmannd.broken"
      chmod 0755 "$results/image/lippmannd.broken"
      printf 'rm /usr/sbin/lippmannd\nwrite %s /usr/sbin/lippmannd\n' "$results/image/lippmannd.broken" |
        debugfs -w -f - "$bad_root" >>"$results/debugfs.log" 2>&1
      [ "$(debugfs -R 'stat /usr/sbin/lippmannd' "$bad_root" 2>/dev/null | sed -n 's/.*Size: *\([0-9]*\).*/\1/p' | head -1)" = 4096 ] ||
        { faults=0; say "could not write the broken lippmannd into the bad bundle's root (debugfs.log)"; }
      e2fsck -fn "$bad_root" >>"$results/e2fsck.log" 2>&1 || { faults=0; say "the bad bundle's root does not check clean"; }
      [ "$faults" = 1 ] && { bash "$src/packaging/build-bundle.sh" "$results/bad.raucb" --root-ext4 "$bad_root" --version "$new_ver.broken" \
        >"$results/build-bad-bundle.log" 2>&1 || { faults=0; tail -20 "$results/build-bad-bundle.log"; say "the bad bundle failed (above)"; }; }
      rm -f "$bad_root" "$results/image/lippmannd" "$results/image/lippmannd.broken"
      # The refused ones: small roots; another key (made here), another
      # architecture (the development key, compatible lippmann-board-arm64).
      small="$results/image/small-root.ext4"
      # (with 2 MiB of noise: RAUC refuses a squashfs of a single block)
      mkdir -p "$results/image/small" && head -c 2M /dev/urandom >"$results/image/small/noise"
      truncate -s 8M "$small" && mkfs.ext4 -q -F -L lippmann-root -d "$results/image/small" "$small"
      mkdir -p "$results/image/other-key"
      openssl req -x509 -newkey rsa:2048 -nodes -keyout "$results/image/other-key/key.pem" -out "$results/image/other-key/cert.pem" \
        -days 2 -subj "/O=Not Lippmann/CN=a key the board does not trust" 2>/dev/null
      bash "$src/packaging/build-bundle.sh" "$results/other-key.raucb" --root-ext4 "$small" --version "$new_ver.otherkey" \
        --cert "$results/image/other-key/cert.pem" --key "$results/image/other-key/key.pem" >"$results/build-refused-bundles.log" 2>&1 &&
      bash "$src/packaging/build-bundle.sh" "$results/other-arch.raucb" --root-ext4 "$small" --version "$new_ver.arm64" \
        --arch arm64 >>"$results/build-refused-bundles.log" 2>&1 ||
        { faults=0; tail -20 "$results/build-refused-bundles.log"; say "the refused bundles failed (above)"; }
      rm -rf "$small" "$results/image/small" "$results/image/other-key"
      [ "$faults" = 1 ] || rm -f "$results/bad.raucb" "$results/other-key.raucb" "$results/other-arch.raucb"
    fi
    rm -f "$new_root"
  else
    tail -20 "$results/build-new-image.log"
  fi
  if [ "$bundle_ok" = 1 ]; then
    update=1
    sed -n 's/^build-bundle: bundle .*: \(.*\)$/bundle \1/p' "$results/build-bundle.log" >>"$results/figures.txt"
  else
    tail -20 "$results/build-bundle.log"
    say "build-bundle.sh failed (above): the install and updated pieces will not run"
  fi
  step_time bundle "$t"
fi
boot() {  # PHASE [TAG]: TAG names the console log and start time (default PHASE)
  local phase=$1 tag=${2:-$1} t0 how
  t0=$(date +%s.%N)
  echo "$t0" >"$results/qemu-start-$tag"
  echo "$phase" >"$results/phase"
  if [ "$slots" = ab ]; then
    how=(-M q35 -drive "if=pflash,format=raw,readonly=on,file=$ovmf"
         -drive "if=pflash,format=raw,file=$results/image/ovmf-vars.fd")
  else
    how=(-kernel "$results/image/lippmann.vmlinuz" -initrd "$results/image/lippmann.initrd"
         -append "$cmdline lippmann.vmtest=$phase")
  fi
  vm_kill_file="$results/kill-qemu" vm_qemu "$results/console-$tag.log" "$timeout_s" 1 -- "${machine[@]}" -smp 2 -m 2048 \
    -nographic -no-reboot -nic none -device virtio-rng-pci \
    -drive "file=$test_img,format=raw,if=virtio" "${how[@]}" \
    -virtfs "local,path=$results,mount_tag=results,security_model=none,multidevs=remap" 2>&1
  local rc=$?
  say "boot $tag: qemu exited $rc (accel=${vm_accel%%,*}) after $(awk "BEGIN{printf \"%.0f\", $(date +%s.%N) - $t0}") s"
  return "$rc"
}
t=$(date +%s)
boot 1
step_time boot-1 "$t"
# Boot to first frame: qemu start to READY=1 (sent after the first presented
# frame). The host saw the kernel's first line at host time H with printk time
# P, so the kernel started at H - P; READY came at the unit's
# ActiveEnterTimestampMonotonic (guest kernel clock) after that.
# host_ready_time TAG READY_MONO: the host's clock when READY came in boot
# TAG: the host saw the kernel's first line at host time H with printk time P,
# so the kernel started at H - P; READY came READY_MONO (the unit's
# ActiveEnterTimestampMonotonic, guest kernel clock) after that.
kernel_host_start() {  # TAG
  local first h p
  first=$(grep -m1 -aE '^[0-9.]+ \[ *[0-9]+\.[0-9]+\]' "$results/console-$1.log") || return 1
  h=${first%% *}
  p=${first#*[}
  p=${p%%]*}
  p=${p// /}
  awk "BEGIN{printf \"%.3f\", $h - $p}"
}
host_ready_time() {  # TAG READY_MONO
  local k
  [ -n "$2" ] && k=$(kernel_host_start "$1") || return 0
  awk "BEGIN{printf \"%.3f\", $k + $2}"
}
# Boot to first frame: qemu start to READY=1 (sent after the first presented frame).
ready_mono=$(sed -n 's/^kernel_start_to_ready \([0-9.]*\) .*/\1/p' "$results/figures.txt")
if k=$(kernel_host_start 1) && [ -n "$ready_mono" ]; then
  echo "qemu_start_to_kernel_start $(awk "BEGIN{printf \"%.1f\", $k - $(cat "$results/qemu-start-1")}") s (firmware, loading the kernel and initramfs)" >>"$results/figures.txt"
  echo "boot_to_first_frame $(awk "BEGIN{printf \"%.1f\", $(host_ready_time 1 "$ready_mono") - $(cat "$results/qemu-start-1")}") s (qemu start to the daemon's READY=1, sent after its first presented frame; first boot, empty state partition)" >>"$results/figures.txt"
fi

# The panel: the read-back against the CPU renderer's image of the scene the
# daemon said it showed (the gpio piece before it has switched scenes).
if grep -q '^PENDING' "$results/panel.status" 2>/dev/null; then
  shown=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("scene", ""))' \
          "$results/panel-after.json" 2>/dev/null || true)
  [ -f "$src/scenes/${shown:-default}/scene.toml" ] || shown=default
  echo "panel: the daemon shows scene '$shown'; reference: lippmann render of scenes/$shown" >>"$results/panel.log"
  "$build/bin/lippmann" render --scene "$src/scenes/$shown/scene.toml" --out "$results/reference.png" >"$results/panel-ref.log" 2>&1
  /usr/bin/python3 - "$results" >>"$results/panel.log" 2>&1 <<'PY'
import json, sys, numpy as np
from PIL import Image
r = sys.argv[1]
def status(s):
    open(f"{r}/panel.status", "w").write(s + "\n")
try:
    before, after = (json.load(open(f"{r}/panel-{w}.json")) for w in ("before", "after"))
    shot = np.asarray(Image.open(f"{r}/shot.png").convert("RGB"), dtype=np.float64)
    ref = np.asarray(Image.open(f"{r}/reference.png").convert("RGB"), dtype=np.float64)
except Exception as e:
    status(f"FAIL (cannot read the read-back or the reference: {e})"); sys.exit(0)
backend = after.get("render", {}).get("backend")
how = "writeback connector (GPU scanout)" if backend == "gpu" else "scanned-out dumb buffer (CPU)"
if after.get("layer_mm") != after.get("home_mm") or before.get("layer_mm") != after.get("layer_mm"):
    status(f"FAIL (the boat was not at rest at home: {before.get('layer_mm')} -> {after.get('layer_mm')}, home {after.get('home_mm')})"); sys.exit(0)
if shot.shape != ref.shape:
    status(f"FAIL (read back {shot.shape[1]}x{shot.shape[0]}, reference {ref.shape[1]}x{ref.shape[0]})"); sys.exit(0)
mse = float(np.mean((shot - ref) ** 2))
psnr = 99.0 if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
mx = int(np.max(np.abs(shot - ref)))
print(f"panel: {after.get('output')}, backend {backend}, read back through the {how}: PSNR {psnr:.1f} dB, max diff {mx}")
with open(f"{r}/figures.txt", "a") as f:
    f.write(f"panel_psnr_vs_cpu {psnr:.1f} dB (read back through the {how}; max diff {mx} levels)\n")
# The CPU backend's screenshot is the dumb buffer the CRTC scans out, read
# back from its mapping; the GPU's goes through the writeback connector.
ok = psnr >= 40 and backend in ("gpu", "cpu")
why = "" if ok else (f"PSNR {psnr:.1f} dB < 40" if psnr < 40 else f"backend {backend}: not a panel read-back")
status(f"PASS (PSNR {psnr:.1f} dB through the {how})" if ok else f"FAIL ({why})")
PY
fi

t=$(date +%s)
boot 2
step_time boot-2 "$t"
if [ "$faults" = 1 ] && [ -f "$results/install.status" ]; then
  # B's tries: each boot of B reboots itself (qemu exits: -no-reboot) until
  # GRUB boots A, whose test writes rollback.status and asks for the kill.
  t=$(date +%s)
  n=0
  rm -f "$results/kill-qemu"
  while [ "$n" -lt 5 ] && [ ! -f "$results/rollback.status" ]; do
    n=$(( n + 1 ))
    boot 3 "3-$n"
  done
  step_time "boot-3 ($n boots)" "$t"
  # A bad update to the old slot's first frame: the first boot of B's qemu
  # start to the READY of A's (the host's clock, through A's kernel line).
  h_ready=$(host_ready_time "3-$n" "$(cat "$results/ready-mono-3" 2>/dev/null)")
  [ -n "$h_ready" ] && echo "bad_update_to_old_slot_first_frame $(awk "BEGIN{printf \"%.1f\", $h_ready - $(cat "$results/qemu-start-3-1")}") s ($(( n - 1 )) boots of B that rebooted themselves, then A to READY)" >>"$results/figures.txt"
  if [ -f "$results/kill-qemu" ]; then
    echo "killed_install_after $(awk "BEGIN{printf \"%.1f\", $(stat -c %Y "$results/kill-qemu") - $(stat -c %Y "$results/killed-install.log")}") s (qemu SIGKILLed while rauc wrote slot B)" >>"$results/figures.txt"
    rm -f "$results/kill-qemu"
    t=$(date +%s)
    boot 4
    step_time boot-4 "$t"
  fi
fi
if [ "$update" = 1 ]; then
  t=$(date +%s)
  boot 5
  step_time boot-5 "$t"
fi

# --- report ---------------------------------------------------------------------
failed=0
pieces=(ready enabled gpu boot panel gpio kill stall persist cpu upgrade downgrade purge)
[ "$slots" = ab ] && pieces+=(slots)
[ "$slots" = ab ] && [ "${LIPPMANN_IMAGE_UPDATE:-1}" != 0 ] && pieces+=(install updated)
[ "$slots" = ab ] && [ "${LIPPMANN_IMAGE_UPDATE:-1}" != 0 ] && [ "${LIPPMANN_IMAGE_FAULTS:-1}" != 0 ] &&
  pieces+=(refused rollback killed reinstall)
for piece in "${pieces[@]}"; do
  if [ ! -f "$results/$piece.status" ]; then
    echo "== $piece: DID NOT RUN (see $results/guest-*.log, console-*.log)"
    failed=1
    continue
  fi
  echo "== $piece: $(head -1 "$results/$piece.status")"
  case "$(head -1 "$results/$piece.status")" in PASS*) ;; *) failed=1 ;; esac
done
if [ -f "$results/critical-chain.txt" ]; then
  echo "== critical chain (guest):"; sed 's/^/   /' "$results/critical-chain.txt"
  echo "== systemd-analyze (guest), top of blame:"; head -12 "$results/systemd-analyze.txt" | sed 's/^/   /'
fi
echo "== step times:"; sed 's/^/   /' "$results/times.txt"
echo "== figures:"; sed 's/^/   /' "$results/figures.txt"
say "took $(( $(date +%s) - t_start )) s"
[ "$failed" -eq 0 ] || exit 1
exit 0
