#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, docs/fuzz.md) with Debian's clang
# in build-fuzz/ and runs each for a fixed time on its seed corpus, one after
# the other. Fails when a target crashes (a sanitizer report, an uncaught
# exception, an input slower than --timeout, more than 2 GB): the input is
# kept in build-fuzz/fuzz/crashes/TARGET/, to be committed, minimised, as
# tests/fuzz/regressions/TARGET/NAME (replayed by ctest in the normal build).
#
# Usage: fuzz.sh [--seconds N] [--seed N] [--timeout S] [TARGET...]
#   --seconds N   time per target (default 15: the CI pass); e.g. 600 for a long run
#   --seed N      libFuzzer's random seed (default 0: a new one each run; CI
#                 passes 1, so that its short pass explores the same way each
#                 time and only a change to the code can turn it red)
#   --timeout S   an input running longer than S seconds is a failure (default 10)
#   TARGET...     some of: toml_reader scene_file rig_file config calibration_file
#                 mjpeg yuyv_frame image control_protocol registration_file (default: all)
# The corpus grows in build-fuzz/fuzz/corpus/TARGET/ and is reused by the next
# run. LIPPMANN_JOBS sets the build's parallelism (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=15
seed=0
timeout=10
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
all=(toml_reader scene_file rig_file config calibration_file mjpeg yuyv_frame image control_protocol registration_file)
[ "${#targets[@]}" -eq 0 ] && targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz.sh: no target '$t' (${all[*]})" >&2; exit 2; }
done

bash scripts/build.sh fuzz lippmann_fuzz_all

out=build-fuzz/fuzz
rm -rf "$out/seeds"
"$out/fuzz_seeds" . "$out/seeds"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
summary=()
for t in "${targets[@]}"; do
  mkdir -p "$out/corpus/$t" "$out/crashes/$t" "$out/seeds/$t"
  dirs=("$out/corpus/$t" "$out/seeds/$t")
  [ -d "tests/fuzz/regressions/$t" ] && dirs+=("tests/fuzz/regressions/$t")
  log="$out/$t.log"
  start=$SECONDS
  rc=0
  "$out/fuzz_$t" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 -seed="$seed" -print_final_stats=1 \
    -artifact_prefix="$out/crashes/$t/" "${dirs[@]}" >"$log" 2>&1 &
  pid=$!
  wait "$pid" || rc=$?
  # The target's scratch directory (tests/fuzz/fuzz_support.h), left behind by a crash.
  rm -rf "/dev/shm/lippmann-fuzz-$pid" "${TMPDIR:-/tmp}/lippmann-fuzz-$pid"
  took=$((SECONDS - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$out/corpus/$t" -type f | wc -l)
  if [ "$rc" -eq 0 ]; then
    result=ok
  else
    result="CRASH (rc $rc): $(grep -m1 -E 'ERROR:|runtime error|deadly signal|timeout|out-of-memory' "$log" || true)"
    failed+=("$t")
  fi
  line=$(printf '%-17s %10s execs %5ss %7s/s corpus %5s  %s' "$t" "${execs:-?}" "$took" "${rate:-?}" "$corpus" "$result")
  echo "fuzz: $line"
  summary+=("$line")
done

echo "fuzz.sh: ${seconds}s per target"
printf '  %s\n' "${summary[@]}"
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz.sh: crashes in ${failed[*]}: inputs in $out/crashes/, logs in $out/TARGET.log" >&2
  exit 1
fi
