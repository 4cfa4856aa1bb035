#!/usr/bin/env bash
# Builds the Debian package of Lippmann from a configured, built tree:
#   packaging/build-deb.sh BUILD_DIR OUT_DIR
# Installs the tree into a staging root (cmake --install, prefix /usr), adds
# the control files (dependencies computed by dpkg-shlibdeps from the
# binaries) and runs dpkg-deb. Prints the .deb's path.
set -euo pipefail
build=$(realpath "$1")
out=$(realpath -m "$2")
src=$(cd "$(dirname "$0")/.." && pwd)
version=$(sed -n 's/^project(lippmann VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
arch=$(dpkg --print-architecture)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$work/root
DESTDIR=$root cmake --install "$build" --prefix /usr >/dev/null

# Dependencies of the installed binaries, as Debian computes them.
mkdir -p "$work/debian"
printf 'Source: lippmann\n\nPackage: lippmann\nArchitecture: any\n' >"$work/debian/control"
deps=$(cd "$work" && dpkg-shlibdeps -O "$root/usr/bin/lippmann" "$root/usr/sbin/lippmannd" 2>/dev/null |
       sed -n 's/^shlibs:Depends=//p')

mkdir -p "$root/DEBIAN"
cat >"$root/DEBIAN/control" <<CONTROL
Package: lippmann
Version: $version
Architecture: $arch
Maintainer: Lippmann developers <lippmann@localhost>
Depends: ${deps:-libc6}, systemd
Recommends: libegl-mesa0, libgl1-mesa-dri
Section: misc
Priority: optional
Description: integral-imaging display that follows the user's fingertip
 lippmannd drives a lenslet-array display that floats a 3D image in front of
 the panel and moves it with the fingertip seen by two cameras; lippmann is
 the command-line tool (render, reconstruct, track, ctl).
CONTROL
echo /etc/lippmann/lippmann.toml >"$root/DEBIAN/conffiles"
cat >"$root/DEBIAN/postinst" <<'POSTINST'
#!/bin/sh
set -e
if [ "$1" = configure ]; then
  systemd-sysusers lippmann.conf || true
  if command -v udevadm >/dev/null; then
    udevadm control --reload-rules || true
    udevadm trigger --subsystem-match=gpio || true
  fi
  if [ -d /run/systemd/system ]; then
    systemctl daemon-reload || true
    systemctl enable lippmann.service || true
  fi
fi
POSTINST
cat >"$root/DEBIAN/prerm" <<'PRERM'
#!/bin/sh
set -e
if [ -d /run/systemd/system ] && [ "$1" = remove ]; then
  systemctl disable --now lippmann.service || true
fi
PRERM
chmod 0755 "$root/DEBIAN/postinst" "$root/DEBIAN/prerm"
mkdir -p "$out"
deb=$out/lippmann_${version}_${arch}.deb
dpkg-deb --root-owner-group -Zgzip --build "$root" "$deb" >/dev/null
echo "$deb"
