#!/usr/bin/env bash
# Boots Debian's kernel under qemu (KVM when a probe boot shows it works, else
# software emulation: tests/vm/accel.sh) and runs
# SCRIPT chrooted into this machine's root filesystem (mounted read-only in the
# guest); RESULTS_DIR is shared writable at the same path. The guest's exit
# status lands in RESULTS_DIR/guest.rc.
#
# Usage: run-vm.sh SCRIPT RESULTS_DIR
# Env:   LIPPMANN_VM_TIMEOUT_S (default 900), LIPPMANN_VM_CACHE (see build-guest.sh),
#        LIPPMANN_VM_NO_KVM and the others tests/vm/accel.sh reads
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
script="$(realpath "$1")"
results="$(realpath -m "$2")"
timeout_s="${LIPPMANN_VM_TIMEOUT_S:-900}"

# Directories the guest must see even where it mounts tmpfs (/tmp, /run,
# /var/tmp): the script's, the results, and LIPPMANN_VM_KEEP (comma-separated).
keep="$(dirname "$script"),$results${LIPPMANN_VM_KEEP:+,$LIPPMANN_VM_KEEP}"
case "$keep" in *" "*) echo "run-vm: paths with spaces are not supported: $keep" >&2; exit 2 ;; esac
guest="$(bash "$here/build-guest.sh")"  # exits 77 naming what is missing
mkdir -p "$results"
rm -f "$results/guest.rc" "$results/guest.log"

vm_prog=run-vm
# shellcheck source=tests/vm/accel.sh
source "$here/accel.sh"
vm_accel_choose "$guest/vmlinuz"

start=$(date +%s)
set +e
vm_qemu "$results/console.log" "$timeout_s" 0 -- -smp 2 -m 2048 \
  -nographic -no-reboot -nic none \
  -kernel "$guest/vmlinuz" -initrd "$guest/initramfs.cpio.gz" \
  -append "console=ttyS0 quiet loglevel=4 panic=-1 lippmann.run=$script lippmann.results=$results lippmann.kroot=$guest/root lippmann.keep=$keep" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs "local,path=$results,mount_tag=results,security_model=none,multidevs=remap"
qemu_rc=$?
set -e
echo "run-vm: qemu exited $qemu_rc after $(( $(date +%s) - start )) s (accel=${vm_accel%%,*})" >&2
if [ ! -f "$results/guest.rc" ]; then
  tail -40 "$results/console.log" >&2
  echo "run-vm: the guest did not finish (timeout ${timeout_s} s, silent guest or crash; accel=${vm_accel%%,*}); console above" >&2
  exit 1
fi
exit "$(cat "$results/guest.rc")"
