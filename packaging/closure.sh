#!/usr/bin/env bash
# What installing packages adds to a minimal Debian root: the dependency
# closure, measured the way a kiosk builder meets it (docs/packaging.md).
#   packaging/closure.sh BASE_ROOT [--recommends] DEB|PACKAGE...
# BASE_ROOT: a Debian root with its apt lists, e.g. made by
#   debootstrap --variant=minbase --include=systemd-sysv,udev,dbus,kmod bookworm ROOT
#   chroot ROOT apt-get update
# It is copied, never changed. Installs with apt in the copy (nothing
# started: policy-rc.d), then prints the packages added, the MB added on
# disk (du --apparent-size, after apt-get clean: this machine's file system
# compresses, so allocated blocks undercount), their Installed-Size sum, and
# the ten largest added packages.
set -euo pipefail
base=$1
shift
recommends=--no-install-recommends
args=()
for a in "$@"; do
  case "$a" in
    --recommends) recommends=--install-recommends ;;
    *.deb) args+=("/tmp/closure-debs/$(basename "$a")") ;;
    *) args+=("$a") ;;
  esac
done
work=$(mktemp -d /var/tmp/lippmann-closure.XXXXXX)
trap 'rm -rf "$work"' EXIT
root=$work/root
cp -a "$base" "$root"
mkdir -p "$root/tmp/closure-debs"
for a in "$@"; do case "$a" in *.deb) cp "$a" "$root/tmp/closure-debs/" ;; esac; done
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod +x "$root/usr/sbin/policy-rc.d"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
chroot "$root" apt-get clean
chroot "$root" dpkg-query -W -f='${Package}\n' | sort >"$work/before"
mb_before=$(du -sxm --apparent-size "$root" | cut -f1)
DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get install -y -qq "$recommends" "${args[@]}" >"$work/apt.log" 2>&1 ||
  { tail -20 "$work/apt.log"; exit 1; }
chroot "$root" apt-get clean
rm -rf "$root/tmp/closure-debs"
chroot "$root" dpkg-query -W -f='${Package}\n' | sort >"$work/after"
mb_after=$(du -sxm --apparent-size "$root" | cut -f1)
added=$(comm -13 "$work/before" "$work/after")
echo "packages added: $(wc -l <<<"$added")"
# The added packages' sizes in one query, for the sum and the largest ten.
# shellcheck disable=SC2086
chroot "$root" dpkg-query -W -f='${Installed-Size} ${Package}\n' $added | sort -rn >"$work/sizes"
installed=$(awk '{s += $1} END {printf "%.0f", s / 1024}' "$work/sizes")
echo "MB added: $((mb_after - mb_before)) on disk (apparent size; root $mb_before -> $mb_after MB), $installed by Installed-Size"
echo "largest added (Installed-Size, MB):"
head -10 "$work/sizes" | awk '{printf "  %7.1f %s\n", $1 / 1024, $2}'
