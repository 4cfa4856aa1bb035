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
