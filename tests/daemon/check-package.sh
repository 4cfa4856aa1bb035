#!/usr/bin/env bash
# Builds the .deb (packaging/build-deb.sh) and checks that it carries what the
# appliance needs, with the configuration as a conffile.
set -euo pipefail
src=$1
build=$2
command -v dpkg-deb >/dev/null || { echo "SKIP: needs dpkg-deb (package dpkg)"; exit 77; }
deb=$(bash "$src/packaging/build-deb.sh" "$build" "$build/package")
echo "built $deb"
contents=$(dpkg-deb -c "$deb")
for f in ./usr/sbin/lippmannd ./usr/bin/lippmann ./usr/lib/systemd/system/lippmann.service \
         ./usr/lib/udev/rules.d/60-lippmann-gpio.rules ./usr/lib/sysusers.d/lippmann.conf ./etc/lippmann/lippmann.toml \
         ./usr/share/lippmann/scenes/default/scene.toml ./usr/share/lippmann/scenes/default/boat.png \
         ./usr/share/lippmann/rigs/default.toml; do
  grep -q " $f\$" <<<"$contents" || { echo "missing in the package: $f"; exit 1; }
done
dpkg-deb -f "$deb" Depends | grep -q libc6 || { echo "no computed dependencies"; exit 1; }
[ "$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)" = /etc/lippmann/lippmann.toml ] ||
  { echo "lippmann.toml is not a conffile"; exit 1; }
# The shipped configuration is valid: lippmannd parses it (its paths need not exist here).
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$deb" "$tmp"
sed -i "s#/usr/share/lippmann#$tmp/usr/share/lippmann#" "$tmp/etc/lippmann/lippmann.toml"
printf '[control]\ndir = "%s/run"\n[state]\ndir = "%s/state"\n' "$tmp" "$tmp" >"$tmp/etc/lippmann/lippmann.toml.d/10-test.toml"
"$tmp/usr/sbin/lippmannd" --config "$tmp/etc/lippmann/lippmann.toml" --simulate --max-frames 1 2>"$tmp/log" ||
  { cat "$tmp/log"; echo "the shipped configuration does not load"; exit 1; }
echo "package ok: $(dpkg-deb -f "$deb" Package) $(dpkg-deb -f "$deb" Version), Depends: $(dpkg-deb -f "$deb" Depends)"
