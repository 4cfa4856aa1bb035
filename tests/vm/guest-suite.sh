#!/bin/bash
# The VM suite, run inside the guest (chrooted into the host root by
# guest-init.sh): loads the virtual drivers, sets up the devices the tests
# need, runs each piece and writes RESULTS/<piece>.status (PASS, FAIL or SKIP
# with the reason) and RESULTS/<piece>.log.
# Usage (in the guest): guest-suite.sh RESULTS_DIR KERNEL_ROOT
set -uo pipefail
results="$1"
kroot="$2"
. "$results/env"  # BUILD_DIR, SOURCE_DIR
bin="$BUILD_DIR"
export LIPPMANN_VM_RESULTS="$results"
missing_note=()

load() {  # module [params...]
  if ! modprobe -d "$kroot" "$@" 2>"$results/modprobe-$1.err"; then
    missing_note+=("module $1 did not load: $(tr '\n' ' ' <"$results/modprobe-$1.err")")
    return 1
  fi
}

node_named() {  # the /dev node whose V4L2 name matches the pattern
  local n
  for n in /sys/class/video4linux/video*; do
    grep -qx "$1" "$n/name" 2>/dev/null && { echo "/dev/$(basename "$n")"; return; }
  done
}

echo "guest-suite: kernel $(uname -r), build $BUILD_DIR"

# --- V4L2: vivid and two v4l2loopback devices ---------------------------------
if load vivid n_devs=1 node_types=0x1; then
  export LIPPMANN_VM_VIVID="$(node_named 'vivid-000-vid-cap')"
  export LIPPMANN_VM_VIVID_PLATFORM=vivid.0
  # No udevd runs in the guest: make the by-path link the way udev's
  # 60-persistent-v4l.rules names it, so opening by stable name is exercised.
  mkdir -p /dev/v4l/by-path
  ln -sf "../../$(basename "$LIPPMANN_VM_VIVID")" /dev/v4l/by-path/platform-vivid.0-video-index0
  export LIPPMANN_VM_VIVID_BY_PATH=platform-vivid.0-video-index0
fi
# One pair of loopback devices per stereo test: a loopback node keeps the
# format its first writer set. max_buffers=8 (default 2): write() fills the
# next buffer in its ring whether or not a reader still holds it, so a slow
# (emulated) reader needs a longer ring to get whole frames.
if load v4l2loopback devices=6 exclusive_caps=1,1,1,1,1,1 max_buffers=8 \
    card_label=lippmann-left,lippmann-right,lippmann-mjpeg-left,lippmann-mjpeg-right,lippmann-hand-left,lippmann-hand-right; then
  export LIPPMANN_VM_LOOP_LEFT="$(node_named 'lippmann-left')"
  export LIPPMANN_VM_LOOP_RIGHT="$(node_named 'lippmann-right')"
  export LIPPMANN_VM_LOOP_MJPEG_LEFT="$(node_named 'lippmann-mjpeg-left')"
  export LIPPMANN_VM_LOOP_MJPEG_RIGHT="$(node_named 'lippmann-mjpeg-right')"
  export LIPPMANN_VM_LOOP_HAND_LEFT="$(node_named 'lippmann-hand-left')"
  export LIPPMANN_VM_LOOP_HAND_RIGHT="$(node_named 'lippmann-hand-right')"
  [ -f "$results/hand/truth.txt" ] && export LIPPMANN_VM_HAND_FRAMES="$results/hand"
fi

# --- GPIO: a gpio-sim chip with named lines ------------------------------------
load configfs
if load gpio-sim; then
  export LIPPMANN_VM_GPIO_LABEL=lippmann-buttons
  LIPPMANN_VM_GPIO_SYSFS="$(bash "$SOURCE_DIR/tests/vm/gpio-sim-chip.sh")"
  export LIPPMANN_VM_GPIO_SYSFS
fi

# --- libcamera: vimc, and DRM: vkms ----------------------------------------------
load vimc
if load vkms; then
  for c in /sys/class/drm/card*; do
    [[ "$(basename "$c")" =~ ^card[0-9]+$ ]] || continue  # not card0-Virtual-1 and the like
    case "$(realpath "$c")" in */vkms/*) export LIPPMANN_VM_VKMS="/dev/dri/$(basename "$c")" ;; esac
  done
fi

# libcamera finds cameras through udev; with no udevd, give its enumerator the
# database entries udevd would have written (initialised video4linux and media
# nodes).
mkdir -p /run/udev/data
for d in /sys/class/video4linux/* /sys/bus/media/devices/*; do
  [ -e "$d/dev" ] || continue
  echo "I:$(date +%s%N | cut -c1-16)" >"/run/udev/data/c$(cat "$d/dev")"
done

printf '%s\n' "${missing_note[@]}" >"$results/missing.txt"

# --- the pieces ------------------------------------------------------------------
run_piece() {  # piece program [args...]: a gtest program; PASS, FAIL or SKIP (with what it needs)
  local piece="$1" start rc
  shift
  start=$(date +%s.%N)
  "$@" >"$results/$piece.log" 2>&1
  rc=$?
  echo "$piece: $(awk "BEGIN{print $(date +%s.%N)-$start}") s" >>"$results/times.txt"
  if [ "$rc" -ne 0 ]; then
    echo "FAIL" >"$results/$piece.status"
  elif grep -q '^\[  SKIPPED \]' "$results/$piece.log"; then
    { echo "SKIP"; grep -h 'needs ' "$results/$piece.log" | sort -u; } >"$results/$piece.status"
  else
    echo "PASS" >"$results/$piece.status"
  fi
}

run_piece v4l2 "$bin/tests/vm/vm_drivers_test" --gtest_filter='Vivid*:Loopback*'
run_piece gpio "$bin/tests/vm/vm_drivers_test" --gtest_filter='GpioSim*'
export LIPPMANN_VM_LIPPMANND="$bin/bin/lippmannd" LIPPMANN_VM_SCENES="$SOURCE_DIR/scenes"
run_piece daemon "$bin/tests/vm/vm_drivers_test" --gtest_filter='LippmanndOnDevices*'
LIBCAMERA_LOG_LEVELS='*:WARN' run_piece libcamera "$bin/tests/vm/vm_libcamera_test"
run_piece display "$bin/tests/vm/vm_display_test"
# GBM on a real DRM device (vkms, through Mesa's kms_swrast): the one GPU test
# the host cannot run.
run_piece gbm "$bin/tests/gpu/gpu_test" --gtest_filter='EglContext.GbmOnADrmDevice'
# The scanout path: GpuRenderer into a GBM surface, GbmScanout's flips (atomic
# and legacy), what the CRTC shows read back and compared with the CPU.
run_piece scanout "$bin/tests/vm/vm_gbm_test"
if [ -x "$bin/bin/lippmann" ]; then
  "$bin/bin/lippmann" devices >"$results/devices.log" 2>&1
  rc=$?
  status=PASS
  [ $rc -eq 0 ] || status="FAIL (exit $rc)"
  for want in vivid vimc lippmann-buttons BTN_NEXT vkms Virtual-1 YUYV; do
    grep -q -- "$want" "$results/devices.log" || status="FAIL (no '$want' in the listing)"
  done
  echo "$status" >"$results/devices.status"
fi
echo "guest-suite: done"
