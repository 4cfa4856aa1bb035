# shellcheck shell=bash
# The VM tests' accelerator, chosen by trying it, and qemu run under a
# watchdog. Sourced by run-vm.sh and run-image-test.sh (and test-accel.sh).
#
# A /dev/kvm that opens but runs no guest is common on cloud VMs with nested
# virtualisation: the console shows SeaBIOS and "Probing EDD", then nothing
# until the test's timeout. So KVM is not chosen because the node is writable
# but because a short probe boot under it printed its first kernel line
# before a deadline. The verdict is cached per machine: the host kernel
# (uname -srvm), qemu's version and /dev/kvm's identity (device numbers,
# inode, change time: devtmpfs makes the node anew at each boot, so in effect
# the verdict is per boot); the cache entry names what it was keyed on.
#
#   vm_accel_choose KERNEL   sets vm_accel, vm_cpu, vm_accel_verdict (said on stderr)
#   vm_accel_probe ACCEL CPU KERNEL DEADLINE_S
#                            one probe boot; 0 when the first kernel line came in
#                            time; sets vm_probe_s, vm_probe_why
#   vm_qemu LOG TIMEOUT_S STAMP -- QEMU_ARGS...
#                            ${vm_qemu_bin:-qemu-system-x86_64} -accel $vm_accel -cpu $vm_cpu
#                            QEMU_ARGS, console to LOG (each line prefixed by the
#                            host's time when STAMP is 1); stopped when the guest
#                            prints nothing past the firmware within
#                            LIPPMANN_VM_FIRST_OUTPUT_S, or at TIMEOUT_S; returns
#                            qemu's status, 124 on the timeout, 125 on silence
#
# Env: LIPPMANN_VM_NO_KVM=1          TCG without probing (the override)
#      LIPPMANN_VM_KVM_DEVICE        default /dev/kvm: the node tried and keyed on (a
#                                    test hook: qemu itself always opens /dev/kvm)
#      LIPPMANN_VM_PROBE_S           the probe's deadline (default 20 s; a working
#                                    KVM prints its first kernel line in about 1 s)
#      LIPPMANN_VM_FIRST_OUTPUT_S    the watchdog's bound on a silent guest
#                                    (default 60 s under KVM, 240 s under TCG)
#      LIPPMANN_VM_CACHE             cache root (default /var/cache/lippmann-vm);
#                                    the verdicts live in its accel/ folder
#      LIPPMANN_VM_TCG_CPU           the CPU model under TCG (default Nehalem: below)
#      LIPPMANN_VM_TEST_FREEZE=1     test hook, a stand-in for a broken KVM named
#                                    as such: qemu starts with its CPUs stopped
#                                    (-S), so the guest prints nothing at all

vm_say() { echo "${vm_prog:-vm}: $*" >&2; }

# A guest line past the firmware: a kernel line (printk's time stamp, or the
# banner) or the VM initramfs's first word. SeaBIOS, iPXE and "Booting from
# ROM" are not.
vm_guest_marker='\[ *[0-9]+\.[0-9]{6}\]|Linux version|guest-init:'

# vm_qemu LOG TIMEOUT_S STAMP -- ARGS...
# With vm_kill_file set, qemu is SIGKILLed as soon as that file exists (the
# image test's power cut in the middle of an update): returns 137.
vm_qemu() {
  local log=$1 timeout_s=$2 stamp=$3
  shift 4
  local first_s=${LIPPMANN_VM_FIRST_OUTPUT_S:-}
  if [ -z "$first_s" ]; then
    case "$vm_accel" in kvm*) first_s=60 ;; *) first_s=240 ;; esac
  fi
  local freeze=()
  [ "${LIPPMANN_VM_TEST_FREEZE:-0}" = 1 ] && freeze=(-S)
  local state
  state=$(mktemp -d)
  : >"$log"
  {
    "${vm_qemu_bin:-qemu-system-x86_64}" -accel "$vm_accel" -cpu "$vm_cpu" "${freeze[@]}" "$@" </dev/null 2>&1 &
    echo $! >"$state/pid"
    wait $!
    echo $? >"$state/rc"
  } | if [ "$stamp" = 1 ]; then
    while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done
  else
    cat
  fi >"$log" &
  local pipe=$!
  local t0=$EPOCHREALTIME seen=0 why=
  while kill -0 "$pipe" 2>/dev/null; do
    local now=$EPOCHREALTIME
    if [ "$seen" = 0 ] && grep -qaE "$vm_guest_marker" "$log"; then seen=1; fi
    if [ "$seen" = 0 ] && awk "BEGIN{exit !($now - $t0 >= $first_s)}"; then
      why=silent
    elif awk "BEGIN{exit !($now - $t0 >= $timeout_s)}"; then
      why=timeout
    fi
    # The image test's power cut: the guest asks for it (vm_kill_file).
    if [ -n "${vm_kill_file:-}" ] && [ -f "$vm_kill_file" ]; then
      [ -f "$state/pid" ] && kill -KILL "$(cat "$state/pid")" 2>/dev/null
      why=killed
      break
    fi
    if [ -n "$why" ]; then
      [ -f "$state/pid" ] && kill "$(cat "$state/pid")" 2>/dev/null
      break
    fi
    sleep 0.2
  done
  wait "$pipe" 2>/dev/null
  local rc
  rc=$(cat "$state/rc" 2>/dev/null || echo 1)
  rm -rf "$state"
  case "$why" in
    silent)
      vm_say "the guest printed nothing past the firmware within ${first_s} s under accel=$vm_accel" \
        "($vm_accel_verdict); stopped. Last console lines:"
      tail -5 "$log" | sed 's/^/    /' >&2
      case "$vm_accel" in
        kvm*) vm_say "a /dev/kvm that opens but runs no guest? LIPPMANN_VM_NO_KVM=1 runs TCG;" \
                "remove ${vm_accel_cache_file:-the cached verdict} to probe again" ;;
      esac
      return 125 ;;
    timeout)
      vm_say "the guest did not finish within ${timeout_s} s under accel=$vm_accel; stopped"
      return 124 ;;
    killed)
      vm_say "qemu killed (SIGKILL) as the guest asked ($vm_kill_file)"
      return 137 ;;
  esac
  return "$rc"
}

# vm_accel_probe ACCEL CPU KERNEL DEADLINE_S: boots KERNEL without an initrd
# (it would panic on the missing root; it is stopped at its first line).
vm_accel_probe() {
  local accel=$1 cpu=$2 kernel=$3 deadline=$4
  local log
  log=$(mktemp)
  local t0=$EPOCHREALTIME rc=0
  vm_qemu_probe "$accel" "$cpu" "$log" "$kernel" "$deadline" || rc=$?
  vm_probe_s=$(awk "BEGIN{printf \"%.1f\", $EPOCHREALTIME - $t0}")
  if [ "$rc" = 0 ]; then
    vm_probe_why="first kernel line after $vm_probe_s s"
  elif [ "$rc" = 125 ]; then
    vm_probe_why="the guest printed nothing past the firmware within $deadline s ($(grep -caE SeaBIOS "$log" || true) SeaBIOS lines)"
    rc=1
  else
    vm_probe_why="qemu failed ($(grep -aiE 'error|fail|could not' "$log" | head -1 | tr -d '\r' || true))"
    rc=1
  fi
  rm -f "$log"
  return "$rc"
}

# The probe's qemu: stopped as soon as the first kernel line is there.
vm_qemu_probe() {  # ACCEL CPU LOG KERNEL DEADLINE_S
  local accel=$1 cpu=$2 log=$3 kernel=$4 deadline=$5
  local freeze=()
  [ "${LIPPMANN_VM_TEST_FREEZE:-0}" = 1 ] && freeze=(-S)
  qemu-system-x86_64 -accel "$accel" -cpu "$cpu" "${freeze[@]}" -smp 1 -m 256 \
    -nographic -no-reboot -nic none -kernel "$kernel" \
    -append "console=ttyS0 loglevel=7 panic=-1" </dev/null >"$log" 2>&1 &
  local pid=$! t0=$EPOCHREALTIME
  while kill -0 "$pid" 2>/dev/null; do
    if grep -qaE "$vm_guest_marker" "$log"; then
      kill "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      return 0
    fi
    if awk "BEGIN{exit !($EPOCHREALTIME - $t0 >= $deadline)}"; then
      kill "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      return 125
    fi
    sleep 0.1
  done
  wait "$pid"
  local rc=$?
  grep -qaE "$vm_guest_marker" "$log" && return 0
  return $((rc == 0 ? 1 : rc))
}

# The emulated CPU under TCG: a real model without AVX (Nehalem: SSE4.2).
# QEMU 7.2's TCG (bookworm's; its AVX2 is new in 7.2) computes a wrong
# address in llvmpipe's vpgatherdd on one vCPU of some boots: the core
# dump's base, index and mask give a mapped address, the access goes to
# base - 2^31 (docs/image.md, "The GPU-path segfault: the emulator's
# gather"). `max,-avx2` avoided that but is no real CPU: apt's file method
# died of SIGILL on it. Nehalem is what x86-64 boards without AVX are; the
# boards this is for (arm64) have no AVX either. LIPPMANN_VM_TCG_CPU
# overrides it (e.g. "max" to see the fault).
vm_tcg_cpu=${LIPPMANN_VM_TCG_CPU:-Nehalem}

# vm_accel_choose KERNEL
vm_accel_choose() {
  local kernel=$1
  local dev=${LIPPMANN_VM_KVM_DEVICE:-/dev/kvm}
  vm_accel=tcg,thread=multi vm_cpu=$vm_tcg_cpu vm_accel_cache_file=
  if [ "${LIPPMANN_VM_NO_KVM:-0}" = 1 ]; then
    vm_accel_verdict="LIPPMANN_VM_NO_KVM=1"
  elif [ ! -c "$dev" ]; then
    vm_accel_verdict="no $dev"
  elif ! ( : <>"$dev" ) 2>/dev/null; then
    vm_accel_verdict="no usable $dev (it does not open read-write)"
  else
    local id key dir
    id="$(uname -srvm) | $(qemu-system-x86_64 --version | head -1) | $(stat -L -c '%t:%T %i %Z' "$dev")"
    key=$(printf '%s' "$id" | sha256sum | cut -c1-16)
    dir="${LIPPMANN_VM_CACHE:-/var/cache/lippmann-vm}/accel"
    vm_accel_cache_file="$dir/$key"
    local verdict=
    [ -f "$vm_accel_cache_file" ] && verdict=$(head -1 "$vm_accel_cache_file")
    case "$verdict" in
      kvm|tcg) vm_accel_verdict="cached: $(sed -n 2p "$vm_accel_cache_file") ($vm_accel_cache_file)" ;;
      *)
        local deadline=${LIPPMANN_VM_PROBE_S:-20}
        if vm_accel_probe kvm host "$kernel" "$deadline"; then
          verdict=kvm
          vm_accel_verdict="KVM probe: $vm_probe_why"
        else
          verdict=tcg
          vm_accel_verdict="KVM probe: $vm_probe_why"
          case "$vm_probe_why" in
            *nothing*) vm_accel_verdict+="; $dev opens but runs no guest (nested virtualisation?)" ;;
          esac
        fi
        if mkdir -p "$dir" 2>/dev/null; then
          printf '%s\n%s\n%s\n' "$verdict" "$vm_accel_verdict" "keyed on: $id" >"$vm_accel_cache_file.tmp" &&
            mv "$vm_accel_cache_file.tmp" "$vm_accel_cache_file"
        fi ;;
    esac
    if [ "$verdict" = kvm ]; then vm_accel=kvm vm_cpu=host; fi
  fi
  vm_say "accelerator ${vm_accel%%,*} (-cpu $vm_cpu): $vm_accel_verdict"
}
