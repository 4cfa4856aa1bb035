#!/usr/bin/env bash
# The ctest entry of the VM suite: boots the guest once, runs every piece
# (tests/vm/guest-suite.sh) and reports each piece's status and the figures
# measured in the guest. Exit 0 all passed, 1 a piece failed or did not run,
# 77 when this machine lacks what the VM needs (the message names it).
# Usage: run-suite.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(realpath "$1")"
build="$(realpath "$2")"
results="$build/tests/vm/results"
rm -rf "$results"
mkdir -p "$results"
printf 'BUILD_DIR=%q\nSOURCE_DIR=%q\n' "$build" "$src" >"$results/env"

for exe in tests/vm/vm_drivers_test tests/vm/vm_libcamera_test tests/vm/vm_display_test tests/vm/vm_gbm_test tests/vm/lippmann_vm_render_hand \
    tests/gpu/gpu_test bin/lippmann bin/lippmann-hw bin/lippmannd; do
  [ -x "$build/$exe" ] || { echo "run-suite: $build/$exe is not built"; exit 1; }
done

# The synthetic hand is ray traced here, on the host: under emulation it would
# take minutes.
mkdir -p "$results/hand"
"$build/tests/vm/lippmann_vm_render_hand" "$results/hand" 4 || { echo "run-suite: rendering the hand frames failed"; exit 1; }

start=$(date +%s)
LIPPMANN_VM_KEEP="$src,$build" bash "$here/run-vm.sh" "$here/guest-suite.sh" "$results"
rc=$?
echo "run-suite: VM suite took $(( $(date +%s) - start )) s (guest exit $rc)"
[ "$rc" -eq 77 ] && exit 77

failed=0
skipped=0
for piece in v4l2 gpio daemon libcamera display gbm scanout devices; do
  if [ ! -f "$results/$piece.status" ]; then
    echo "== $piece: DID NOT RUN (no status; see $results/guest.log)"
    failed=1
    continue
  fi
  status=$(head -1 "$results/$piece.status")
  echo "== $piece: $(tr '\n' ' ' <"$results/$piece.status")"
  case "$status" in
    PASS) ;;
    SKIP) skipped=1 ;;
    *) failed=1; sed 's/^/   /' "$results/$piece.log" | tail -60 ;;
  esac
done
if [ -s "$results/missing.txt" ]; then
  echo "== missing in the guest:"; sed 's/^/   /' "$results/missing.txt"
fi
[ -f "$results/times.txt" ] && { echo "== piece times:"; sed 's/^/   /' "$results/times.txt"; }
[ -f "$results/figures.txt" ] && { echo "== figures measured in the guest:"; sed 's/^/   /' "$results/figures.txt"; }
[ "$failed" -eq 0 ] || exit 1
[ "$skipped" -eq 0 ] || { echo "run-suite: some pieces skipped (above): not a pass"; exit 77; }
exit 0
