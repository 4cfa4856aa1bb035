#!/usr/bin/env bash
# The whole test suite, as CI runs it (docs/ci.md): installs what it needs, then
#  1. Release build in build/ and every ctest test (unit, property,
#     golden-image, integration, GPU-headless, VM, the benchmarks' smoke run,
#     the format check);
#  2. the minimal preset in build-minimal/ (scripts/build.sh minimal: Release
#     without libcamera, the GPU and libgpiod, no benchmarks) and its tests
#     of the programs (label integration) and of the features (label
#     features); the unit tests of vision/, render/ and the rest compile
#     alike in both trees and ran in step 1 (docs/architecture.md,
#     "Optional features");
#  3. clang-tidy (scripts/check-tidy.sh) over every source, re-checking only
#     the sources whose preprocessed text changed since a run on this machine
#     (its result cache), and starting none after LIPPMANN_TIDY_BUDGET_S
#     (default 2400 s; a cold cache takes about 9 min on 2 cores). Sources
#     left unchecked by the budget fail the step;
#  4. the debug-asan preset (ASan + UBSan) in build-asan/ and the same tests
#     less the VM suite, the style check and the package (built from the
#     Release tree; the debug binaries take minutes to compress);
#  5. the fuzz pass (scripts/fuzz.sh, docs/fuzz.md): the libFuzzer targets
#     built with clang-14 in build-fuzz/ and run 15 s each on their seeds,
#     and the committed regressions (each run from a fixed libFuzzer seed);
#  6. the arm64 cross build (scripts/test-arm64.sh, docs/arm64.md): Debian's
#     cross toolchain and the arm64 -dev packages, a Release build in
#     build-arm64/ through ccache, the unit and golden tests under
#     qemu-user (less those that start built programs, and a few slow ones).
# Every step runs even when an earlier one failed; the exit status is 1 when
# any failed, and the last lines name each failed test with the tail of its
# output (from ctest's Testing/Temporary logs), so a log cut to its end
# still says what failed. Tests that need what the
# machine lacks skip loudly.
# LIPPMANN_TEST_MINIMAL=0 leaves out step 2, LIPPMANN_TEST_TIDY=0 step 3
# (without step 2 it does not see the stand-ins only build-minimal/ compiles),
# LIPPMANN_TEST_ASAN=0 step 4, LIPPMANN_TEST_FUZZ=0 step 5
# (LIPPMANN_FUZZ_SECONDS sets its time per target), LIPPMANN_TEST_ARM64=0 step 6.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${LIPPMANN_JOBS:-$(nproc)}"
failed=()
step() { echo "test.sh: == $* ($(date +%T))"; }
summary=()
# failed_tests STEP DIR: queue, for the end, the tests ctest in DIR recorded
# as failed (LastTestsFailed.log) with the last 25 lines of each one's output.
failed_tests() {
  local list="$2/Testing/Temporary/LastTestsFailed.log" log="$2/Testing/Temporary/LastTest.log" name
  [ -s "$list" ] || return 0
  while IFS= read -r name; do
    name="${name#*:}"
    summary+=("test.sh: $1: FAILED $name, the end of its output:")
    summary+=("$(awk -v t="$name" '$0 ~ "^[0-9]+/[0-9]+ Test: " && $3 == t {on = 1; n = 0; next}
      on && /^<end of output>$/ {on = 0} on {buf[n++ % 25] = $0}
      END {for (i = (n > 25 ? n - 25 : 0); i < n; i++) print "  | " buf[i % 25]}' "$log" 2>/dev/null)")
  done <"$list"
}

step "Release build"
bash scripts/build.sh
step "Release tests"
(cd build && ctest --output-on-failure -j "$jobs" --timeout 1500) || { failed+=("release tests"); failed_tests "release tests" build; }

if [ "${LIPPMANN_TEST_MINIMAL:-1}" != 0 ]; then
  step "minimal build (no libcamera, GPU or libgpiod)"
  if bash scripts/build.sh minimal; then
    step "minimal tests (labels integration and features)"
    (cd build-minimal && ctest --output-on-failure -j "$jobs" --timeout 1500 -L '^(integration|features)$' \
      -LE '^(vm|style|package)$') ||
      { failed+=("minimal tests"); failed_tests "minimal tests" build-minimal; }
  else
    failed+=("minimal build")
  fi
fi

if [ "${LIPPMANN_TEST_TIDY:-1}" != 0 ]; then
  step "clang-tidy"
  bash scripts/check-tidy.sh --budget "${LIPPMANN_TIDY_BUDGET_S:-2400}" || failed+=("clang-tidy")
fi

if [ "${LIPPMANN_TEST_ASAN:-1}" != 0 ]; then
  step "debug-asan build"
  if bash scripts/build.sh debug-asan; then
    step "debug-asan tests (all but labels vm, style and package)"
    (cd build-asan && ctest --output-on-failure -j "$jobs" --timeout 1500 -LE '^(vm|style|package)$') ||
      { failed+=("debug-asan tests"); failed_tests "debug-asan tests" build-asan; }
  else
    failed+=("debug-asan build")
  fi
fi

if [ "${LIPPMANN_TEST_FUZZ:-1}" != 0 ]; then
  step "fuzz pass (${LIPPMANN_FUZZ_SECONDS:-15} s per target)"
  bash scripts/fuzz.sh --seconds "${LIPPMANN_FUZZ_SECONDS:-15}" --seed 1 || failed+=("fuzz")
fi

if [ "${LIPPMANN_TEST_ARM64:-1}" != 0 ]; then
  step "arm64 cross build and its tests under qemu-user"
  bash scripts/test-arm64.sh || { failed+=("arm64"); failed_tests arm64 build-arm64; }
fi

if [ "${#failed[@]}" -gt 0 ]; then
  [ "${#summary[@]}" -eq 0 ] || printf '%s\n' "${summary[@]}"
  echo "test.sh: failed: $(IFS=,; echo "${failed[*]}")"
  exit 1
fi
