#!/usr/bin/env bash
# CI check of the unit file: `systemd-analyze verify` clean and
# `systemd-analyze security --offline=yes` exposure at most 2.0.
#   check-unit.sh SYSTEMD_DIR LIPPMANND_BINARY
# verify needs the binaries of ExecStart and ExecReload to exist: the unit is checked as installed,
# with only that path pointed at the freshly built binary.
set -euo pipefail
src=$1
bin=$2
if ! command -v systemd-analyze >/dev/null; then
  echo "SKIP: needs systemd-analyze (Debian package systemd, in scripts/install-deps.sh)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -E "s#^(Exec[A-Za-z]*)=/usr/sbin/lippmannd#\1=$bin#" "$src/lippmann.service" >"$work/lippmann.service"

out=$(systemd-analyze verify "$work/lippmann.service" 2>&1) || { echo "verify failed:"; echo "$out"; exit 1; }
if [ -n "$out" ]; then
  echo "verify reported:"
  echo "$out"
  exit 1
fi
echo "verify: clean"

# The threshold is on a 0-100 scale: 20 = exposure 2.0.
report=$(systemd-analyze security --offline=yes --threshold=20 "$work/lippmann.service" 2>&1) || {
  echo "$report" | tail -25
  echo "security: exposure above 2.0"
  exit 1
}
echo "$report" | grep -E "✗|Overall exposure"

# The generator (lippmann-generator): a drop-in with MemoryDenyWriteExecute=yes
# exactly when the configuration says render.backend = "cpu"; none for auto,
# gpu or a configuration the daemon refuses. The unit with the drop-in merged
# is verified and scored as well.
gen="$src/lippmann-generator"
for case in cpu auto gpu broken; do
  rm -rf "$work/gen" && mkdir -p "$work/gen"
  case $case in
    broken) printf '[render]\nbackend = "fast"\n' >"$work/config.toml" ;;
    *) printf '[render]\nbackend = "%s"\n' "$case" >"$work/config.toml" ;;
  esac
  LIPPMANND=$bin LIPPMANN_CONFIG="$work/config.toml" sh "$gen" "$work/gen" "$work/gen-early" "$work/gen-late" || {
    echo "generator: exit $? for backend $case"
    exit 1
  }
  dropin="$work/gen/lippmann.service.d/50-lippmann-cpu-backend.conf"
  if [ "$case" = cpu ]; then
    grep -qx 'MemoryDenyWriteExecute=yes' "$dropin" || { echo "generator: no MemoryDenyWriteExecute=yes for cpu"; exit 1; }
  elif [ -e "$dropin" ]; then
    echo "generator: a drop-in for backend $case"
    exit 1
  fi
done
echo "generator: MemoryDenyWriteExecute=yes for cpu only (auto, gpu, a refused configuration: none)"
printf '[render]\nbackend = "cpu"\n' >"$work/config.toml"
rm -rf "$work/gen" && LIPPMANND=$bin LIPPMANN_CONFIG="$work/config.toml" sh "$gen" "$work/gen"
mkdir -p "$work/cpu"
{ cat "$work/lippmann.service"; grep -v '^#' "$work/gen/lippmann.service.d/50-lippmann-cpu-backend.conf"; } \
  >"$work/cpu/lippmann.service"
out=$(systemd-analyze verify "$work/cpu/lippmann.service" 2>&1) || { echo "verify (cpu drop-in) failed:"; echo "$out"; exit 1; }
[ -z "$out" ] || { echo "verify (cpu drop-in) reported:"; echo "$out"; exit 1; }
systemd-analyze security --offline=yes --threshold=20 "$work/cpu/lippmann.service" 2>&1 |
  grep -E "Overall exposure" | sed 's/^/with the cpu drop-in: /'
