#!/usr/bin/env bash
# ctest vm_accel: the VM tests' accelerator probe and watchdog
# (tests/vm/accel.sh) against real qemu boots of the guest kernel. A broken
# KVM (a /dev/kvm that opens but runs no guest) is stood in for by qemu with
# its CPUs stopped (-S, LIPPMANN_VM_TEST_FREEZE=1): from the host's side the
# same silence after start. Exit 0 all checks held, 1 one failed, 77 when the
# machine lacks qemu or the guest kernel (named).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
command -v qemu-system-x86_64 >/dev/null || { echo "vm_accel: SKIP: MISSING qemu-system-x86_64"; exit 77; }
guest="$(bash "$here/build-guest.sh")"
rc=$?
[ "$rc" -eq 0 ] || exit "$rc"
kernel="$guest/vmlinuz"
# shellcheck source=tests/vm/accel.sh
source "$here/accel.sh"
vm_prog=vm_accel
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export LIPPMANN_VM_CACHE="$work/cache"
failed=0
check() {  # NAME CONDITION-STATUS DETAIL
  if [ "$2" -eq 0 ]; then echo "PASS $1: $3"; else echo "FAIL $1: $3"; failed=1; fi
}
elapsed() { awk "BEGIN{printf \"%.1f\", $EPOCHREALTIME - $1}"; }

# 1. The override and a missing node choose TCG without a boot.
LIPPMANN_VM_NO_KVM=1 vm_accel_choose "$kernel" 2>/dev/null
[ "$vm_accel" = tcg,thread=multi ] && [ "$vm_accel_verdict" = "LIPPMANN_VM_NO_KVM=1" ]
check override $? "$vm_accel: $vm_accel_verdict"
LIPPMANN_VM_KVM_DEVICE="$work/no-kvm" vm_accel_choose "$kernel" 2>/dev/null
[ "$vm_accel" = tcg,thread=multi ] && [ ! -e "$work/no-kvm" ] && [ ! -d "$LIPPMANN_VM_CACHE/accel" ]
check missing-node $? "$vm_accel: $vm_accel_verdict (nothing created, nothing cached)"

# 2. A probe of an accelerator that runs the guest sees its first kernel line.
t0=$EPOCHREALTIME
vm_accel_probe tcg,thread=multi max "$kernel" 120
check probe-working $? "tcg: $vm_probe_why (probe took $(elapsed "$t0") s)"

# 3. A guest that runs nothing: the probe gives up at its deadline, not later,
#    and leaves no qemu behind.
t0=$EPOCHREALTIME
LIPPMANN_VM_TEST_FREEZE=1 vm_accel_probe tcg,thread=multi max "$kernel" 3
rc=$?
took=$(elapsed "$t0")
left=$(pgrep -f "qemu-system-x86_64 -accel tcg,thread=multi -cpu max -S" || true)
[ "$rc" -ne 0 ] && case "$vm_probe_why" in *"printed nothing"*) true ;; *) false ;; esac &&
  awk "BEGIN{exit !($took < 15)}" && [ -z "$left" ]
check probe-silent $? "rc $rc, '$vm_probe_why', after $took s (deadline 3 s), qemu left: ${left:-none}"

# 4. The verdict is cached with what it was keyed on and read back without a
#    boot; another device identity probes again. /dev/null and /dev/zero stand
#    in for the node (they open read-write; qemu's own KVM open then fails, or
#    with a real KVM the stopped CPUs print nothing: TCG either way).
t0=$EPOCHREALTIME
LIPPMANN_VM_TEST_FREEZE=1 LIPPMANN_VM_PROBE_S=3 LIPPMANN_VM_KVM_DEVICE=/dev/null vm_accel_choose "$kernel" 2>/dev/null
first="$vm_accel|$vm_accel_verdict|$vm_accel_cache_file"
took=$(elapsed "$t0")
[ "$vm_accel" = tcg,thread=multi ] && [ -f "$vm_accel_cache_file" ] && [ "$(head -1 "$vm_accel_cache_file")" = tcg ] &&
  grep -q '^keyed on: .*QEMU emulator version' "$vm_accel_cache_file"
check cache-written $? "$first (probe and choice $took s)"
LIPPMANN_VM_TEST_FREEZE=1 LIPPMANN_VM_PROBE_S=3 LIPPMANN_VM_KVM_DEVICE=/dev/null vm_accel_choose "$kernel" 2>/dev/null
case "$vm_accel_verdict" in cached:*) r=0 ;; *) r=1 ;; esac
[ "$vm_accel" = tcg,thread=multi ]
check cache-read $((r | $?)) "$vm_accel: $vm_accel_verdict"
file_null=$vm_accel_cache_file
LIPPMANN_VM_TEST_FREEZE=1 LIPPMANN_VM_PROBE_S=3 LIPPMANN_VM_KVM_DEVICE=/dev/zero vm_accel_choose "$kernel" 2>/dev/null
case "$vm_accel_verdict" in cached:*) r=1 ;; *) r=0 ;; esac
[ "$vm_accel_cache_file" != "$file_null" ]
check cache-keyed $((r | $?)) "another node: $vm_accel_verdict ($vm_accel_cache_file)"

# 5. The watchdog of a full run: a silent guest is stopped at the first-output
#    bound with a message naming the accelerator; a guest that keeps printing
#    past it runs on; the overall timeout still holds.
vm_accel=tcg,thread=multi vm_cpu=max vm_accel_verdict="the test's choice"
t0=$EPOCHREALTIME
LIPPMANN_VM_TEST_FREEZE=1 LIPPMANN_VM_FIRST_OUTPUT_S=3 vm_qemu "$work/silent.log" 120 0 -- \
  -smp 1 -m 256 -nographic -no-reboot -nic none -kernel "$kernel" -append "console=ttyS0 panic=-1" 2>"$work/silent.err"
rc=$?
took=$(elapsed "$t0")
[ "$rc" -eq 125 ] && grep -q 'printed nothing past the firmware within 3 s under accel=tcg' "$work/silent.err" &&
  awk "BEGIN{exit !($took < 20)}"
check watchdog-silent $? "rc $rc after $took s: $(head -1 "$work/silent.err")"
t0=$EPOCHREALTIME
LIPPMANN_VM_FIRST_OUTPUT_S=60 vm_qemu "$work/boot.log" 120 1 -- \
  -smp 1 -m 256 -nographic -no-reboot -nic none -kernel "$kernel" -append "console=ttyS0 loglevel=7 panic=-1" \
  2>"$work/boot.err"
rc=$?
took=$(elapsed "$t0")
grep -qaE '^[0-9]+\.[0-9]+ .*Kernel panic - not syncing' "$work/boot.log"
check watchdog-boots $? "qemu rc $rc after $took s; the kernel ran to its panic (no root), lines time-stamped"
t0=$EPOCHREALTIME
LIPPMANN_VM_TEST_FREEZE=1 LIPPMANN_VM_FIRST_OUTPUT_S=60 vm_qemu "$work/timeout.log" 3 0 -- \
  -smp 1 -m 256 -nographic -no-reboot -nic none -kernel "$kernel" 2>"$work/timeout.err"
rc=$?
took=$(elapsed "$t0")
[ "$rc" -eq 124 ] && awk "BEGIN{exit !($took < 20)}"
check watchdog-timeout $? "rc $rc after $took s (timeout 3 s): $(head -1 "$work/timeout.err")"

# What this machine's own KVM does, said (not asserted: it is the machine's).
if [ -c /dev/kvm ]; then
  vm_accel_probe kvm host "$kernel" 20
  echo "INFO this machine's /dev/kvm: $vm_probe_why"
else
  echo "INFO this machine has no /dev/kvm"
fi
exit "$failed"
